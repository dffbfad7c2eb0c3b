//! What a transparency technique's passes read and write.

use crate::gpu::profiler::PassTimer;
use crate::raster::scene::GpuScene;
use crate::raster::targets::Targets;

/// What a technique's passes read and write.
pub struct PassInputs<'a> {
    /// The scene being drawn.
    pub scene: &'a GpuScene,
    /// `@group(0)`: frame uniforms.
    pub frame_bind_group: &'a wgpu::BindGroup,
    /// Render targets (HDR holds the opaque image, depth the opaque depth).
    pub targets: &'a Targets,
    /// Occlusion query set with one query, to wrap the technique's first transparent geometry
    /// pass (the renderer resolves it into [`FrameOutput::occluded_samples_passed`](crate::FrameOutput::occluded_samples_passed)).
    pub occlusion: &'a wgpu::QuerySet,
    /// Timestamp slots: pass `timer.render_pass("label")` as each pass's `timestamp_writes`.
    pub timer: &'a PassTimer,
    /// `[x, y, width, height]`: the pixels transparent fragments can reach this frame (see
    /// [`GpuScene::transparent_rect`]); full-screen passes scissor to it.
    pub transparent_rect: [u32; 4],
}

impl<'a> PassInputs<'a> {
    /// The same inputs with [`Self::transparent_rect`] cut down to `rect` (`[x, y, w, h]`).
    pub fn restricted_to(&self, rect: [u32; 4]) -> PassInputs<'a> {
        let [ax, ay, aw, ah] = self.transparent_rect;
        let [bx, by, bw, bh] = rect;
        let (x0, y0) = (ax.max(bx), ay.max(by));
        let (x1, y1) = ((ax + aw).min(bx + bw), (ay + ah).min(by + bh));
        PassInputs {
            scene: self.scene,
            frame_bind_group: self.frame_bind_group,
            targets: self.targets,
            occlusion: self.occlusion,
            timer: self.timer,
            transparent_rect: [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)],
        }
    }

    /// Restricts `pass` to [`Self::transparent_rect`]; false when the rectangle is empty and the
    /// pass should draw nothing.
    pub fn scissor(&self, pass: &mut wgpu::RenderPass<'_>) -> bool {
        let [x, y, w, h] = self.transparent_rect;
        if w == 0 || h == 0 {
            return false;
        }
        pass.set_scissor_rect(x, y, w, h);
        true
    }
}
