//! The viewer's camera controller: orbit (the default) and fly modes.
//!
//! Orbit keeps a target, a distance and two angles: dragging turns the angles, the wheel scales
//! the distance, right-dragging moves the target in the view plane. Fly keeps an eye and the
//! same two angles: the mouse turns the view, W/A/S/D (and Q/E) move. Both produce a
//! [`lamina_core::scene::Camera`], the one type the renderer takes. Until the user moves it,
//! the controller hands back the scene's own camera unchanged, so the viewer's first frames
//! match `lamina render` of the same scene exactly.

use glam::Vec3;
use lamina_core::scene::Camera;

/// Radians the view turns per pixel dragged.
const TURN_PER_PIXEL: f32 = 0.005;
/// The pitch stays this far from straight up or down, where the view's up vector degenerates.
const PITCH_LIMIT: f32 = 1.5;

/// How the camera responds to input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Turn around a target; wheel zooms; right-drag pans.
    Orbit,
    /// Move the eye with W/A/S/D/Q/E; the mouse turns the view.
    Fly,
}

/// Orbit and fly camera over one scene.
#[derive(Clone, Debug)]
pub struct Controller {
    /// The current mode.
    pub mode: Mode,
    scene_camera: Camera,
    moved: bool,
    target: Vec3,
    distance: f32,
    /// Angle about +Y of the direction from the target to the eye (0: eye on +Z).
    yaw: f32,
    /// Elevation of the eye above the target's horizontal plane.
    pitch: f32,
    /// Half the diagonal of the scene's bounds: scales movement and the clip planes.
    radius: f32,
    bounds: ([f32; 3], [f32; 3]),
}

impl Controller {
    /// A controller that starts at `camera` over a scene with bounds `bounds`.
    pub fn new(camera: Camera, bounds: ([f32; 3], [f32; 3])) -> Self {
        let (min, max) = (Vec3::from(bounds.0), Vec3::from(bounds.1));
        let mut c = Self {
            mode: Mode::Orbit,
            scene_camera: camera,
            moved: false,
            target: Vec3::ZERO,
            distance: 1.0,
            yaw: 0.0,
            pitch: 0.0,
            radius: ((max - min).length() * 0.5).max(1e-3),
            bounds,
        };
        c.look_from(camera);
        c
    }

    /// Takes the target, distance and angles from `camera`.
    fn look_from(&mut self, camera: Camera) {
        let (eye, target) = (Vec3::from(camera.eye), Vec3::from(camera.target));
        let offset = eye - target;
        self.target = target;
        self.distance = offset.length().max(1e-4);
        let dir = offset / self.distance;
        self.yaw = dir.x.atan2(dir.z);
        self.pitch = dir
            .y
            .clamp(-1.0, 1.0)
            .asin()
            .clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Unit vector from the target to the eye.
    fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    /// The camera to render with.
    pub fn camera(&self) -> Camera {
        if !self.moved {
            return self.scene_camera;
        }
        let eye = self.target + self.back() * self.distance;
        Camera {
            eye: eye.into(),
            target: self.target.into(),
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: self.scene_camera.fov_y_degrees,
            near: (self.distance - self.radius * 1.5).max(self.distance * 1e-3),
            far: self.distance + self.radius * 1.5,
        }
    }

    /// Left-drag by `(dx, dy)` pixels: orbit turns around the target, fly turns the view.
    pub fn drag(&mut self, dx: f32, dy: f32) {
        self.moved = true;
        match self.mode {
            Mode::Orbit => {
                self.yaw -= dx * TURN_PER_PIXEL;
                self.pitch = (self.pitch + dy * TURN_PER_PIXEL).clamp(-PITCH_LIMIT, PITCH_LIMIT);
            }
            Mode::Fly => {
                // Turn the view about the eye: move the target around it.
                let eye = self.target + self.back() * self.distance;
                self.yaw -= dx * TURN_PER_PIXEL;
                self.pitch = (self.pitch + dy * TURN_PER_PIXEL).clamp(-PITCH_LIMIT, PITCH_LIMIT);
                self.target = eye - self.back() * self.distance;
            }
        }
    }

    /// Right-drag by `(dx, dy)` pixels of a `height`-pixel view: moves the target (and the eye)
    /// in the view plane so the point under the cursor follows it.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        self.moved = true;
        let back = self.back();
        let right = Vec3::Y.cross(back).normalize_or_zero();
        let up = back.cross(right);
        let half_fov = (self.scene_camera.fov_y_degrees.to_radians() * 0.5).tan();
        let world_per_pixel = 2.0 * self.distance * half_fov / height.max(1.0);
        self.target += (-right * dx + up * dy) * world_per_pixel;
    }

    /// Wheel by `steps` notches (positive: towards the target). Orbit scales the distance; fly
    /// moves the eye forward.
    pub fn zoom(&mut self, steps: f32) {
        self.moved = true;
        match self.mode {
            Mode::Orbit => {
                self.distance = (self.distance * 0.9f32.powf(steps))
                    .clamp(self.radius * 1e-3, self.radius * 1e3)
            }
            Mode::Fly => self.fly(Vec3::new(0.0, 0.0, steps), 0.1),
        }
    }

    /// Fly by `(right, up, forward)` units of `seconds × radius / 2` (the W/A/S/D/Q/E keys).
    pub fn fly(&mut self, direction: Vec3, seconds: f32) {
        if direction == Vec3::ZERO {
            return;
        }
        self.moved = true;
        let back = self.back();
        let right = Vec3::Y.cross(back).normalize_or_zero();
        let step = 0.5 * self.radius * seconds;
        self.target += (right * direction.x + Vec3::Y * direction.y - back * direction.z) * step;
    }

    /// F: frames the scene's bounds from the front and slightly above.
    pub fn frame_scene(&mut self) {
        self.look_from(Camera::framing(self.bounds.0, self.bounds.1));
        self.moved = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_camera() -> Camera {
        Camera {
            eye: [1.0, 2.0, 6.0],
            target: [0.5, 0.5, 0.0],
            ..Camera::default()
        }
    }

    fn controller() -> Controller {
        Controller::new(scene_camera(), ([-1.0; 3], [1.0; 3]))
    }

    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        (Vec3::from(a) - Vec3::from(b)).length() < 1e-4
    }

    #[test]
    fn untouched_gives_the_scene_camera_and_the_angles_round_trip() {
        let mut c = controller();
        assert_eq!(c.camera(), scene_camera());
        // A drag of zero pixels switches to the controller's own camera: same eye and target.
        c.drag(0.0, 0.0);
        assert!(
            close(c.camera().eye, scene_camera().eye),
            "{:?}",
            c.camera()
        );
        assert!(close(c.camera().target, scene_camera().target));
    }

    #[test]
    fn orbit_keeps_the_distance_and_zoom_scales_it() {
        let mut c = controller();
        let d0 = (Vec3::from(c.camera().eye) - Vec3::from(c.camera().target)).length();
        c.drag(137.0, -41.0);
        let cam = c.camera();
        let d1 = (Vec3::from(cam.eye) - Vec3::from(cam.target)).length();
        assert!((d0 - d1).abs() < 1e-4, "{d0} {d1}");
        assert!(close(cam.target, scene_camera().target));
        c.zoom(2.0);
        let cam = c.camera();
        let d2 = (Vec3::from(cam.eye) - Vec3::from(cam.target)).length();
        assert!((d2 - d1 * 0.81).abs() < 1e-4, "{d2}");
        // A half turn (π / 0.005 pixels) puts the eye on the other side of the target.
        let mut c = controller();
        c.drag(0.0, 0.0);
        let before = Vec3::from(c.camera().eye) - Vec3::from(c.camera().target);
        c.drag(std::f32::consts::PI / TURN_PER_PIXEL, 0.0);
        let after = Vec3::from(c.camera().eye) - Vec3::from(c.camera().target);
        assert!((after.x + before.x).abs() < 1e-3 && (after.z + before.z).abs() < 1e-3);
        assert!((after.y - before.y).abs() < 1e-4);
    }

    #[test]
    fn fly_turns_about_the_eye_and_moves_forward() {
        let mut c = controller();
        c.mode = Mode::Fly;
        c.drag(80.0, 30.0);
        assert!(
            close(c.camera().eye, scene_camera().eye),
            "fly turns in place"
        );
        let cam = c.camera();
        let forward = (Vec3::from(cam.target) - Vec3::from(cam.eye)).normalize();
        c.fly(Vec3::Z, 1.0);
        let moved = Vec3::from(c.camera().eye) - Vec3::from(cam.eye);
        // One second forward is half the scene's radius (√3) along the view direction.
        assert!(
            (moved - forward * 0.5 * 3f32.sqrt()).length() < 1e-4,
            "{moved}"
        );
    }

    #[test]
    fn pan_moves_eye_and_target_together_in_the_view_plane() {
        let mut c = controller();
        c.drag(0.0, 0.0);
        let before = c.camera();
        c.pan(10.0, -5.0, 100.0);
        let after = c.camera();
        let de = Vec3::from(after.eye) - Vec3::from(before.eye);
        let dt = Vec3::from(after.target) - Vec3::from(before.target);
        assert!((de - dt).length() < 1e-5);
        let view = (Vec3::from(before.target) - Vec3::from(before.eye)).normalize();
        assert!(dt.dot(view).abs() < 1e-4 && dt.length() > 0.0);
    }

    #[test]
    fn frame_gives_the_framing_camera() {
        let mut c = controller();
        c.drag(500.0, 200.0);
        c.frame_scene();
        let expected = Camera::framing([-1.0; 3], [1.0; 3]);
        assert!(close(c.camera().eye, expected.eye), "{:?}", c.camera());
        assert!(close(c.camera().target, expected.target));
    }
}
