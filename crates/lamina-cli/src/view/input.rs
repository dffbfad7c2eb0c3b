//! Keys and mouse: the viewer's shortcuts, the camera's drag, pan, zoom and fly keys.

use super::camera::{Controller, Mode};
use super::panel::Controls;
use std::collections::HashSet;
use winit::event::{ElementState, KeyEvent, MouseButton, MouseScrollDelta, WindowEvent};
use winit::keyboard::{KeyCode, PhysicalKey};

/// What is held down, and where the cursor was.
#[derive(Default)]
pub struct Input {
    /// Held keys (the fly mode's movement keys among them).
    keys: HashSet<KeyCode>,
    cursor: Option<(f64, f64)>,
    buttons: HashSet<MouseButton>,
}

impl Input {
    /// Handles a keyboard or mouse event (others are ignored); `false` when Escape asks the
    /// viewer to close.
    pub fn handle(
        &mut self,
        event: WindowEvent,
        controls: &mut Controls,
        controller: &mut Controller,
    ) -> bool {
        match event {
            WindowEvent::KeyboardInput { event, .. } => return self.key(&event, controls),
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
                        controller.drag(dx, dy);
                    } else if self.buttons.contains(&MouseButton::Right) {
                        let height = controls.choice.height as f32;
                        controller.pan(dx, dy, height);
                    }
                }
                self.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                controller.zoom(steps);
            }
            _ => {}
        }
        true
    }

    /// A key pressed or released: the shortcuts act on the first press; `false` for Escape.
    fn key(&mut self, event: &KeyEvent, controls: &mut Controls) -> bool {
        let PhysicalKey::Code(code) = event.physical_key else {
            return true;
        };
        if event.state != ElementState::Pressed {
            self.keys.remove(&code);
            return true;
        }
        self.keys.insert(code);
        if event.repeat {
            return true;
        }
        match code {
            KeyCode::F12 => controls.screenshot_requested = true,
            KeyCode::Space => controls.paused = !controls.paused,
            KeyCode::KeyV => controls.vsync = !controls.vsync,
            KeyCode::KeyF => controls.frame_requested = true,
            KeyCode::KeyC => {
                controls.camera = match controls.camera {
                    Mode::Orbit => Mode::Fly,
                    Mode::Fly => Mode::Orbit,
                }
            }
            KeyCode::Escape => return false,
            _ => {}
        }
        true
    }

    /// The fly mode's direction from the held keys: D/A right, E/Q up, W/S forward.
    pub fn fly_direction(&self) -> glam::Vec3 {
        let held = |k| self.keys.contains(&k);
        let axis = |plus, minus| f32::from(u8::from(held(plus))) - f32::from(u8::from(held(minus)));
        glam::Vec3::new(
            axis(KeyCode::KeyD, KeyCode::KeyA),
            axis(KeyCode::KeyE, KeyCode::KeyQ),
            axis(KeyCode::KeyW, KeyCode::KeyS),
        )
    }
}
