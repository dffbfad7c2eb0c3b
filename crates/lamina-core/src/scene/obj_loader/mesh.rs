//! Mesh building: one single-indexed `tobj` mesh into a Lamina [`Mesh`].

use crate::scene::mesh::{smooth_normals, Material, Mesh};

/// Turns a tobj mesh (single-indexed) into a Lamina mesh.
pub(super) fn convert_mesh(name: String, m: tobj::Mesh, material: Material) -> Mesh {
    let positions: Vec<[f32; 3]> = m
        .positions
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    let count = positions.len();
    let normals = if m.normals.len() == count * 3 {
        m.normals
            .chunks_exact(3)
            .map(|n| {
                glam::Vec3::new(n[0], n[1], n[2])
                    .try_normalize()
                    .unwrap_or(glam::Vec3::Y)
                    .into()
            })
            .collect()
    } else {
        smooth_normals(&positions, &m.indices)
    };
    let uvs = if m.texcoords.len() == count * 2 {
        m.texcoords
            .chunks_exact(2)
            .map(|t| [t[0], 1.0 - t[1]])
            .collect()
    } else {
        vec![[0.0, 0.0]; count]
    };
    Mesh {
        name,
        positions,
        normals,
        uvs,
        indices: m.indices,
        material,
        colors: Vec::new(),
    }
}
