//! The renderer in use and one frame of it: submitted without waiting, or, for the
//! depth-complexity view, rendered with its lists read back into a heat map.

use super::heat::heat_texture;
use super::panel::{DebugView, RendererChoice, Stats};
use anyhow::Result;
use lamina::gpu::Context;
use lamina_core::gi::OutputView;
use lamina_core::scene::{Camera, Scene};

/// The renderer for the current [`RendererChoice`] and the scene uploaded for it.
pub struct Frame {
    /// The settings it was built for.
    pub choice: RendererChoice,
    /// The renderer.
    pub renderer: lamina::Renderer,
    /// The scene, uploaded for this renderer.
    pub scene: lamina::GpuScene,
    /// The depth-complexity image, when that view is on.
    pub heat: Option<wgpu::Texture>,
}

impl Frame {
    /// Uploads `scene` again (an animated scene at a new time).
    pub fn upload(&mut self, ctx: &Context, scene: &Scene) -> Result<()> {
        self.scene = self.renderer.upload(ctx, scene)?;
        Ok(())
    }

    /// The image the window shows: the heat map when that view is on, else the output.
    pub fn shown_texture(&self) -> &wgpu::Texture {
        self.heat
            .as_ref()
            .unwrap_or_else(|| self.renderer.output_texture())
    }

    /// Renders the scene into the renderer's output (or the heat map) and collects the
    /// statistics; a technique that keeps no lists turns the depth-complexity `view` off.
    pub fn render(
        &mut self,
        ctx: &Context,
        camera: &Camera,
        view: &mut DebugView,
        stats: &mut Stats,
    ) -> Result<()> {
        stats.note = None;
        if self.choice.capture_lists {
            // The lists are read back (a stall) and turned into the heat map.
            match self.renderer.render(ctx, &self.scene, camera) {
                Ok(out) => {
                    stats.record(out.stats, out.pass_ms, 0);
                    self.heat = out
                        .capture
                        .and_then(|c| heat_texture(ctx, &self.choice, &c));
                    if self.heat.is_none() {
                        stats.note = Some(
                            "the heat map needs one list per pixel (no MSAA per-sample nodes)"
                                .into(),
                        );
                    }
                }
                Err(lamina::Error::InvalidSetting { reason, .. }) => {
                    // This technique keeps no lists: show the image and say why.
                    *view = DebugView::Frame(OutputView::Final);
                    stats.error = Some(format!("depth complexity: {reason}"));
                }
                Err(e) => return Err(e.into()),
            }
            return Ok(());
        }
        self.heat = None;
        self.renderer.submit(ctx, &self.scene, camera)?;
        if let Some(report) = self.renderer.poll_stats(ctx)? {
            if let Some(nodes) = report.pool_grown_to {
                eprintln!(
                    "view: the pool grew to {nodes} nodes after frame {} overflowed it ({} fragments)",
                    report.frame, report.stats.fragments_requested
                );
            }
            stats.record(report.stats, report.pass_ms, report.latency_frames);
        }
        Ok(())
    }
}
