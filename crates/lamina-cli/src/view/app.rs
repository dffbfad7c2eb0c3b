//! The winit application and its event loop: `lamina view` from the arguments' checks to the
//! window's close.

use super::animation::scene_at;
use super::args::{self, ViewArgs, NO_DISPLAY};
use super::viewer::Viewer;
use anyhow::{anyhow, Context as _, Result};
use lamina_core::scene::Scene;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

/// Runs `lamina view`.
pub fn run(args: &ViewArgs, adapter: Option<&str>) -> Result<()> {
    args::check(args)?;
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
