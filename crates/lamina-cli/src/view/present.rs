//! Drawing into the window: the image blitted onto the surface, egui's panel over it, then
//! presented.

use super::panel::{self, Controls, Stats};
use super::screenshot;
use super::surface::Gpu;
use anyhow::Result;
use std::path::Path;
use winit::window::Window;

/// Runs the panel, blits `shown` (the image, if there is one yet), draws the panel over it and
/// presents; with `window_shot`, also saves the window's pixels there.
pub fn present(
    gpu: &mut Gpu,
    window: &Window,
    egui_state: &mut egui_winit::State,
    (controls, stats): (&mut Controls, &Stats),
    shown: Option<&wgpu::Texture>,
    window_shot: Option<&Path>,
) -> Result<()> {
    let raw_input = egui_state.take_egui_input(window);
    let egui_ctx = egui_state.egui_ctx().clone();
    let mut output = egui_ctx.run_pass(raw_input, |ctx| {
        panel::show(ctx, controls, stats);
    });
    egui_state.handle_platform_output(window, output.platform_output);
    let primitives = egui_ctx.tessellate(output.shapes, output.pixels_per_point);
    // egui's texture changes are applied now, whether or not this frame reaches the
    // screen; the textures it frees go once this frame's commands are submitted.
    let mut textures = std::mem::take(&mut output.textures_delta);
    for (id, deltas) in &textures.set {
        for delta in deltas {
            gpu.egui
                .update_texture(&gpu.ctx.device, &gpu.ctx.queue, *id, delta);
        }
    }
    let free = std::mem::take(&mut textures.free);
    textures.clear();
    let ui = Ui {
        primitives: &primitives,
        pixels_per_point: output.pixels_per_point,
    };
    let presented = draw(gpu, window, &ui, shown, window_shot);
    for id in &free {
        gpu.egui.free_texture(id);
    }
    presented
}

/// egui's tessellated panel for one frame.
struct Ui<'a> {
    primitives: &'a [egui::ClippedPrimitive],
    pixels_per_point: f32,
}

/// The surface's next texture; `None` when this frame is to be skipped (the surface was
/// reconfigured, timed out or is occluded).
fn acquire(gpu: &mut Gpu) -> Result<Option<wgpu::SurfaceTexture>> {
    match gpu.surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
            Ok(Some(t))
        }
        wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
            gpu.reconfigure();
            Ok(None)
        }
        wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => Ok(None),
        wgpu::CurrentSurfaceTexture::Validation => {
            gpu.ctx.check_faults()?;
            Ok(None)
        }
    }
}

/// Acquires the surface, blits the image, draws the panel and presents.
fn draw(
    gpu: &mut Gpu,
    window: &Window,
    ui: &Ui<'_>,
    shown: Option<&wgpu::Texture>,
    window_shot: Option<&Path>,
) -> Result<()> {
    let Some(surface_texture) = acquire(gpu)? else {
        return Ok(());
    };
    let target = surface_texture.texture.create_view(&Default::default());
    let mut encoder = gpu
        .ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view.present"),
        });
    if let Some(texture) = shown {
        gpu.blit
            .draw(&gpu.ctx.device, &mut encoder, texture, &target);
    }
    let extra = draw_panel(gpu, &mut encoder, &target, ui);
    let copy = screenshot::record_window(gpu, &mut encoder, &surface_texture.texture, window_shot)?;
    let queue = &gpu.ctx.queue;
    queue.submit(extra.into_iter().chain([encoder.finish()]));
    window.pre_present_notify();
    let size = (
        surface_texture.texture.width(),
        surface_texture.texture.height(),
        surface_texture.texture.format(),
    );
    queue.present(surface_texture);
    if let (Some(copy), Some(path)) = (copy, window_shot) {
        screenshot::save_window(&gpu.ctx, copy, size, path)?;
    }
    gpu.ctx.check_faults()?;
    Ok(())
}

/// Records egui's panel over `target`; returns the command buffers egui's callbacks need
/// submitted first.
fn draw_panel(
    gpu: &mut Gpu,
    encoder: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    ui: &Ui<'_>,
) -> Vec<wgpu::CommandBuffer> {
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [gpu.config.width, gpu.config.height],
        pixels_per_point: ui.pixels_per_point,
    };
    let extra = gpu.egui.update_buffers(
        &gpu.ctx.device,
        &gpu.ctx.queue,
        encoder,
        ui.primitives,
        &screen,
    );
    let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("view.egui"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Load,
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
    gpu.egui
        .render(&mut pass.forget_lifetime(), ui.primitives, &screen);
    extra
}
