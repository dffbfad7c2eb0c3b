//! Primitives: the attributes and indices of one triangle primitive, read into a [`Mesh`].

use crate::scene::gltf_loader::loader::Loader;
use crate::scene::gltf_loader::validate::check_accessor;
use crate::scene::mesh::{smooth_normals, Mesh};
use gltf::accessor::{DataType, Dimensions};

impl Loader<'_> {
    /// Builds one primitive in model space, or `None` for points and lines.
    pub(super) fn primitive(
        &mut self,
        primitive: &gltf::Primitive,
        name: String,
    ) -> std::result::Result<Option<Mesh>, String> {
        use gltf::mesh::Mode;
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            return Ok(None);
        }
        let converted = self.material(&primitive.material())?;
        let (material, tex_coord_set) = (converted.material, converted.tex_coord_set);
        let buffers = self.buffers;
        let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));

        let positions_accessor = primitive
            .get(&gltf::Semantic::Positions)
            .ok_or("it has no POSITION attribute")?;
        check_accessor(
            &positions_accessor,
            "POSITION",
            Dimensions::Vec3,
            &[DataType::F32],
        )?;
        let index_accessor = primitive.indices();
        if let Some(accessor) = &index_accessor {
            check_accessor(
                accessor,
                "indices",
                Dimensions::Scalar,
                &[DataType::U8, DataType::U16, DataType::U32],
            )?;
        }
        // Charge what this instance will hold before reading anything.
        let count = positions_accessor.count();
        let raw_count = index_accessor.as_ref().map_or(count, |a| a.count());
        let triangle_indices = match mode {
            Mode::Triangles => raw_count,
            _ => raw_count.saturating_sub(2).saturating_mul(3),
        };
        self.budget.charge_geometry(count, triangle_indices)?;
        if u32::try_from(count).is_err() {
            return Err(format!(
                "POSITION has {count} elements, too many for 32-bit indices"
            ));
        }

        let positions: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or("POSITION cannot be read")?
            .collect();
        if positions.len() != count {
            return Err(format!(
                "POSITION gave {} elements, not the {count} its accessor declares",
                positions.len()
            ));
        }

        let raw_indices: Vec<u32> = match index_accessor {
            Some(_) => reader
                .read_indices()
                .ok_or("the indices cannot be read")?
                .into_u32()
                .collect(),
            None => (0..count as u32).collect(),
        };
        if let Some(bad) = raw_indices.iter().find(|&&i| i as usize >= count) {
            return Err(format!("index {bad} is out of range for {count} vertices"));
        }
        let indices = to_triangle_list(mode, &raw_indices)?;

        let normals = match primitive.get(&gltf::Semantic::Normals) {
            Some(accessor) => {
                check_accessor(&accessor, "NORMAL", Dimensions::Vec3, &[DataType::F32])?;
                let normals: Vec<[f32; 3]> = reader
                    .read_normals()
                    .ok_or("NORMAL cannot be read")?
                    .map(|n| {
                        glam::Vec3::from(n)
                            .try_normalize()
                            .unwrap_or(glam::Vec3::Y)
                            .into()
                    })
                    .collect();
                if normals.len() != count {
                    return Err(format!(
                        "NORMAL has {} elements, POSITION {count}",
                        normals.len()
                    ));
                }
                normals
            }
            None => smooth_normals(&positions, &indices),
        };

        let uvs = match primitive.get(&gltf::Semantic::TexCoords(tex_coord_set)) {
            Some(accessor) => {
                let what = format!("TEXCOORD_{tex_coord_set}");
                check_accessor(
                    &accessor,
                    &what,
                    Dimensions::Vec2,
                    &[DataType::F32, DataType::U8, DataType::U16],
                )?;
                let uvs: Vec<[f32; 2]> = reader
                    .read_tex_coords(tex_coord_set)
                    .ok_or_else(|| format!("{what} cannot be read"))?
                    .into_f32()
                    .collect();
                if uvs.len() != count {
                    return Err(format!(
                        "{what} has {} elements, POSITION {count}",
                        uvs.len()
                    ));
                }
                match converted.uv_transform {
                    Some(t) => uvs.into_iter().map(|uv| t.apply(uv)).collect(),
                    None => uvs,
                }
            }
            None => vec![[0.0, 0.0]; count],
        };

        // COLOR_0 (glTF 2.0 §3.7.2.1): linear RGB or RGBA, float or normalised integers,
        // multiplying the base colour.
        let colors = match reader.read_colors(0) {
            Some(colors) => {
                let colors: Vec<[f32; 4]> = colors.into_rgba_f32().collect();
                if colors.len() != count {
                    return Err(format!(
                        "COLOR_0 has {} elements, POSITION {count}",
                        colors.len()
                    ));
                }
                colors
            }
            None => Vec::new(),
        };

        Ok(Some(Mesh {
            name,
            positions,
            normals,
            uvs,
            indices,
            material,
            colors,
        }))
    }
}

/// Expands strips and fans into a triangle list (glTF 2.0 §3.7.2.1 vertex orders).
pub(super) fn to_triangle_list(
    mode: gltf::mesh::Mode,
    indices: &[u32],
) -> std::result::Result<Vec<u32>, String> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Triangles => {
            if !indices.len().is_multiple_of(3) {
                return Err(format!(
                    "{} indices is not a whole number of triangles",
                    indices.len()
                ));
            }
            Ok(indices.to_vec())
        }
        Mode::TriangleStrip => {
            let mut out = Vec::with_capacity(indices.len().saturating_sub(2) * 3);
            for i in 0..indices.len().saturating_sub(2) {
                let (a, b, c) = (indices[i], indices[i + 1], indices[i + 2]);
                if i % 2 == 0 {
                    out.extend_from_slice(&[a, b, c]);
                } else {
                    out.extend_from_slice(&[b, a, c]);
                }
            }
            Ok(out)
        }
        Mode::TriangleFan => {
            let mut out = Vec::with_capacity(indices.len().saturating_sub(2) * 3);
            for i in 1..indices.len().saturating_sub(1) {
                out.extend_from_slice(&[indices[i], indices[i + 1], indices[0]]);
            }
            Ok(out)
        }
        other => Err(format!("mode {other:?} has no triangles")),
    }
}
