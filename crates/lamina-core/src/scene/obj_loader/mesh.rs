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
    // `v x y z r g b` (MeshLab and others): display colours in 0..1, read as sRGB.
    let colors = if m.vertex_color.len() == count * 3 {
        m.vertex_color
            .chunks_exact(3)
            .map(|c| {
                let [r, g, b] =
                    [c[0], c[1], c[2]].map(|x| crate::color::srgb_to_linear(x.clamp(0.0, 1.0)));
                [r, g, b, 1.0]
            })
            .collect()
    } else {
        Vec::new()
    };
    Mesh {
        name,
        positions,
        normals,
        uvs,
        indices: m.indices,
        material,
        colors,
    }
}
