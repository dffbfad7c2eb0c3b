//! The `mecha` demo scene: a walking machine under nested energy shields, built for the viewer
//! and the bench.
//!
//! It is the kind of scene the linked-list OIT of Yang, Hensley, Grün and Thibieroz (EGSR 2010)
//! and the Yang & McKee SIGGRAPH 2010 Advances talk were shown on: heavy geometry (838 360
//! triangles) with a large transparent share (321 920), and many transparent layers over a
//! large part of the screen, so that the per-pixel lists are long and their sort dominates.
//!
//! - **Opaque**: a finely tessellated body (pelvis, torso, head, arms, legs, joints), curved
//!   armour plates with thickness, a shoulder turret, and a platform underneath.
//! - **Transparent**: a double-walled glass canopy on the chest, translucent armour plates on the
//!   forearms and shins, and seven concentric energy-shield shells split into alternating gores of
//!   two tints. A ray through the middle of the frame crosses the front halves of the seven
//!   shells and both canopy walls before it reaches the torso: nine layers.
//! - **Animated** through `time_seconds`: each shield shell turns about the vertical axis at its
//!   own speed (the gores make the turn visible), the turret turns, the arms swing and a point
//!   light orbits the machine.
//!
//! Everything is deterministic; the scene for one time is always the same.

use crate::scene::camera::Camera;
use crate::scene::light::Light;
use crate::scene::mesh::{Material, Mesh};
use crate::scene::procedural::shapes::{cube, sphere};
use crate::scene::world::Scene;
use glam::{Mat4, Vec3};
use std::f32::consts::{PI, TAU};

/// One energy-shield shell: radius, turn speed (radians per second), two tints and an opacity.
type Shield = (f32, f32, [f32; 3], [f32; 3], f32);

/// The energy-shield shells, inside out.
const SHIELDS: [Shield; 7] = [
    (2.05, 0.30, [0.20, 0.65, 1.00], [0.10, 0.35, 0.90], 0.16),
    (2.25, -0.22, [0.30, 1.00, 0.75], [0.10, 0.60, 0.45], 0.14),
    (2.45, 0.17, [0.65, 0.40, 1.00], [0.35, 0.20, 0.80], 0.13),
    (2.65, -0.13, [1.00, 0.55, 0.25], [0.80, 0.30, 0.10], 0.12),
    (2.85, 0.10, [0.95, 0.95, 0.40], [0.70, 0.60, 0.15], 0.11),
    (3.05, -0.08, [0.45, 0.90, 1.00], [0.20, 0.55, 0.85], 0.10),
    (3.25, 0.06, [1.00, 0.45, 0.70], [0.75, 0.20, 0.45], 0.09),
];

/// Segments around and rings from pole to pole of each shield shell.
const SHIELD_SEGMENTS: u32 = 192;
/// See [`SHIELD_SEGMENTS`].
const SHIELD_RINGS: u32 = 96;
/// Gores (longitudinal slices) per shield shell; neighbours alternate between the two tints.
const SHIELD_GORES: u32 = 12;
/// Height of the shields' common centre, at the torso.
const SHIELD_CENTER_Y: f32 = 2.0;
/// The centre of the cockpit canopy, which the camera looks at.
const CANOPY_CENTER: [f32; 3] = [0.0, 2.15, 0.42];

/// The `mecha` scene at `time_seconds`: a walking machine under seven turning energy shields
/// (see the `mecha` module docs for what it holds and why).
pub fn mecha(time_seconds: f32) -> Scene {
    let t = if time_seconds.is_finite() {
        time_seconds
    } else {
        0.0
    };
    let mut meshes = Vec::with_capacity(64);
    body(&mut meshes, t);
    canopy(&mut meshes);
    for (i, &(radius, speed, tint_a, tint_b, alpha)) in SHIELDS.iter().enumerate() {
        let turn = Mat4::from_translation(Vec3::new(0.0, SHIELD_CENTER_Y, 0.0))
            * Mat4::from_rotation_y(speed * t + i as f32 * 0.4);
        for (k, tint) in [tint_a, tint_b].into_iter().enumerate() {
            let mut mesh = shield_gores(radius, k as u32, glass(tint, alpha));
            mesh.transform_by(&turn);
            mesh.name = format!("shield {i} tint {k}");
            meshes.push(mesh);
        }
    }
    let light_angle = 0.7 * t;
    Scene {
        camera: Camera {
            eye: [0.0, 3.0, 8.2],
            target: [0.0, CANOPY_CENTER[1], 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 60.0,
        },
        meshes,
        lights: vec![
            Light::Directional {
                direction: [-0.35, -1.0, -0.45],
                color: [1.0, 0.96, 0.9],
                intensity: 1.1,
            },
            Light::Point {
                position: [4.5 * light_angle.cos(), 4.0, 4.5 * light_angle.sin()],
                color: [0.55, 0.75, 1.0],
                intensity: 30.0,
            },
        ],
        background: [0.03, 0.035, 0.05],
        gi: None,
    }
}

/// The opaque machine and its translucent plates.
fn body(meshes: &mut Vec<Mesh>, t: f32) {
    let steel = Material::with_alpha([0.42, 0.45, 0.5], 1.0);
    let dark = Material::with_alpha([0.16, 0.17, 0.2], 1.0);
    let paint = Material::with_alpha([0.75, 0.2, 0.12], 1.0);
    let mut push = |mut mesh: Mesh, name: &str, m: Mat4| {
        mesh.transform_by(&m);
        mesh.name = name.to_owned();
        meshes.push(mesh);
    };
    let ellipsoid = |material: &Material| sphere([0.0; 3], 1.0, 160, 80, material.clone());
    let joint = |material: &Material| sphere([0.0; 3], 1.0, 96, 48, material.clone());
    let srt = |s: [f32; 3], r: Mat4, p: [f32; 3]| {
        Mat4::from_translation(Vec3::from(p)) * r * Mat4::from_scale(Vec3::from(s))
    };
    let id = Mat4::IDENTITY;

    // Platform.
    push(
        capsule(1.0, 0.5, 256, 8, dark.clone()),
        "platform",
        srt([3.6, 0.12, 3.6], id, [0.0, -0.12, 0.0]),
    );
    // Trunk: pelvis, torso, head.
    push(
        ellipsoid(&steel),
        "pelvis",
        srt([0.55, 0.3, 0.4], id, [0.0, 1.25, 0.0]),
    );
    push(
        ellipsoid(&paint),
        "torso",
        srt([0.75, 0.6, 0.55], id, [0.0, 2.05, 0.0]),
    );
    push(
        ellipsoid(&steel),
        "head",
        srt([0.28, 0.22, 0.3], id, [0.0, 2.9, 0.05]),
    );
    // Limbs: capsules along −Y from each shoulder and hip, the arms swinging with time.
    for side in [-1.0f32, 1.0] {
        let swing = 0.35 * (1.3 * t + if side < 0.0 { 0.0 } else { PI }).sin();
        let shoulder = Vec3::new(side * 0.95, 2.35, 0.0);
        let arm = Mat4::from_translation(shoulder) * Mat4::from_rotation_x(swing);
        push(
            joint(&dark),
            "shoulder",
            arm * Mat4::from_scale(Vec3::splat(0.26)),
        );
        push(
            capsule(0.16, 0.75, 128, 64, steel.clone()),
            "upper arm",
            arm * Mat4::from_translation(Vec3::new(0.0, -0.55, 0.0)),
        );
        let elbow = arm * Mat4::from_translation(Vec3::new(0.0, -1.05, 0.0));
        push(
            joint(&dark),
            "elbow",
            elbow * Mat4::from_scale(Vec3::splat(0.18)),
        );
        let forearm = elbow * Mat4::from_rotation_x(-0.5 - 0.3 * swing);
        push(
            capsule(0.14, 0.7, 128, 64, steel.clone()),
            "forearm",
            forearm * Mat4::from_translation(Vec3::new(0.0, -0.5, 0.0)),
        );
        push(
            armour_plate(0.26, 0.9, 1.2, 0.05, 64, 32, paint.clone()),
            "shoulder plate",
            arm * Mat4::from_rotation_z(side * 0.5)
                * Mat4::from_translation(Vec3::new(0.0, 0.05, 0.0)),
        );
        push(
            armour_plate(0.22, 0.55, 1.6, 0.03, 64, 32, glass([0.9, 0.4, 0.2], 0.35)),
            "forearm plate",
            forearm * Mat4::from_translation(Vec3::new(0.0, -0.5, 0.0)),
        );
        let hip = Vec3::new(side * 0.4, 1.1, 0.0);
        let stride = 0.2 * (1.3 * t + if side < 0.0 { PI } else { 0.0 }).sin();
        let leg = Mat4::from_translation(hip) * Mat4::from_rotation_x(stride);
        push(
            joint(&dark),
            "hip",
            leg * Mat4::from_scale(Vec3::splat(0.22)),
        );
        push(
            capsule(0.2, 0.55, 128, 64, steel.clone()),
            "thigh",
            leg * Mat4::from_translation(Vec3::new(0.0, -0.45, 0.0)),
        );
        let knee = leg * Mat4::from_translation(Vec3::new(0.0, -0.85, 0.0));
        push(
            joint(&dark),
            "knee",
            knee * Mat4::from_scale(Vec3::splat(0.2)),
        );
        let shin = knee * Mat4::from_rotation_x(-stride);
        push(
            capsule(0.17, 0.5, 128, 64, steel.clone()),
            "shin",
            shin * Mat4::from_translation(Vec3::new(0.0, -0.4, 0.0)),
        );
        push(
            armour_plate(0.24, 0.7, 1.7, 0.04, 64, 32, paint.clone()),
            "thigh plate",
            leg * Mat4::from_translation(Vec3::new(0.0, -0.45, 0.0)),
        );
        push(
            armour_plate(0.26, 0.6, 1.5, 0.03, 64, 32, glass([0.3, 0.8, 1.0], 0.3)),
            "shin plate",
            shin * Mat4::from_translation(Vec3::new(0.0, -0.4, 0.0)),
        );
        push(
            cube([0.0; 3], 0.5, dark.clone()),
            "foot",
            shin * srt([0.3, 0.12, 0.5], id, [0.0, -0.9, 0.1]),
        );
    }
    // Chest armour: plates wrapping the torso's sides and back.
    for k in 0..6 {
        let angle = PI * 0.35 + k as f32 * (PI * 1.3 / 5.0);
        push(
            armour_plate(0.82, 0.55, 0.8, 0.05, 64, 32, steel.clone()),
            "chest plate",
            Mat4::from_translation(Vec3::new(0.0, 2.05, 0.0)) * Mat4::from_rotation_y(angle),
        );
    }
    // A turret on the right shoulder, turning with time.
    let turret =
        Mat4::from_translation(Vec3::new(0.75, 2.95, -0.15)) * Mat4::from_rotation_y(0.9 * t);
    push(
        capsule(0.18, 0.1, 96, 24, dark.clone()),
        "turret base",
        turret,
    );
    push(
        capsule(0.05, 0.45, 48, 16, steel),
        "turret barrel",
        turret
            * Mat4::from_translation(Vec3::new(0.0, 0.05, 0.3))
            * Mat4::from_rotation_x(PI / 2.0),
    );
}

/// A transparent glass material.
fn glass(tint: [f32; 3], alpha: f32) -> Material {
    Material::with_alpha(tint, alpha)
}

/// The cockpit canopy on the chest: two nested glass ellipsoids (outer and inner wall).
fn canopy(meshes: &mut Vec<Mesh>) {
    for (name, scale, alpha) in [("canopy outer", 1.0f32, 0.22), ("canopy inner", 0.9, 0.18)] {
        let mut mesh = sphere([0.0; 3], 1.0, 128, 64, glass([0.55, 0.85, 0.95], alpha));
        mesh.transform_by(
            &(Mat4::from_translation(Vec3::from(CANOPY_CENTER))
                * Mat4::from_scale(Vec3::new(0.62, 0.5, 0.36) * scale)),
        );
        mesh.name = name.to_owned();
        meshes.push(mesh);
    }
}

/// A capsule of `radius` around the Y axis: a cylinder of half-length `half_length` with
/// hemispherical ends, `segments` around and `rings` per hemisphere, centred at the origin.
fn capsule(radius: f32, half_length: f32, segments: u32, rings: u32, material: Material) -> Mesh {
    let segments = segments.max(3);
    let rings = rings.max(1);
    // Profile from the top pole to the bottom pole: (radius, y, normal angle from +Y).
    let mut profile = Vec::with_capacity(2 * rings as usize + 2);
    for i in 0..=rings {
        let a = 0.5 * PI * i as f32 / rings as f32;
        profile.push((radius * a.sin(), half_length + radius * a.cos(), a));
    }
    for i in 0..=rings {
        let a = 0.5 * PI + 0.5 * PI * i as f32 / rings as f32;
        profile.push((radius * a.sin(), -half_length + radius * a.cos(), a));
    }
    let mut positions = Vec::with_capacity(profile.len() * (segments as usize + 1));
    let mut normals = Vec::with_capacity(positions.capacity());
    let mut uvs = Vec::with_capacity(positions.capacity());
    for (i, &(r, y, a)) in profile.iter().enumerate() {
        for j in 0..=segments {
            let phi = TAU * j as f32 / segments as f32;
            let (s, c) = phi.sin_cos();
            positions.push([r * s, y, r * c]);
            normals.push([a.sin() * s, a.cos(), a.sin() * c]);
            uvs.push([
                j as f32 / segments as f32,
                i as f32 / (profile.len() - 1) as f32,
            ]);
        }
    }
    let row = segments + 1;
    let mut indices = Vec::with_capacity(profile.len() * segments as usize * 6);
    let bands = profile.len() as u32 - 1;
    for i in 0..bands {
        for j in 0..segments {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            // The first band's top edge and the last band's bottom edge are the poles.
            if i > 0 {
                indices.extend_from_slice(&[a, b, a + 1]);
            }
            if i + 1 < bands {
                indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    Mesh {
        name: "capsule".to_owned(),
        positions,
        normals,
        uvs,
        indices,
        material,
        colors: Vec::new(),
    }
}

/// A curved plate: the part of a cylinder of `radius` around Y spanning `arc` radians (centred
/// on +Z) and `height`, with `thickness` outward, closed on every side.
fn armour_plate(
    radius: f32,
    height: f32,
    arc: f32,
    thickness: f32,
    segments: u32,
    rows: u32,
    material: Material,
) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let point = |r: f32, u: f32, v: f32| {
        let phi = (u - 0.5) * arc;
        [r * phi.sin(), (v - 0.5) * height, r * phi.cos()]
    };
    // A grid over (u, v) for a surface map; `flip` reverses the winding.
    let mut grid = |f: &dyn Fn(f32, f32) -> [f32; 3], nu: u32, nv: u32, flip: bool| {
        let base = positions.len() as u32;
        for i in 0..=nv {
            for j in 0..=nu {
                positions.push(f(j as f32 / nu as f32, i as f32 / nv as f32));
            }
        }
        let row = nu + 1;
        for i in 0..nv {
            for j in 0..nu {
                let (a, b) = (base + i * row + j, base + (i + 1) * row + j);
                let quad = if flip {
                    [a, a + 1, b, a + 1, b + 1, b]
                } else {
                    [a, b, a + 1, a + 1, b, b + 1]
                };
                indices.extend_from_slice(&quad);
            }
        }
    };
    let (inner, outer) = (radius, radius + thickness);
    grid(&|u, v| point(outer, u, v), segments, rows, true);
    grid(&|u, v| point(inner, u, v), segments, rows, false);
    // Rims: top, bottom (u along the arc, v across the thickness) and the two ends.
    let across = |r0: f32, r1: f32, w: f32| r0 + (r1 - r0) * w;
    grid(
        &|u, w| point(across(inner, outer, w), u, 1.0),
        segments,
        1,
        false,
    );
    grid(
        &|u, w| point(across(inner, outer, w), u, 0.0),
        segments,
        1,
        true,
    );
    grid(
        &|v, w| point(across(inner, outer, w), 0.0, v),
        rows,
        1,
        false,
    );
    grid(
        &|v, w| point(across(inner, outer, w), 1.0, v),
        rows,
        1,
        true,
    );
    Mesh::from_triangles("armour plate", positions, indices, material)
}

/// The gores of one shield shell of `radius` around the origin whose index has parity
/// `parity` (0 or 1): half of a [`SHIELD_SEGMENTS`] × [`SHIELD_RINGS`] sphere.
fn shield_gores(radius: f32, parity: u32, material: Material) -> Mesh {
    let mut mesh = sphere([0.0; 3], radius, SHIELD_SEGMENTS, SHIELD_RINGS, material);
    let per_gore = SHIELD_SEGMENTS / SHIELD_GORES;
    let row = SHIELD_SEGMENTS + 1;
    // A triangle's gore is the segment of its lowest-index vertex's column (each triangle spans
    // one segment; the seam column `SHIELD_SEGMENTS` only ever closes segment `SHIELD_SEGMENTS − 1`).
    let keep: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .filter(|tri| {
            let column = tri.iter().map(|&v| v % row).min().unwrap_or(0);
            (column / per_gore) % 2 == parity
        })
        .flatten()
        .copied()
        .collect();
    mesh.indices = keep;
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(scene: &Scene) -> (usize, usize) {
        let total = scene.triangle_count();
        let transparent = scene
            .meshes
            .iter()
            .filter(|m| m.is_transparent())
            .map(|m| m.indices.len() / 3)
            .sum();
        (total, transparent)
    }

    #[test]
    fn mecha_is_large_valid_and_mostly_transparent_where_it_counts() {
        let scene = mecha(0.0);
        scene.validate().expect("valid scene");
        let (total, transparent) = counts(&scene);
        assert!(total >= 500_000, "{total} triangles");
        assert!(
            transparent >= 200_000,
            "{transparent} transparent triangles"
        );
        // Exact: each shell is a 192 × 96 sphere (2·192·95 triangles), the canopy two 128 × 64.
        let shells = 7 * 2 * 192 * 95;
        let canopy = 2 * 2 * 128 * 63;
        // Four translucent plates: two faces of 64 × 32 quads, rims of 64 and of 32 quads.
        let plates = 4 * (2 * 2 * 64 * 32 + 2 * 2 * 64 + 2 * 2 * 32);
        assert_eq!(transparent, shells + canopy + plates);
    }

    #[test]
    fn shield_gores_partition_the_shell() {
        let whole = sphere(
            [0.0; 3],
            1.0,
            SHIELD_SEGMENTS,
            SHIELD_RINGS,
            Material::default(),
        );
        let a = shield_gores(1.0, 0, Material::default());
        let b = shield_gores(1.0, 1, Material::default());
        assert_eq!(a.indices.len() + b.indices.len(), whole.indices.len());
        assert_eq!(a.indices.len(), b.indices.len());
        let mut tris: Vec<[u32; 3]> = a
            .indices
            .chunks_exact(3)
            .chain(b.indices.chunks_exact(3))
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let mut expected: Vec<[u32; 3]> = whole
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        tris.sort_unstable();
        expected.sort_unstable();
        assert_eq!(tris, expected);
    }

    #[test]
    fn mecha_animates_and_is_deterministic() {
        let (a, b) = (mecha(0.0), mecha(1.5));
        assert_eq!(a.meshes.len(), b.meshes.len());
        assert_eq!(counts(&a), counts(&b));
        let moved = |name: &str| {
            let pos = |s: &Scene| {
                s.meshes
                    .iter()
                    .find(|m| m.name == name)
                    .map(|m| m.positions[m.positions.len() / 2])
            };
            pos(&a) != pos(&b)
        };
        assert!(moved("shield 0 tint 0"), "shields turn");
        assert!(moved("forearm"), "arms swing");
        assert!(moved("turret barrel"), "turret turns");
        assert_ne!(a.lights, b.lights, "the light moves");
        assert_eq!(mecha(1.5).meshes, b.meshes);
        // Static parts stay put.
        assert!(!moved("torso"));
    }

    /// Möller–Trumbore: the ray parameter of the hit with triangle `abc`, if any.
    fn hit(origin: Vec3, dir: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
        let (e1, e2) = (b - a, c - a);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            return None;
        }
        let s = origin - a;
        let u = s.dot(p) / det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) / det;
        (t > 0.0).then_some(t)
    }

    /// Transparent surfaces a ray crosses before its first opaque hit, by brute force over every
    /// triangle of the scene.
    fn layers(scene: &Scene, origin: Vec3, dir: Vec3) -> usize {
        let mut opaque = f32::INFINITY;
        let mut transparent = Vec::new();
        for mesh in &scene.meshes {
            let (lo, hi) = crate::scene::mesh::bounds(mesh.positions.iter()).unwrap();
            if !ray_meets_box(origin, dir, Vec3::from(lo), Vec3::from(hi)) {
                continue;
            }
            for tri in mesh.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(mesh.positions[tri[k] as usize]));
                if let Some(t) = hit(origin, dir, a, b, c) {
                    if mesh.is_transparent() {
                        transparent.push(t);
                    } else {
                        opaque = opaque.min(t);
                    }
                }
            }
        }
        transparent.iter().filter(|&&t| t < opaque).count()
    }

    /// Slab test: does the ray meet the box at all?
    fn ray_meets_box(origin: Vec3, dir: Vec3, lo: Vec3, hi: Vec3) -> bool {
        let inv = dir.recip();
        let (a, b) = ((lo - origin) * inv, (hi - origin) * inv);
        let (near, far) = (a.min(b).max_element(), a.max(b).min_element());
        far >= near.max(0.0)
    }

    #[test]
    fn the_frame_centre_sees_at_least_eight_transparent_layers() {
        let scene = mecha(0.0);
        let cam = scene.camera;
        let aspect = 16.0 / 10.0;
        let inv = cam.view_projection(aspect).inverse();
        let eye = Vec3::from(cam.eye);
        let mut least = usize::MAX;
        // A 5 × 5 grid of rays over the central 8 % of the frame in each axis, nudged off the
        // axes so that no ray runs exactly along a shared edge (which the brute force would
        // count twice).
        for i in 0..5 {
            for j in 0..5 {
                let at = |k: i32| -0.08 + 0.04 * k as f32 + 0.001_37;
                let ndc = Vec3::new(at(j), at(i), 0.5);
                let dir = (inv.project_point3(ndc) - eye).normalize();
                least = least.min(layers(&scene, eye, dir));
            }
        }
        assert!(least >= 8, "only {least} transparent layers in the centre");
    }
}
