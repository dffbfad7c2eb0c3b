//! From settings to the renderer: the first settings from the arguments, the debug view
//! applied to them, and the renderer rebuilt (or only its GI passes) when they change.

use super::args::ViewArgs;
use super::camera::Mode;
use super::frame::Frame;
use super::panel::{Controls, DebugView, RendererChoice, Stats};
use anyhow::Result;
use lamina::gpu::Context;
use lamina_core::gi::{GiSettings, OutputView};
use lamina_core::scene::Scene;

/// The panel's first settings: the arguments' technique, MSAA, pool, GI mode, pause and vsync, for
/// a window of `width`×`height`.
pub fn initial_controls(args: &ViewArgs, scene: &Scene, (width, height): (u32, u32)) -> Controls {
    let base = crate::gi_args::scene_default(scene);
    Controls {
        choice: RendererChoice {
            width: width.max(1),
            height: height.max(1),
            technique: args.technique,
            msaa: args.msaa,
            alloc: lamina::Alloc::Atomic,
            sort: lamina::SortMethod::Insertion,
            pool_fragments: args.pool_fragments,
            pool_growth: !args.no_pool_growth,
            capture_lists: false,
            gi: GiSettings {
                mode: args.gi.unwrap_or(base.mode),
                ..base
            },
            output: OutputView::Final,
        },
        view: DebugView::Frame(OutputView::Final),
        camera: Mode::Orbit,
        paused: args.paused,
        vsync: !args.no_vsync,
        frame_requested: false,
        screenshot_requested: false,
    }
}

/// Sets the renderer's output and list capture for the debug view.
pub fn apply_view(controls: &mut Controls) {
    match controls.view {
        DebugView::Frame(output) => {
            controls.choice.capture_lists = false;
            controls.choice.output = output;
        }
        DebugView::DepthComplexity => {
            controls.choice.capture_lists = true;
            controls.choice.output = OutputView::Final;
        }
    }
}

/// Builds the renderer (and uploads the scene) into `slot` when `choice` changed; a choice
/// the adapter refuses is reported in `stats` and `choice` goes back to one that works.
pub fn ensure_renderer(
    slot: &mut Option<Frame>,
    ctx: &Context,
    choice: &mut RendererChoice,
    stats: &mut Stats,
    scene: &Scene,
) -> Result<()> {
    let wanted = *choice;
    if slot.as_ref().is_some_and(|f| f.choice == wanted) {
        return Ok(());
    }
    // Only the GI mode, settings or view changed: rebuild the GI passes alone.
    if let Some(frame) = slot.as_mut().filter(|f| {
        RendererChoice {
            gi: f.choice.gi,
            output: f.choice.output,
            ..wanted
        } == f.choice
    }) {
        let changed = frame
            .renderer
            .set_gi(ctx, wanted.gi, wanted.output)
            .and_then(|reupload| {
                if reupload {
                    frame.scene = frame.renderer.upload(ctx, scene)?;
                }
                Ok(())
            });
        match changed {
            Ok(()) => frame.choice = wanted,
            Err(e) => {
                stats.error = Some(format!("{e}"));
                *choice = frame.choice;
            }
        }
        return Ok(());
    }
    let built = lamina::Renderer::new(ctx, wanted.settings()).and_then(|renderer| {
        let gpu_scene = renderer.upload(ctx, scene)?;
        Ok((renderer, gpu_scene))
    });
    match built {
        Ok((renderer, gpu_scene)) => {
            stats.reset();
            *slot = Some(Frame {
                choice: wanted,
                renderer,
                scene: gpu_scene,
                heat: None,
            });
            Ok(())
        }
        Err(e) => match slot.as_ref().map(|f| f.choice) {
            // Keep the last working renderer at the new size if only the size is new.
            Some(previous) => {
                stats.error = Some(format!("{e}"));
                let mut back = previous;
                back.width = wanted.width;
                back.height = wanted.height;
                back.capture_lists = wanted.capture_lists;
                back.output = wanted.output;
                if back == wanted || back == previous {
                    *choice = previous;
                    return Ok(());
                }
                *choice = back;
                ensure_renderer(slot, ctx, choice, stats, scene)
            }
            None => Err(anyhow::Error::new(e).context("building the renderer")),
        },
    }
}
