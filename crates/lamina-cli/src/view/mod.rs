//! `lamina view`: an interactive window on the same renderer `lamina render` uses.
//!
//! A winit window with a wgpu surface. Each frame the library's [`lamina::Renderer::submit`]
//! records and submits the frame without reading anything back; a full-screen pass ([`blit`])
//! copies [`lamina::Renderer::output_texture`] onto the surface in whatever format the surface
//! reports, and egui draws the panel ([`panel`]) on top. The statistics arrive a few frames
//! late through [`lamina::Renderer::poll_stats`], so the window never waits for the GPU's
//! counters. Only the depth-complexity view reads the lists back each frame (a stall), since
//! it needs every pixel's list length.
//!
//! A change of the GI mode, its settings or the debug view rebuilds only the GI passes
//! ([`lamina::Renderer::set_gi`]; the scene is uploaded again only when mode shadowed first
//! needs its blocker triangles). A change of size or of another renderer setting rebuilds the
//! [`lamina::Renderer`] (targets and buffers; its pipelines come from the device's cache) and
//! uploads the scene again; nothing else is rebuilt. Animated scenes (`mecha`, `moving`) are rebuilt for the animation time each frame
//! unless paused.
//!
//! For tests and scripts: `--frames N` exits after N frames, `--screenshot` saves the last
//! frame's image, `--test-resize`/`--test-technique`/`--test-cycles` resize the window and
//! switch the technique mid-run and print the resident memory after each cycle.

mod blit;
mod camera;
mod panel;

use anyhow::{anyhow, bail, Context as _, Result};
use camera::{Controller, Mode};
use clap::Args;
use lamina::TechniqueKind;
use lamina_core::scene::Scene;
use panel::{Controls, DebugView, RendererChoice, Stats};
use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// What `lamina view` says when there is no window system to open a window on.
const NO_DISPLAY: &str = "`lamina view` needs a display (X11 or Wayland) and found none \
(DISPLAY and WAYLAND_DISPLAY are unset or unusable); use `lamina render` to render the scene \
to a PNG instead, or run the viewer under a virtual display: `xvfb-run lamina view ...`";

/// The first frame of a `--test-*` script (the first frames warm the caches up).
const SCRIPT_START: u64 = 3;
/// Animation seconds per frame when `--frames` is given, so scripted runs are reproducible.
const SCRIPTED_FRAME_SECONDS: f32 = 1.0 / 30.0;

/// Arguments of `lamina view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// A built-in scene name (see `lamina render --list-scenes`), a .toml scene, or a bare
    /// .obj/.gltf/.glb model.
    #[arg(long, default_value = "default")]
    scene: String,
    /// Transparency technique to start with (the panel switches it).
    #[arg(long, default_value = "linked-list", value_parser = crate::parse_technique)]
    technique: TechniqueKind,
    /// Window width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Window height in pixels.
    #[arg(long, default_value_t = 800)]
    height: u32,
    /// MSAA samples per pixel to start with.
    #[arg(long, default_value_t = 1, value_name = "N")]
    msaa: u32,
    /// One-bounce indirect illumination to start with: off, indirect or shadowed [default: the
    /// scene's own GI settings, else shadowed when the scene has lights, else off, as `lamina
    /// render`].
    #[arg(long, value_name = "MODE", value_parser = lamina_core::gi::GiMode::from_name)]
    gi: Option<lamina_core::gi::GiMode>,
    /// Animation time to start at, in seconds.
    #[arg(long, default_value_t = 0.0, value_name = "SECONDS")]
    time: f32,
    /// Start with the animation paused (Space toggles).
    #[arg(long)]
    paused: bool,
    /// Start without vsync (V toggles).
    #[arg(long)]
    no_vsync: bool,
    /// Exit after N frames (for scripts and tests); animation then advances 1/30 s per frame.
    #[arg(long, value_name = "N")]
    frames: Option<u64>,
    /// Save the last frame's image (the 3D view, without the panel) to this PNG on exit.
    #[arg(long, value_name = "PNG")]
    screenshot: Option<PathBuf>,
    /// Save the whole window (the 3D view and the panel) to this PNG on exit, where the surface
    /// allows copies from it.
    #[arg(long, value_name = "PNG")]
    window_screenshot: Option<PathBuf>,
    /// Test script: resize the window to WxH and back during each cycle.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    test_resize: Option<(u32, u32)>,
    /// Test script: switch to this technique and back during each cycle.
    #[arg(long, value_name = "NAME", value_parser = crate::parse_technique)]
    test_technique: Option<TechniqueKind>,
    /// Test script: how many resize/technique cycles to run; the resident memory is printed
    /// after each (`view: rss after cycle K: X MiB`).
    #[arg(long, default_value_t = 1, value_name = "N")]
    test_cycles: u32,
}

/// Parses `WxH`.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got '{text}'"))?;
    let parse = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| n > 0)
            .ok_or_else(|| format!("expected a positive whole number, got '{s}' in '{text}'"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Runs `lamina view`.
pub fn run(args: &ViewArgs, adapter: Option<&str>) -> Result<()> {
    if args.width == 0 || args.height == 0 {
        bail!(
            "--width and --height must be at least 1 (got {}×{})",
            args.width,
            args.height
        );
    }
    if args.frames == Some(0) {
        bail!("--frames must be at least 1");
    }
    if !args.time.is_finite() {
        bail!("--time must be a finite number of seconds");
    }
    if cfg!(all(unix, not(target_os = "macos")))
        && std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty())
        && std::env::var_os("WAYLAND_DISPLAY").is_none_or(|d| d.is_empty())
    {
        bail!("{NO_DISPLAY}");
    }
    let scene = scene_at(&args.scene, args.time)
        .with_context(|| format!("loading scene '{}'", args.scene))?;
    let event_loop = EventLoop::new().map_err(|e| anyhow!("{NO_DISPLAY} ({e})"))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        args,
        adapter: adapter.map(str::to_owned),
        scene,
        state: None,
        result: Ok(()),
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    app.result
}

/// The scene `spec` at animation time `time`: built-in animated scenes are rebuilt for the
/// time, everything else is loaded as `lamina render` loads it.
fn scene_at(spec: &str, time: f32) -> Result<Scene> {
    Ok(lamina_core::scene::resolve_at(spec, time)?)
}

/// Whether `spec` names an animated built-in scene.
fn is_animated(spec: &str) -> bool {
    lamina_core::scene::procedural::is_animated(spec)
}

/// The winit application: nothing until the event loop resumes, then a window and its state.
struct App<'a> {
    args: &'a ViewArgs,
    adapter: Option<String>,
    scene: Scene,
    state: Option<Viewer>,
    result: Result<()>,
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match Viewer::new(event_loop, self.args, self.adapter.as_deref(), &self.scene) {
            Ok(viewer) => self.state = Some(viewer),
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(viewer) = self.state.as_mut() else {
            return;
        };
        match viewer.window_event(self.args, &mut self.scene, event) {
            Ok(true) => {}
            Ok(false) => event_loop.exit(),
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(viewer) = &self.state {
            viewer.window.request_redraw();
        }
    }
}

/// The pieces of the scene the viewer holds on the GPU.
struct Gpu {
    ctx: lamina::gpu::Context,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    present_modes: Vec<wgpu::PresentMode>,
    blit: blit::Blit,
    egui: egui_wgpu::Renderer,
}

/// The renderer for the current [`RendererChoice`] and the scene uploaded for it.
struct Frame {
    choice: RendererChoice,
    renderer: lamina::Renderer,
    scene: lamina::GpuScene,
    /// The depth-complexity image, when that view is on.
    heat: Option<wgpu::Texture>,
}

/// One open window and everything drawn into it.
struct Viewer {
    window: Arc<Window>,
    gpu: Gpu,
    egui_state: egui_winit::State,
    frame: Option<Frame>,
    controls: Controls,
    stats: Stats,
    controller: Controller,
    /// Held movement keys (fly mode).
    keys: HashSet<KeyCode>,
    cursor: Option<(f64, f64)>,
    buttons: HashSet<MouseButton>,
    time: f32,
    scene_time: f32,
    last_frame: Instant,
    frames: u64,
    screenshots: u32,
    script: Vec<(u64, Action)>,
}

/// One step of a `--test-*` script.
#[derive(Clone, Copy, Debug)]
enum Action {
    Resize(u32, u32),
    Technique(TechniqueKind),
    /// A cycle ended: print the resident memory.
    Report(u32),
}

impl Viewer {
    fn new(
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
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.ctx.limits().max_texture_dimension_2d as usize),
        );
        let size = window.inner_size();
        let controls = Controls {
            choice: RendererChoice {
                width: size.width.max(1),
                height: size.height.max(1),
                technique: args.technique,
                msaa: args.msaa,
                alloc: lamina::Alloc::Atomic,
                sort: lamina::SortMethod::Insertion,
                pool_fragments: None,
                pool_growth: true,
                capture_lists: false,
                gi: {
                    let base = crate::gi_args::scene_default(scene);
                    lamina_core::gi::GiSettings {
                        mode: args.gi.unwrap_or(base.mode),
                        ..base
                    }
                },
                output: lamina_core::gi::OutputView::Final,
            },
            view: DebugView::Frame(lamina_core::gi::OutputView::Final),
            camera: Mode::Orbit,
            paused: args.paused,
            vsync: !args.no_vsync,
            frame_requested: false,
            screenshot_requested: false,
        };
        let stats = Stats {
            adapter: format!("{} ({:?})", gpu.ctx.info.name, gpu.ctx.info.backend),
            surface: format!("{:?}, {:?}", gpu.config.format, gpu.config.present_mode),
            triangles: scene.triangle_count(),
            ..Stats::default()
        };
        eprintln!(
            "view: {} on {}; surface {}",
            args.scene, stats.adapter, stats.surface
        );
        let bounds = scene.bounds().unwrap_or(([-1.0; 3], [1.0; 3]));
        Ok(Self {
            controller: Controller::new(scene.camera, bounds),
            window,
            gpu,
            egui_state,
            frame: None,
            controls,
            stats,
            keys: HashSet::new(),
            cursor: None,
            buttons: HashSet::new(),
            time: args.time,
            scene_time: args.time,
            last_frame: Instant::now(),
            frames: 0,
            screenshots: 0,
            script: script(args),
        })
    }

    /// Handles one window event; `Ok(false)` ends the viewer.
    fn window_event(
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
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return Ok(true);
                };
                if event.state == ElementState::Pressed {
                    self.keys.insert(code);
                    if !event.repeat {
                        match code {
                            KeyCode::F12 => self.controls.screenshot_requested = true,
                            KeyCode::Space => self.controls.paused = !self.controls.paused,
                            KeyCode::KeyV => self.controls.vsync = !self.controls.vsync,
                            KeyCode::KeyF => self.controls.frame_requested = true,
                            KeyCode::KeyC => {
                                self.controls.camera = match self.controls.camera {
                                    Mode::Orbit => Mode::Fly,
                                    Mode::Fly => Mode::Orbit,
                                }
                            }
                            KeyCode::Escape => return Ok(false),
                            _ => {}
                        }
                    }
                } else {
                    self.keys.remove(&code);
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                if state == ElementState::Pressed {
                    self.buttons.insert(button);
                } else {
                    self.buttons.remove(&button);
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.cursor {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    if self.buttons.contains(&MouseButton::Left) {
                        self.controller.drag(dx, dy);
                    } else if self.buttons.contains(&MouseButton::Right) {
                        let height = self.controls.choice.height as f32;
                        self.controller.pan(dx, dy, height);
                    }
                }
                self.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.controller.zoom(steps);
            }
            _ => {}
        }
        Ok(true)
    }

    /// Draws one frame; `Ok(false)` when `--frames` frames are done.
    fn redraw(&mut self, args: &ViewArgs, scene: &mut Scene) -> Result<bool> {
        let now = Instant::now();
        let seconds = (now - self.last_frame).as_secs_f32().min(0.25);
        self.last_frame = now;
        if seconds > 0.0 {
            let fps = 1.0 / f64::from(seconds);
            self.stats.fps = if self.stats.fps == 0.0 {
                fps
            } else {
                0.9 * self.stats.fps + 0.1 * fps
            };
        }
        self.run_script();
        self.apply_controls(args, seconds);
        if is_animated(&args.scene) && self.scene_time != self.time {
            *scene = scene_at(&args.scene, self.time)?;
            self.scene_time = self.time;
            if let Some(frame) = self.frame.as_mut() {
                frame.scene = frame.renderer.upload(&self.gpu.ctx, scene)?;
            }
        }
        self.stats.time = self.time;
        self.ensure_renderer(scene)?;
        let camera = self.controller.camera();
        self.render_scene(&camera)?;
        let done = args.frames.is_some_and(|n| self.frames + 1 >= n)
            && self.script.iter().all(|&(at, _)| at <= self.frames);
        let save = if done {
            args.screenshot.clone()
        } else if std::mem::take(&mut self.controls.screenshot_requested) {
            self.screenshots += 1;
            Some(PathBuf::from(format!(
                "lamina-view-{}.png",
                self.screenshots
            )))
        } else {
            None
        };
        let window_shot = if done {
            args.window_screenshot.as_deref()
        } else {
            None
        };
        self.present(window_shot)?;
        if let Some(path) = save {
            self.save_screenshot(&path)?;
        }
        self.frames += 1;
        Ok(!done)
    }

    /// Runs the script's actions due this frame.
    fn run_script(&mut self) {
        let frame = self.frames;
        let due: Vec<Action> = self
            .script
            .iter()
            .filter(|&&(at, _)| at == frame)
            .map(|&(_, a)| a)
            .collect();
        for action in due {
            match action {
                Action::Resize(w, h) => {
                    // Applied when the window system answers with a Resized event.
                    let _ = self
                        .window
                        .request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                }
                Action::Technique(t) => {
                    eprintln!("view: technique {t}");
                    self.controls.choice.technique = t;
                }
                Action::Report(cycle) => {
                    if let Some(rss) = resident_mib() {
                        eprintln!("view: rss after cycle {cycle}: {rss:.1} MiB");
                    }
                }
            }
        }
    }

    /// Applies the panel's and the keys' changes that need no new renderer.
    fn apply_controls(&mut self, args: &ViewArgs, seconds: f32) {
        self.controller.mode = self.controls.camera;
        if std::mem::take(&mut self.controls.frame_requested) {
            self.controller.frame_scene();
        }
        let held = |k| self.keys.contains(&k);
        let axis = |plus, minus| f32::from(u8::from(held(plus))) - f32::from(u8::from(held(minus)));
        if self.controller.mode == Mode::Fly {
            let direction = glam::Vec3::new(
                axis(KeyCode::KeyD, KeyCode::KeyA),
                axis(KeyCode::KeyE, KeyCode::KeyQ),
                axis(KeyCode::KeyW, KeyCode::KeyS),
            );
            self.controller.fly(direction, seconds);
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
            self.stats.surface = format!(
                "{:?}, {:?}",
                self.gpu.config.format, self.gpu.config.present_mode
            );
        }
        match self.controls.view {
            DebugView::Frame(output) => {
                self.controls.choice.capture_lists = false;
                self.controls.choice.output = output;
            }
            DebugView::DepthComplexity => {
                self.controls.choice.capture_lists = true;
                self.controls.choice.output = lamina_core::gi::OutputView::Final;
            }
        }
    }

    /// Builds the renderer (and uploads the scene) when the choice changed; a choice the
    /// adapter refuses is reported in the panel and the previous one kept.
    fn ensure_renderer(&mut self, scene: &Scene) -> Result<()> {
        let wanted = self.controls.choice;
        if self.frame.as_ref().is_some_and(|f| f.choice == wanted) {
            return Ok(());
        }
        let ctx = &self.gpu.ctx;
        // Only the GI mode, settings or view changed: rebuild the GI passes alone.
        if let Some(frame) = self.frame.as_mut().filter(|f| {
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
                    self.stats.error = Some(format!("{e}"));
                    self.controls.choice = frame.choice;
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
                self.stats.error = None;
                self.stats.stats = None;
                self.stats.pass_ms.clear();
                self.frame = Some(Frame {
                    choice: wanted,
                    renderer,
                    scene: gpu_scene,
                    heat: None,
                });
                Ok(())
            }
            Err(e) => match &self.frame {
                // Keep the last working renderer at the new size if only the size is new.
                Some(previous) => {
                    self.stats.error = Some(format!("{e}"));
                    let mut back = previous.choice;
                    back.width = wanted.width;
                    back.height = wanted.height;
                    back.capture_lists = wanted.capture_lists;
                    back.output = wanted.output;
                    if back == wanted || back == previous.choice {
                        self.controls.choice = previous.choice;
                        return Ok(());
                    }
                    self.controls.choice = back;
                    self.ensure_renderer(scene)
                }
                None => Err(anyhow::Error::new(e).context("building the renderer")),
            },
        }
    }

    /// Renders the scene into the renderer's output (or the heat map) and collects statistics.
    fn render_scene(&mut self, camera: &lamina_core::scene::Camera) -> Result<()> {
        let Some(frame) = self.frame.as_mut() else {
            return Ok(());
        };
        let ctx = &self.gpu.ctx;
        self.stats.note = None;
        if frame.choice.capture_lists {
            match frame.renderer.render(ctx, &frame.scene, camera) {
                Ok(out) => {
                    self.stats.stats = Some(out.stats);
                    self.stats.pass_ms = out.pass_ms;
                    self.stats.latency_frames = 0;
                    frame.heat = out
                        .capture
                        .and_then(|c| heat_texture(ctx, &frame.choice, &c));
                    if frame.heat.is_none() {
                        self.stats.note = Some(
                            "the heat map needs one list per pixel (no MSAA per-sample nodes)"
                                .into(),
                        );
                    }
                }
                Err(lamina::Error::InvalidSetting { reason, .. }) => {
                    // This technique keeps no lists: show the image and say why.
                    self.controls.view = DebugView::Frame(lamina_core::gi::OutputView::Final);
                    self.stats.error = Some(format!("depth complexity: {reason}"));
                }
                Err(e) => return Err(e.into()),
            }
            return Ok(());
        }
        frame.heat = None;
        frame.renderer.submit(ctx, &frame.scene, camera)?;
        if let Some(report) = frame.renderer.poll_stats(ctx)? {
            self.stats.stats = Some(report.stats);
            self.stats.pass_ms = report.pass_ms;
            self.stats.latency_frames = report.latency_frames;
        }
        Ok(())
    }

    /// The image the window shows: the heat map when that view is on, else the output.
    fn shown_texture(&self) -> Option<&wgpu::Texture> {
        let frame = self.frame.as_ref()?;
        Some(
            frame
                .heat
                .as_ref()
                .unwrap_or_else(|| frame.renderer.output_texture()),
        )
    }

    /// Blits the image, draws the panel over it and presents; with `window_shot`, also saves
    /// the window's pixels there.
    fn present(&mut self, window_shot: Option<&std::path::Path>) -> Result<()> {
        let raw_input = self.egui_state.take_egui_input(&self.window);
        let egui_ctx = self.egui_state.egui_ctx().clone();
        let mut output = egui_ctx.run_pass(raw_input, |ctx| {
            panel::show(ctx, &mut self.controls, &self.stats);
        });
        self.egui_state
            .handle_platform_output(&self.window, output.platform_output);
        let primitives = egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        // egui's texture changes are applied now, whether or not this frame reaches the
        // screen; the textures it frees go once this frame's commands are submitted.
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.gpu
                    .egui
                    .update_texture(&self.gpu.ctx.device, &self.gpu.ctx.queue, *id, delta);
            }
        }
        let free = std::mem::take(&mut textures.free);
        textures.clear();
        let presented = self.draw(&primitives, output.pixels_per_point, window_shot);
        for id in &free {
            self.gpu.egui.free_texture(id);
        }
        presented
    }

    /// Acquires the surface, blits the image, draws egui's `primitives` and presents.
    fn draw(
        &mut self,
        primitives: &[egui::ClippedPrimitive],
        pixels_per_point: f32,
        window_shot: Option<&std::path::Path>,
    ) -> Result<()> {
        let surface_texture = match self.gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.gpu.reconfigure();
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(())
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                self.gpu.ctx.check_faults()?;
                return Ok(());
            }
        };
        let device = &self.gpu.ctx.device;
        let queue = &self.gpu.ctx.queue;
        let target = surface_texture.texture.create_view(&Default::default());
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.gpu.config.width, self.gpu.config.height],
            pixels_per_point,
        };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view.present"),
        });
        if let Some(frame) = &self.frame {
            let texture = frame
                .heat
                .as_ref()
                .unwrap_or_else(|| frame.renderer.output_texture());
            self.gpu.blit.draw(device, &mut encoder, texture, &target);
        }
        let extra = self
            .gpu
            .egui
            .update_buffers(device, queue, &mut encoder, primitives, &screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view.egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            self.gpu
                .egui
                .render(&mut pass.forget_lifetime(), primitives, &screen);
        }
        let copy = match window_shot {
            Some(_)
                if self
                    .gpu
                    .config
                    .usage
                    .contains(wgpu::TextureUsages::COPY_SRC) =>
            {
                Some(lamina::gpu::readback::TextureCopy::record(
                    device,
                    &mut encoder,
                    &surface_texture.texture,
                    4,
                ))
            }
            Some(path) => bail!(
                "this surface does not allow copies from it; cannot save {}",
                path.display()
            ),
            None => None,
        };
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        self.window.pre_present_notify();
        let (width, height, format) = (
            surface_texture.texture.width(),
            surface_texture.texture.height(),
            surface_texture.texture.format(),
        );
        queue.present(surface_texture);
        if let (Some(copy), Some(path)) = (copy, window_shot) {
            let mut pixels = copy.read(&self.gpu.ctx)?;
            if matches!(
                format,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
            ) {
                pixels.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
            }
            pixels.chunks_exact_mut(4).for_each(|p| p[3] = 255);
            lamina::image::write_png(path, width, height, &pixels)
                .with_context(|| format!("saving the window screenshot {}", path.display()))?;
            eprintln!(
                "view: saved the window ({width}×{height}) to {}",
                path.display()
            );
        }
        self.gpu.ctx.check_faults()?;
        Ok(())
    }

    /// Saves the image the window shows (without the panel) as a PNG.
    fn save_screenshot(&self, path: &std::path::Path) -> Result<()> {
        let texture = self
            .shown_texture()
            .ok_or_else(|| anyhow!("no frame was rendered to save"))?;
        let ctx = &self.gpu.ctx;
        let mut encoder = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("view.screenshot"),
            });
        let copy =
            lamina::gpu::readback::TextureCopy::record(&ctx.device, &mut encoder, texture, 4);
        ctx.queue.submit([encoder.finish()]);
        let rgba8 = copy.read(ctx)?;
        lamina::image::write_png(path, texture.width(), texture.height(), &rgba8)
            .with_context(|| format!("saving the screenshot {}", path.display()))?;
        eprintln!(
            "view: saved {}×{} screenshot {}",
            texture.width(),
            texture.height(),
            path.display()
        );
        Ok(())
    }
}

impl Gpu {
    /// Opens a device that can present to `window`'s surface and configures the surface.
    fn new(window: Arc<Window>, adapter: Option<&str>, vsync: bool) -> Result<Self> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        let instance = lamina::gpu::instance_with(backends);
        let size = window.inner_size();
        let surface = instance
            .create_surface(window)
            .map_err(|e| anyhow!("creating a wgpu surface for the window: {e}"))?;
        let adapter = lamina::gpu::choose_adapter(
            &instance,
            adapter,
            &lamina::TechniqueKind::LinkedList.requirements(),
        )?;
        if !adapter.is_surface_supported(&surface) {
            bail!(
                "the adapter '{}' cannot present to this window; pick another with --adapter \
                 (see `lamina info`), or use `lamina render`",
                adapter.get_info().name
            );
        }
        let caps = surface.get_capabilities(&adapter);
        // egui blends in gamma space and wants a linear (non-sRGB) target; the blit encodes
        // sRGB itself there. An sRGB-only surface works too (the blit then stores linear).
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| anyhow!("the window's surface reports no texture format"))?;
        let ctx = lamina::gpu::Context::open(adapter)?;
        let config = wgpu::SurfaceConfiguration {
            // COPY_SRC where offered, for --window-screenshot.
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | (caps.usages & wgpu::TextureUsages::COPY_SRC),
            format,
            color_space: Default::default(),
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: if vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: Vec::new(),
        };
        let mut gpu = Self {
            blit: blit::Blit::new(&ctx, format)?,
            egui: egui_wgpu::Renderer::new(&ctx.device, format, Default::default()),
            present_modes: caps.present_modes,
            surface,
            config,
            ctx,
        };
        gpu.reconfigure();
        Ok(gpu)
    }

    fn reconfigure(&mut self) {
        self.config.present_mode = self.resolved_present_mode(self.config.present_mode);
        self.surface.configure(&self.ctx.device, &self.config);
    }

    fn resize(&mut self, width: u32, height: u32) {
        self.config.width = width;
        self.config.height = height;
        self.reconfigure();
    }

    /// The vsync choice the current present mode stands for.
    fn wanted_present_mode(&self) -> wgpu::PresentMode {
        match self.config.present_mode {
            wgpu::PresentMode::Fifo
            | wgpu::PresentMode::FifoRelaxed
            | wgpu::PresentMode::AutoVsync => wgpu::PresentMode::AutoVsync,
            _ => wgpu::PresentMode::AutoNoVsync,
        }
    }

    fn set_present_mode(&mut self, mode: wgpu::PresentMode) {
        self.config.present_mode = mode;
        self.reconfigure();
    }

    /// A present mode the surface reports for `mode` (the `Auto` modes as wgpu resolves them:
    /// vsync falls back to `Fifo`, no-vsync prefers `Immediate`, then `Mailbox`, then `Fifo`).
    fn resolved_present_mode(&self, mode: wgpu::PresentMode) -> wgpu::PresentMode {
        use wgpu::PresentMode as P;
        let has = |m| self.present_modes.contains(&m);
        match mode {
            P::AutoVsync => P::Fifo,
            P::AutoNoVsync => [P::Immediate, P::Mailbox]
                .into_iter()
                .find(|&m| has(m))
                .unwrap_or(P::Fifo),
            m if has(m) => m,
            _ => P::Fifo,
        }
    }
}

/// The depth-complexity heat map of captured lists, as a texture the blit can show: fragments
/// per pixel on the bench's ramp, scaled to the frame's maximum; `None` when the lists are not
/// one per pixel.
fn heat_texture(
    ctx: &lamina::gpu::Context,
    choice: &RendererChoice,
    capture: &lamina::ListCapture,
) -> Option<wgpu::Texture> {
    let (w, h) = (choice.width, choice.height);
    if capture.heads.len() != (w * h) as usize {
        return None;
    }
    let c = crate::bench::measure::DepthComplexity::from_lists(&capture.heads, &capture.nodes);
    let mut rgba8 = Vec::with_capacity(c.counts.len() * 4);
    for &n in &c.counts {
        let [r, g, b] = if n == 0 {
            [20, 20, 24]
        } else {
            crate::bench::chart::ramp(n as f32 / c.max.max(1) as f32)
        };
        rgba8.extend_from_slice(&[r, g, b, 255]);
    }
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("view.heat_map"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: lamina::frame::OUTPUT_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    ctx.queue.write_texture(
        texture.as_image_copy(),
        &rgba8,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * w),
            rows_per_image: Some(h),
        },
        texture.size(),
    );
    Some(texture)
}

/// The `--test-*` script: from [`SCRIPT_START`], per cycle, one action every other frame
/// (resize, switch technique, resize back, switch back), then a memory report.
fn script(args: &ViewArgs) -> Vec<(u64, Action)> {
    if args.test_resize.is_none() && args.test_technique.is_none() {
        return Vec::new();
    }
    let mut steps = Vec::new();
    let mut at = SCRIPT_START;
    for cycle in 1..=args.test_cycles.max(1) {
        let mut push = |action| {
            steps.push((at, action));
            at += 2;
        };
        if let Some((w, h)) = args.test_resize {
            push(Action::Resize(w, h));
        }
        if let Some(t) = args.test_technique {
            push(Action::Technique(t));
        }
        if args.test_resize.is_some() {
            push(Action::Resize(args.width, args.height));
        }
        if args.test_technique.is_some() {
            push(Action::Technique(args.technique));
        }
        push(Action::Report(cycle));
    }
    steps
}

/// This process's resident memory in MiB (Linux: `/proc/self/statm`).
fn resident_mib() -> Option<f64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0 / (1024.0 * 1024.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("96x64"), Ok((96, 64)));
        assert_eq!(parse_size("7X5"), Ok((7, 5)));
        for bad in ["96", "0x4", "ax4", "4x", "-1x3"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }
}
