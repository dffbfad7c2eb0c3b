//! glTF 2.0 loading (`.gltf` with external or `data:` buffers, and binary `.glb`) through the
//! `gltf` crate.
//!
//! The default scene (else the first scene, else every root node) is walked, and each node's
//! matrix is composed with its parent's (`world = parent · local`) and baked into the positions
//! and normals. Each triangle primitive (`TRIANGLES`, `TRIANGLE_STRIP`, `TRIANGLE_FAN`) becomes one
//! [`Mesh`]; points and lines are skipped, and a file with nothing drawable is an error.
//!
//! Read per primitive: `POSITION` (float VEC3), `NORMAL` (computed when absent), the texture
//! coordinate set the base colour texture uses (`TEXCOORD_0` by default; float or normalised
//! unsigned byte/short; zeros when absent) and the indices (generated when absent). Read per
//! material: `baseColorFactor` (already linear), `alphaMode` (`OPAQUE` forces alpha 1, `MASK` keeps
//! `alphaCutoff`, default 0.5, `BLEND` is transparent), `KHR_materials_unlit`, and the base colour
//! texture, converted to RGBA8 (sRGB colour, linear alpha).
//!
//! Extensions ([`extensions::SUPPORTED`]): `KHR_materials_pbrSpecularGlossiness` (its diffuse
//! factor and texture are the base colour), `KHR_materials_transmission` (a transmission factor
//! `t` > 0 is drawn as a [`BlendMode::Multiply`](crate::scene::BlendMode::Multiply) filter of the
//! base colour with strength `t` × alpha), `KHR_materials_volume` (the filter colour is multiplied
//! by `attenuationColor^(thickness / attenuationDistance)`), and `KHR_texture_transform` on the
//! base colour texture (baked into the texture coordinates at load). A required extension not in
//! that list is an error naming it; an optional one is one [warning](crate::scene::collect_warnings).
//! An image that cannot be used (not PNG or JPEG, e.g. KTX2; corrupt; a missing file) is a
//! warning and the material keeps its factor; `COLOR_0` multiplies the base colour; the emissive
//! factor (times `KHR_materials_emissive_strength`) is added to the shaded colour, and an
//! `emissiveTexture` is warned about and leaves the emission out. Everything
//! else (metallic-roughness, normal/occlusion maps, samplers, skins, morph targets, sparse
//! accessors, `KHR_mesh_quantization`, cameras, lights) is ignored or, where it would change the
//! geometry, refused.
//!
//! This file drives the load: [`extensions`] and [`validate`] check the file before the `gltf`
//! crate reads it,
//! [`buffers`] (with [`uri`]) fetches the data, [`nodes`] walks the hierarchy, [`primitives`],
//! [`materials`] and [`textures`] build each mesh; [`loader`] holds the state they share.
//!
//! # Implementation details
//!
//! The `gltf` crate indexes buffers without bounds checks in a few places, so before it reads
//! anything this loader checks the GLB header, every buffer view against its buffer, and every
//! accessor it reads against its view, with overflow-checked arithmetic. A hostile file
//! therefore gives an error instead of a panic or a huge allocation.
//!
//! Buffers and images are fetched here rather than by the crate (whose URI handling panics on
//! a `%`-escape that decodes to invalid UTF-8): a buffer's `byteLength` is checked against the
//! size of its source (the BIN chunk, the `data:` URI's payload, the file) *before* it is read,
//! and an image's width and height are read from its header and held to
//! [`MAX_IMAGE_SIDE`](crate::scene::MAX_IMAGE_SIDE) and
//! [`MAX_IMAGE_BYTES`](crate::scene::MAX_IMAGE_BYTES) *before* it is decoded (with the same
//! limits given to the decoder). Every primitive charges its vertices, indices and texture copy
//! to the load's [`Budget`] before it is read, so node instancing cannot multiply a small file
//! into a huge scene, and the node walk stops after 1 000 000 node visits (a hierarchy that
//! shares children can otherwise take exponential time).

mod buffers;
mod error;
mod extensions;
mod loader;
mod materials;
mod nodes;
mod primitives;
mod textures;
mod uri;
mod validate;

use crate::scene::budget::Budget;
use crate::scene::mesh::Mesh;
use crate::scene::warnings::Once;
use crate::Result;
use buffers::{load_buffers, read_limited, MAX_FILE_BYTES};
use error::Fail;
use std::path::Path;
pub(super) use textures::{decode_texture, ImageProblem};
use validate::{check_glb_header, check_position_indices, check_views};

/// How errors name a glTF loaded from memory.
const IN_MEMORY: &str = "<in-memory glTF>";

/// Loads every triangle primitive of the file's scene as world-space meshes.
pub(super) fn load(path: &Path, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let bytes = read_limited(path).map_err(|r| Fail(path).err(r))?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    from_bytes(&bytes, path, Some(base), budget)
}

/// Loads a glTF or GLB held in memory; its buffers and images must be embedded.
pub(crate) fn load_bytes(bytes: &[u8], budget: &mut Budget) -> Result<Vec<Mesh>> {
    let path = Path::new(IN_MEMORY);
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Fail(path).err(format!(
            "the glTF is {} bytes; the limit is {MAX_FILE_BYTES}",
            bytes.len()
        )));
    }
    from_bytes(bytes, path, None, budget)
}

/// Loads glTF or GLB bytes. Errors name `path`; external files are resolved against `base`, and
/// refused when it is `None`.
fn from_bytes(
    bytes: &[u8],
    path: &Path,
    base: Option<&Path>,
    budget: &mut Budget,
) -> Result<Vec<Mesh>> {
    let fail = Fail(path);
    check_glb_header(bytes).map_err(|r| fail.err(r))?;
    // Parsed without validation first: the crate's validation indexes the accessors with each
    // primitive's POSITION before checking that index (found by fuzzing).
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| fail.err(format!("glTF: {e}")))?;
    let json = gltf.document.into_json();
    let mut warnings = Once::default();
    // Before validation, which refuses an unsupported required extension with the crate's
    // own message.
    extensions::check(&json, &path.display().to_string(), &mut warnings)
        .map_err(|r| fail.err(r))?;
    check_position_indices(&json).map_err(|r| fail.err(r))?;
    let document = gltf::Document::from_json(json).map_err(|e| fail.err(format!("glTF: {e}")))?;
    check_views(&document).map_err(|r| fail.err(r))?;
    let buffers = load_buffers(&document, base, gltf.blob).map_err(|r| fail.err(r))?;
    nodes::walk(fail, base, &buffers, &document, budget, warnings)
}

#[cfg(test)]
mod extension_tests;
#[cfg(test)]
mod tests;
