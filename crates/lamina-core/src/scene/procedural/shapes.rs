//! The built-in meshes: the Utah teapot, a UV sphere, a quad and a cube.

use crate::scene::mesh::{Material, Mesh};
use crate::scene::procedural::teapot::tessellate;
use std::f32::consts::PI;

/// Martin Newell's Utah teapot (the 32-patch set with the bottom), tessellated into
/// `subdivisions × subdivisions` quads per patch, two triangles each.
///
/// `subdivisions` is clamped to `1..=64`. Triangles that collapse to a point or line (where the
/// lid knob and the bottom pinch a patch edge into one point) are dropped, so the mesh has
/// `64·n² − 8·n` triangles for `n ≥ 2` (at `n = 1` the spout tip is a line and vanishes too).
/// Each patch has its own vertices (seams are not welded).
///
/// The data's Z-up is turned into Y-up by `(x, y, z) ↦ (x, z, −y)`, so the spout points along +X.
/// The result stands on y = 0 (height 3.15) with its bounding box centred on the Y axis: about
/// 6.43 wide along X (spout to handle) and 4.0 deep along Z. Normals are the analytic patch
/// normals, pointing outwards; front faces are counter-clockwise seen from outside. UVs are the
/// patch parameters.
pub fn teapot(subdivisions: u32, material: Material) -> Mesh {
    tessellate(subdivisions, material)
}

/// A UV sphere: `segments` around the Y axis (at least 3) and `rings` from pole to pole
/// (at least 2), outward normals, counter-clockwise seen from outside.
///
/// The seam and the poles have duplicated vertices so UVs are continuous; `u` runs around the
/// axis and `v` from the top pole (0) to the bottom pole (1). Pole triangles that would have zero
/// area are left out.
pub fn sphere(
    center: [f32; 3],
    radius: f32,
    segments: u32,
    rings: u32,
    material: Material,
) -> Mesh {
    let segments = segments.clamp(3, 4096) as usize;
    let rings = rings.clamp(2, 4096) as usize;
    let mut positions = Vec::with_capacity((rings + 1) * (segments + 1));
    let mut normals = Vec::with_capacity(positions.capacity());
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=rings {
        let theta = PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = 2.0 * PI * j as f32 / segments as f32;
            let n = [
                theta.sin() * phi.sin(),
                theta.cos(),
                theta.sin() * phi.cos(),
            ];
            positions.push([
                center[0] + radius * n[0],
                center[1] + radius * n[1],
                center[2] + radius * n[2],
            ]);
            normals.push(n);
            uvs.push([j as f32 / segments as f32, i as f32 / rings as f32]);
        }
    }
    let at = |i: usize, j: usize| (i * (segments + 1) + j) as u32;
    let mut indices = Vec::with_capacity(rings * segments * 6);
    for i in 0..rings {
        for j in 0..segments {
            // (∂/∂θ) × (∂/∂φ) points outwards, so going down a ring and then along it is CCW.
            if i + 1 < rings {
                indices.extend_from_slice(&[at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            }
            if i > 0 {
                indices.extend_from_slice(&[at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }
    Mesh {
        name: "sphere".to_owned(),
        positions,
        normals,
        uvs,
        indices,
        material,
        colors: Vec::new(),
    }
}

/// The parallelogram with corner `origin` and edges `u`, `v`, facing `u × v` (flat normals,
/// zero UVs, two triangles counter-clockwise seen from its front).
pub fn parallelogram(
    name: &str,
    origin: [f32; 3],
    u: [f32; 3],
    v: [f32; 3],
    material: Material,
) -> Mesh {
    use glam::Vec3;
    let (o, u, v) = (Vec3::from(origin), Vec3::from(u), Vec3::from(v));
    let n = u.cross(v).normalize_or_zero();
    Mesh {
        name: name.to_owned(),
        positions: [o, o + u, o + u + v, o + v].map(Into::into).to_vec(),
        normals: vec![n.into(); 4],
        uvs: vec![[0.0; 2]; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        material,
        colors: Vec::new(),
    }
}

/// A square of side `2·half_size` in the plane z = `center[2]`, facing +Z (two triangles,
/// counter-clockwise seen from +Z). UVs put (0, 0) at the top-left corner.
pub fn quad(center: [f32; 3], half_size: f32, material: Material) -> Mesh {
    let [cx, cy, cz] = center;
    let h = half_size;
    Mesh {
        name: "quad".to_owned(),
        positions: vec![
            [cx - h, cy - h, cz],
            [cx + h, cy - h, cz],
            [cx + h, cy + h, cz],
            [cx - h, cy + h, cz],
        ],
        normals: vec![[0.0, 0.0, 1.0]; 4],
        uvs: vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]],
        indices: vec![0, 1, 2, 0, 2, 3],
        material,
        colors: Vec::new(),
    }
}

/// An axis-aligned cube of side `2·half_size`: 24 vertices (flat normals), 12 triangles,
/// counter-clockwise seen from outside.
pub fn cube(center: [f32; 3], half_size: f32, material: Material) -> Mesh {
    use glam::Vec3;
    let c = Vec3::from(center);
    let faces = [
        (Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_X, Vec3::Z),
        (Vec3::Y, Vec3::X),
        (Vec3::NEG_Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (Vec3::NEG_Z, Vec3::NEG_X),
    ];
    let mut mesh = Mesh {
        name: "cube".to_owned(),
        positions: Vec::with_capacity(24),
        normals: Vec::with_capacity(24),
        uvs: Vec::with_capacity(24),
        indices: Vec::with_capacity(36),
        material,
        colors: Vec::new(),
    };
    for (n, t) in faces {
        // b = n × t makes t × b = n, so the corners −t−b, +t−b, +t+b, −t+b run CCW around n.
        let b = n.cross(t);
        let base = mesh.positions.len() as u32;
        for (st, sb, uv) in [
            (-1.0, -1.0, [0.0, 1.0]),
            (1.0, -1.0, [1.0, 1.0]),
            (1.0, 1.0, [1.0, 0.0]),
            (-1.0, 1.0, [0.0, 0.0]),
        ] {
            mesh.positions
                .push((c + (n + t * st + b * sb) * half_size).into());
            mesh.normals.push(n.into());
            mesh.uvs.push(uv);
        }
        mesh.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    mesh
}
