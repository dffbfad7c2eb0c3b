//! The limits on what one load may allocate, and the [`Budget`] that holds a load to them.

use crate::scene::mesh::Mesh;

/// Most vertices one load may produce: one model file, or one scene with all its meshes.
///
/// Node instancing in glTF and repeated `[[mesh]]` entries in a scene TOML can turn a small file
/// into a large scene; past this the load fails with an error instead of allocating.
/// 2²⁴ vertices are 512 MiB of positions, normals and texture coordinates.
pub const MAX_VERTICES: usize = 1 << 24;

/// Most indices (three per triangle) one load may produce; see [`MAX_VERTICES`]. 2²⁶ indices are
/// 256 MiB.
pub const MAX_INDICES: usize = 1 << 26;

/// Largest width or height of a decoded texture image, in texels.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Largest decoded texture image, in bytes of RGBA8 (`width × height × 4`): 256 MiB, an
/// 8192 × 8192 image.
pub const MAX_IMAGE_BYTES: usize = 256 << 20;

/// Most texture bytes one load may produce, counting each mesh's copy of its texture: 1 GiB.
pub const MAX_TEXTURE_BYTES: usize = 1 << 30;

/// What one load has produced so far, held to [`MAX_VERTICES`], [`MAX_INDICES`] and
/// [`MAX_TEXTURE_BYTES`]. The loaders charge it *before* they allocate.
#[derive(Debug, Default)]
pub(crate) struct Budget {
    vertices: usize,
    indices: usize,
    texture_bytes: usize,
}

impl Budget {
    /// Charges `vertices` vertices and `indices` indices, or says which limit they break.
    pub(crate) fn charge_geometry(
        &mut self,
        vertices: usize,
        indices: usize,
    ) -> std::result::Result<(), String> {
        let v = self.vertices.saturating_add(vertices);
        if v > MAX_VERTICES {
            return Err(format!(
                "the model would have more than {MAX_VERTICES} vertices (the limit per load)"
            ));
        }
        let i = self.indices.saturating_add(indices);
        if i > MAX_INDICES {
            return Err(format!(
                "the model would have more than {MAX_INDICES} indices, {} triangles (the limit per load)",
                MAX_INDICES / 3
            ));
        }
        self.vertices = v;
        self.indices = i;
        Ok(())
    }

    /// Charges `bytes` bytes of texture, or says that they break the limit.
    pub(crate) fn charge_texture(&mut self, bytes: usize) -> std::result::Result<(), String> {
        let t = self.texture_bytes.saturating_add(bytes);
        if t > MAX_TEXTURE_BYTES {
            return Err(format!(
                "the textures would take more than {MAX_TEXTURE_BYTES} bytes (the limit per load, \
                 counting one copy per mesh)"
            ));
        }
        self.texture_bytes = t;
        Ok(())
    }

    /// Charges everything a finished mesh holds.
    pub(crate) fn charge_mesh(&mut self, mesh: &Mesh) -> std::result::Result<(), String> {
        self.charge_geometry(mesh.positions.len(), mesh.indices.len())?;
        let texture = mesh
            .material
            .base_color_texture
            .as_ref()
            .map_or(0, |t| t.rgba8.len());
        self.charge_texture(texture)
    }
}
