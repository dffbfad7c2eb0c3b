//! The app of `oit_in_your_pass.rs` in a winit window: its own device and surface, Lamina's
//! `ExactOit` in its frame, and the finished image copied onto the surface each frame.
//!
//! `cargo run -p lamina --example windowed [-- --frames N]`; with `--frames N` it exits by itself
//! after N frames (`.ci/run` runs it under `xvfb-run`). Esc or closing the window quits.

#[allow(dead_code)]
#[path = "oit_in_your_pass.rs"]
mod app;

use app::App;
use lamina::gpu::Context;
use lamina::oit::embed::EmbedDescriptor;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

/// The window, its surface and the app drawing into it.
struct Shown {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    ctx: Context,
    app: App,
}

struct Windowed {
    frames_left: Option<u64>,
    frames_shown: u64,
    shown: Option<Shown>,
    result: Result<(), String>,
}

impl Shown {
    fn open(event_loop: &ActiveEventLoop) -> Result<Self, Box<dyn std::error::Error>> {
        let window = Arc::new(
            event_loop.create_window(
                Window::default_attributes()
                    .with_title("Lamina: exact OIT in your own frame")
                    .with_inner_size(winit::dpi::PhysicalSize::new(384, 384)),
            )?,
        );
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance.create_surface(Arc::clone(&window))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))?;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
                label: Some("windowed.device"),
                required_features: adapter.features() & wgpu::Features::SHADER_EARLY_DEPTH_TEST,
                required_limits: adapter.limits(),
                ..Default::default()
            }))?;
        let ctx = Context::from_device(&adapter, &device, &queue);
        let caps = surface.get_capabilities(&adapter);
        if !caps.usages.contains(wgpu::TextureUsages::COPY_DST) {
            return Err(
                "this surface cannot be copied to; the example copies its image onto it".into(),
            );
        }
        let format = *caps
            .formats
            .first()
            .ok_or("the surface reports no format")?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST,
            format,
            color_space: Default::default(),
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes[0],
            view_formats: Vec::new(),
        };
        surface.configure(&ctx.device, &config);
        let app = App::new(&ctx, &descriptor(&config))?;
        Ok(Self {
            window,
            surface,
            config,
            ctx,
            app,
        })
    }

    /// Reconfigures the surface for the window's new size and rebuilds the app's targets.
    fn resize(&mut self, width: u32, height: u32) -> Result<(), Box<dyn std::error::Error>> {
        self.config.width = width.max(1);
        self.config.height = height.max(1);
        self.surface.configure(&self.ctx.device, &self.config);
        self.app = App::new(&self.ctx, &descriptor(&self.config))?;
        Ok(())
    }

    /// Draws one frame and presents it; false when the surface had no texture to give.
    fn draw(&mut self) -> Result<bool, Box<dyn std::error::Error>> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.ctx.device, &self.config);
                return Ok(false);
            }
            _ => return Ok(false),
        };
        let mut encoder = self.ctx.device.create_command_encoder(&Default::default());
        self.app.encode_frame(&self.ctx, &mut encoder)?;
        encoder.copy_texture_to_texture(
            self.app.image().as_image_copy(),
            frame.texture.as_image_copy(),
            frame.texture.size(),
        );
        self.ctx.queue.submit([encoder.finish()]);
        self.window.pre_present_notify();
        self.ctx.queue.present(frame);
        if let Some(stats) = self.app.oit().after_submit(&self.ctx)? {
            self.window.set_title(&format!(
                "Lamina: frame {}, {} fragments in a pool of {}",
                stats.frame, stats.fragments_requested, stats.capacity
            ));
        }
        Ok(true)
    }
}

/// The app's component for a surface: its size and format, Lamina at the app's group 1.
fn descriptor(config: &wgpu::SurfaceConfiguration) -> EmbedDescriptor {
    EmbedDescriptor {
        group: 1,
        ..EmbedDescriptor::new(config.width, config.height, config.format)
    }
}

impl ApplicationHandler for Windowed {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.shown.is_none() {
            match Shown::open(event_loop) {
                Ok(shown) => self.shown = Some(shown),
                Err(e) => {
                    self.result = Err(e.to_string());
                    event_loop.exit();
                }
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(shown) = self.shown.as_mut() else {
            return;
        };
        let outcome = match event {
            WindowEvent::CloseRequested
            | WindowEvent::KeyboardInput {
                event:
                    KeyEvent {
                        logical_key: Key::Named(NamedKey::Escape),
                        state: ElementState::Pressed,
                        ..
                    },
                ..
            } => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => shown.resize(size.width, size.height),
            WindowEvent::RedrawRequested => shown.draw().map(|drawn| {
                if drawn {
                    self.frames_shown += 1;
                    if let Some(left) = &mut self.frames_left {
                        *left = left.saturating_sub(1);
                        if *left == 0 {
                            event_loop.exit();
                        }
                    }
                }
            }),
            _ => Ok(()),
        };
        if let Err(e) = outcome {
            self.result = Err(e.to_string());
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(shown) = &self.shown {
            shown.window.request_redraw();
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let frames_left = match args.as_slice() {
        [] => None,
        [flag, n] if flag == "--frames" => Some(
            n.parse::<u64>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or("--frames takes a whole number ≥ 1")?,
        ),
        _ => return Err("usage: windowed [--frames N]".into()),
    };
    let mut windowed = Windowed {
        frames_left,
        frames_shown: 0,
        shown: None,
        result: Ok(()),
    };
    EventLoop::new()?.run_app(&mut windowed)?;
    windowed.result?;
    println!("windowed: showed {} frames", windowed.frames_shown);
    Ok(())
}
