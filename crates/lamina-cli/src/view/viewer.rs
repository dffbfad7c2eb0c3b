//! One open window and the per-frame loop: input, the script, the controls applied, the
//! scene rendered, the window presented and screenshots saved.

use super::animation::{is_animated, scene_at};
use super::args::{ViewArgs, NO_DISPLAY};
use super::camera::{Controller, Mode};
use super::frame::Frame;
use super::input::Input;
use super::panel::{Controls, Stats};
use super::present::present;
use super::screenshot;
use super::script::{Script, SCRIPTED_FRAME_SECONDS};
use super::settings::{apply_view, ensure_renderer, initial_controls};
use super::surface::Gpu;
use super::tour::Tour;
use anyhow::{anyhow, Result};
use lamina_core::scene::Scene;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::event::WindowEvent;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// One open window and everything drawn into it.
pub struct Viewer {
    /// The window.
    pub window: Arc<Window>,
    gpu: Gpu,
    egui_state: egui_winit::State,
    frame: Option<Frame>,
    controls: Controls,
    stats: Stats,
    controller: Controller,
    /// `--tour`: the camera's loop, and the animation time it started at.
    tour: Option<(Tour, f32)>,
    input: Input,
    time: f32,
    scene_time: f32,
    last_frame: Instant,
    frames: u64,
    screenshots: u32,
    script: Script,
}

impl Viewer {
    /// Opens the window and its device for `scene`.
    pub fn new(
        event_loop: &ActiveEventLoop,
        args: &ViewArgs,
        adapter: Option<&str>,
        scene: &Scene,
    ) -> Result<Self> {
        let attributes = Window::default_attributes()
            .with_title(format!("lamina view — {}", args.scene))
            .with_inner_size(winit::dpi::PhysicalSize::new(args.width, args.height));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| anyhow!("{NO_DISPLAY} (creating the window: {e})"))?,
        );
        let gpu = Gpu::new(window.clone(), adapter, !args.no_vsync)?;
        let egui_state = egui_winit::State::new(
            egui::Context::default(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.ctx.limits().max_texture_dimension_2d as usize),
        );
        let size = window.inner_size();
        let mut controls = initial_controls(args, scene, (size.width, size.height));
        controls.choice.gi = crate::gi_args::without_unsupported_default(
            args.gi.is_some(),
            scene,
            &gpu.ctx,
            controls.choice.gi,
        );
        let stats = Stats::new(&gpu, scene.triangle_count());
        eprintln!(
            "view: {} on {}; surface {}",
            args.scene, stats.adapter, stats.surface
        );
        let bounds = scene.bounds().unwrap_or(([-1.0; 3], [1.0; 3]));
        Ok(Self {
            controller: Controller::new(scene.camera, bounds),
            tour: args
                .tour
                .then(|| (Tour::for_scene(&args.scene, scene.camera), args.time)),
            window,
            gpu,
            egui_state,
            frame: None,
            controls,
            stats,
            input: Input::default(),
            time: args.time,
            scene_time: args.time,
            last_frame: Instant::now(),
            frames: 0,
            screenshots: 0,
            script: Script::new(args),
        })
    }

    /// Handles one window event; `Ok(false)` ends the viewer.
    pub fn window_event(
        &mut self,
        args: &ViewArgs,
        scene: &mut Scene,
        event: WindowEvent,
    ) -> Result<bool> {
        let response = self.egui_state.on_window_event(&self.window, &event);
        match event {
            WindowEvent::CloseRequested => return Ok(false),
            // A minimised window reports 0×0: keep the last size until it comes back.
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                self.gpu.resize(size.width, size.height);
                self.controls.choice.width = size.width;
                self.controls.choice.height = size.height;
                if args.test_resize.is_some() {
                    eprintln!("view: resized to {}x{}", size.width, size.height);
                }
            }
            WindowEvent::RedrawRequested => return self.redraw(args, scene),
            _ if response.consumed => {}
            event => {
                return Ok(self
                    .input
                    .handle(event, &mut self.controls, &mut self.controller))
            }
        }
        Ok(true)
    }

    /// Draws one frame; `Ok(false)` when `--frames` frames are done.
    fn redraw(&mut self, args: &ViewArgs, scene: &mut Scene) -> Result<bool> {
        let now = Instant::now();
        let seconds = (now - self.last_frame).as_secs_f32().min(0.25);
        self.last_frame = now;
        self.stats.frame_took(seconds);
        self.script
            .run(self.frames, &self.window, &mut self.controls);
        self.apply_controls(args, seconds);
        if is_animated(&args.scene) && self.scene_time != self.time {
            *scene = scene_at(&args.scene, self.time)?;
            self.scene_time = self.time;
            if let Some(frame) = self.frame.as_mut() {
                frame.upload(&self.gpu.ctx, scene)?;
            }
        }
        self.stats.time = self.time;
        let ctx = &self.gpu.ctx;
        ensure_renderer(
            &mut self.frame,
            ctx,
            &mut self.controls.choice,
            &mut self.stats,
            scene,
        )?;
        let camera = match &self.tour {
            Some((tour, start)) => tour.camera_at(self.time - start),
            None => self.controller.camera(),
        };
        if let Some(frame) = self.frame.as_mut() {
            frame.render(ctx, &camera, &mut self.controls.view, &mut self.stats)?;
        }
        let done =
            args.frames.is_some_and(|n| self.frames + 1 >= n) && self.script.done_by(self.frames);
        let save = self.screenshot_path(args, done);
        let window_shot = if done {
            args.window_screenshot.as_deref()
        } else {
            None
        };
        present(
            &mut self.gpu,
            &self.window,
            &mut self.egui_state,
            (&mut self.controls, &self.stats),
            self.frame.as_ref().map(Frame::shown_texture),
            window_shot,
        )?;
        if let Some(path) = save {
            let texture = self
                .frame
                .as_ref()
                .map(Frame::shown_texture)
                .ok_or_else(|| anyhow!("no frame was rendered to save"))?;
            screenshot::save_texture(&self.gpu.ctx, texture, &path)?;
        }
        self.frames += 1;
        Ok(!done)
    }

    /// Where this frame's image is saved: `--screenshot` on the last frame, a numbered file
    /// after F12 or the panel's button, else nowhere.
    fn screenshot_path(&mut self, args: &ViewArgs, last: bool) -> Option<PathBuf> {
        if last {
            args.screenshot.clone()
        } else if std::mem::take(&mut self.controls.screenshot_requested) {
            self.screenshots += 1;
            Some(PathBuf::from(format!(
                "lamina-view-{}.png",
                self.screenshots
            )))
        } else {
            None
        }
    }

    /// Applies the panel's and the keys' changes that need no new renderer.
    fn apply_controls(&mut self, args: &ViewArgs, seconds: f32) {
        self.controller.mode = self.controls.camera;
        if std::mem::take(&mut self.controls.frame_requested) {
            self.controller.frame_scene();
        }
        if self.controller.mode == Mode::Fly {
            self.controller.fly(self.input.fly_direction(), seconds);
        }
        if !self.controls.paused {
            self.time += if args.frames.is_some() {
                SCRIPTED_FRAME_SECONDS
            } else {
                seconds
            };
        }
        let vsync_mode = if self.controls.vsync {
            wgpu::PresentMode::AutoVsync
        } else {
            wgpu::PresentMode::AutoNoVsync
        };
        if self.gpu.wanted_present_mode() != vsync_mode {
            self.gpu.set_present_mode(vsync_mode);
            self.stats.surface = self.gpu.describe();
        }
        apply_view(&mut self.controls);
    }
}
