//! `lamina view --tour`: the camera goes round a loop of waypoints by itself, one leg every
//! [`LEG_SECONDS`] of the viewer's clock, eased in and out at each waypoint. A built-in scene
//! with a tour of its own (`lamina_core::scene::procedural::tour`: `glass`) follows it; any
//! other scene gets a turntable: its own camera turned about the vertical through its target,
//! a quarter turn a leg.

use glam::{Mat3, Vec3};
use lamina_core::scene::Camera;

/// Seconds from one waypoint to the next.
pub const LEG_SECONDS: f32 = 4.0;

/// A closed loop of camera waypoints.
#[derive(Clone, Debug)]
pub struct Tour {
    waypoints: Vec<Camera>,
}

impl Tour {
    /// The tour of scene `spec`, whose own camera is `camera`.
    pub fn for_scene(spec: &str, camera: Camera) -> Self {
        let waypoints =
            lamina_core::scene::procedural::tour(spec).unwrap_or_else(|| turntable(camera));
        Self { waypoints }
    }

    /// The camera `seconds` into the tour (looping; negative times count as 0).
    pub fn camera_at(&self, seconds: f32) -> Camera {
        let n = self.waypoints.len();
        let legs = seconds.max(0.0) / LEG_SECONDS;
        let leg = legs.floor();
        let i = (leg as usize) % n;
        let (a, b) = (self.waypoints[i], self.waypoints[(i + 1) % n]);
        let t = legs - leg;
        let eased = t * t * (3.0 - 2.0 * t);
        let mix = |p: [f32; 3], q: [f32; 3]| Vec3::from(p).lerp(Vec3::from(q), eased).into();
        Camera {
            eye: mix(a.eye, b.eye),
            target: mix(a.target, b.target),
            ..a
        }
    }
}

/// Four waypoints: `camera`, and it turned by a quarter, a half and three quarters of a turn
/// about the vertical through its target.
fn turntable(camera: Camera) -> Vec<Camera> {
    let (eye, target) = (Vec3::from(camera.eye), Vec3::from(camera.target));
    (0..4)
        .map(|k| {
            let turn = Mat3::from_rotation_y(k as f32 * std::f32::consts::FRAC_PI_2);
            Camera {
                eye: (target + turn * (eye - target)).into(),
                ..camera
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f32; 3], b: [f32; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-5)
    }

    #[test]
    fn the_glass_tour_passes_its_waypoints_and_loops() {
        let scene = lamina_core::scene::procedural::builtin("glass").unwrap();
        let tour = Tour::for_scene("glass", scene.camera);
        let waypoints = lamina_core::scene::procedural::glass_tour();
        assert_eq!(
            tour.camera_at(0.0),
            scene.camera,
            "it starts at the scene's camera"
        );
        for (k, w) in waypoints.iter().enumerate() {
            let c = tour.camera_at(k as f32 * LEG_SECONDS);
            assert!(
                close(c.eye, w.eye) && close(c.target, w.target),
                "waypoint {k}"
            );
        }
        let lap = waypoints.len() as f32 * LEG_SECONDS;
        assert!(
            close(tour.camera_at(lap).eye, scene.camera.eye),
            "back to the start"
        );
        // Halfway along a leg, halfway between its ends (the easing is symmetric).
        let mid = tour.camera_at(0.5 * LEG_SECONDS);
        let half: [f32; 3] =
            ((Vec3::from(waypoints[0].eye) + Vec3::from(waypoints[1].eye)) * 0.5).into();
        assert!(close(mid.eye, half), "{:?} vs {half:?}", mid.eye);
    }

    #[test]
    fn other_scenes_turn_about_their_target_at_their_distance() {
        let camera = Camera {
            eye: [0.0, 2.0, 5.0],
            target: [0.0, 1.0, 0.0],
            ..Camera::default()
        };
        let tour = Tour::for_scene("teapot", camera);
        let quarter = tour.camera_at(LEG_SECONDS);
        assert!(close(quarter.eye, [5.0, 2.0, 0.0]), "{:?}", quarter.eye);
        for s in [0.3, 1.7, 5.5, 9.9, 14.2] {
            let c = tour.camera_at(s);
            let (e, t) = (Vec3::from(c.eye), Vec3::from(c.target));
            assert_eq!(c.target, camera.target);
            assert!((e.y - 2.0).abs() < 1e-5, "stays at the camera's height");
            // Eased chords stay inside the circle: the distance never grows past the start's.
            assert!((e - t).length() <= Vec3::new(0.0, 1.0, 5.0).length() + 1e-4);
        }
    }
}
