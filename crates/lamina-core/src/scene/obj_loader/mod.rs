//! Wavefront OBJ + MTL loading through `tobj`.
//!
//! One [`Mesh`] per OBJ object/group (per `tobj` model), polygons triangulated, one index per
//! vertex. Material keys read from the MTL file:
//! - `Kd r g b`: the base colour (linear RGB, default 0.8 grey);
//! - `d a`: opacity; `Tr t`: transparency, opacity = 1 − t (`d` wins when both are given);
//! - **the MeshLab rule**: when every material the faces use has `Tr 1` and no `d` (as
//!   transparency the whole model would be invisible), `Tr` is read as opacity instead (MeshLab
//!   writes `Tr 1.000000` for opaque), with a warning per material;
//! - `illum 0`: unlit (colour shown as is);
//! - `map_Kd file`: the base colour texture (PNG or JPEG, relative to the MTL; decoded as glTF
//!   images are), multiplied with `Kd`;
//! - `map_d file`: opacity per texel (the image's alpha, else its luminance) put into the base
//!   colour texture's alpha; a map that is only (nearly) 0 or 1 is a cut-out
//!   ([`AlphaMode::Mask`](crate::scene::AlphaMode::Mask), cutoff 0.5), any other blends;
//! - `illum 4`/`6`/`7`, or a `Tf` that is not white: filtering glass, drawn with
//!   [`BlendMode::Multiply`](crate::scene::BlendMode::Multiply) of colour `Tf` (else `Kd`) and
//!   strength the opacity.
//!
//! Opacity below 1 makes the mesh transparent
//! ([`AlphaMode::Blend`](crate::scene::AlphaMode::Blend)). Missing normals are computed
//! ([`smooth_normals`](crate::scene::mesh::smooth_normals)); missing texture coordinates are
//! zeros. OBJ's `v` axis points up, so `v` is flipped to Lamina's top-row-first convention.
//! Vertex colours (`v x y z r g b`) are read as sRGB and multiply the base colour; `Ke` is the
//! emitted colour. What a material asks for and Lamina does not draw (a texture that
//! cannot be read, texture options, `map_Ks`, `bump`, reflective `illum`s, the reflection
//! of glass) is a [warning](crate::scene::collect_warnings) naming it; the full table is in
//! `docs/scene-format.md`.
//!
//! An OBJ that names no `mtllib` gets the default material. One that names an MTL file that is
//! missing or malformed, or uses (`usemtl`) a material no MTL file defines, is an error.
//!
//! This file drives the load; [`check`] reads the OBJ text first, [`mtl`] handles the material
//! libraries, [`textures`] their texture statements, and [`mesh`] builds the meshes.
//!
//! # Implementation details
//!
//! `tobj` trusts its input in places: a face index near `isize::MAX`, or a relative one that
//! reaches before the first vertex, overflows its index arithmetic, and a `Kd`/`Ka`/`Ks`/`Ke`
//! line with fewer than three numbers panics. So before `tobj` sees the text, [`check_obj`] and
//! [`check_mtl`](mtl::check_mtl) read it once, line by line as `tobj` does, refuse such lines
//! with their line number, and charge the triangles the faces will produce to the load's
//! [`Budget`] (see [`MAX_VERTICES`](crate::scene::MAX_VERTICES)), so a short file cannot make
//! `tobj` allocate gigabytes.

mod check;
mod mesh;
mod mtl;
mod textures;

use crate::scene::budget::Budget;
use crate::scene::mesh::{Material, Mesh};
use crate::{Error, Result};
use check::{check_obj, used_material_names};
use mesh::convert_mesh;
use mtl::{convert_material, load_mtl, transparency, Context};
use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::hash_map::{Entry, HashMap};
use std::io::Cursor;
use std::path::{Path, PathBuf};

/// Largest OBJ or MTL file accepted (tobj keeps all of it in memory, several times over).
const MAX_FILE_BYTES: u64 = 1 << 31;

/// How errors name an OBJ loaded from memory.
const IN_MEMORY: &str = "<in-memory OBJ>";

/// A material library: its display name, its contents, and the folder its textures are read
/// from (none for an OBJ loaded from memory).
struct MtlLib<'a> {
    name: String,
    bytes: Cow<'a, [u8]>,
    folder: Option<PathBuf>,
}

/// A material library, or why it cannot be had.
type MtlSource<'a> = std::result::Result<MtlLib<'a>, String>;

/// Loads every object of an OBJ file (and its MTL files) as world-space meshes.
pub(super) fn load(path: &Path, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let bytes = read_limited(path)?;
    let base = path.parent().map(Path::to_owned).unwrap_or_default();
    let mtl_source = |mtl: &Path| -> MtlSource<'static> {
        let full = base.join(mtl);
        let name = full.display().to_string();
        match read_limited(&full) {
            Ok(bytes) => Ok(MtlLib {
                name,
                bytes: Cow::Owned(bytes),
                folder: full.parent().map(Path::to_owned),
            }),
            Err(Error::Load { reason, .. }) => Err(format!("material library {name}: {reason}")),
            Err(other) => Err(other.to_string()),
        }
    };
    parse(&bytes, path, &mtl_source, budget)
}

/// Loads an OBJ held in memory; every `mtllib` statement refers to `mtl`.
pub(super) fn load_bytes(obj: &[u8], mtl: Option<&[u8]>, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let path = Path::new(IN_MEMORY);
    if obj.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Load {
            path: path.to_owned(),
            reason: format!(
                "the OBJ is {} bytes; the limit is {MAX_FILE_BYTES}",
                obj.len()
            ),
        });
    }
    let mtl_source = |name: &Path| -> MtlSource<'_> {
        let name = name.display().to_string();
        match mtl {
            Some(bytes) => Ok(MtlLib {
                name,
                bytes: Cow::Borrowed(bytes),
                folder: None,
            }),
            None => Err(format!(
                "material library {name}: no MTL data was given with the in-memory OBJ"
            )),
        }
    };
    parse(obj, path, &mtl_source, budget)
}

/// Parses OBJ bytes; `mtl_source` supplies the material libraries it names. Errors name `path`.
fn parse<'m>(
    bytes: &[u8],
    path: &Path,
    mtl_source: &dyn Fn(&Path) -> MtlSource<'m>,
    budget: &mut Budget,
) -> Result<Vec<Mesh>> {
    let fail = |reason: String| Error::Load {
        path: path.to_owned(),
        reason,
    };
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(fail("the file is empty".into()));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "not a text file (invalid UTF-8 at byte {})",
            e.valid_up_to()
        ))
    })?;
    let size = check_obj(text).map_err(|r| fail(format!("OBJ parse error: {r}")))?;
    budget
        .charge_geometry(size.vertices, size.indices)
        .map_err(&fail)?;
    let used_materials = used_material_names(text);

    let mtl_errors: RefCell<Vec<String>> = RefCell::new(Vec::new());
    // The folder and material count of each library loaded, in order: tobj appends their
    // materials in this order.
    let libraries: RefCell<Vec<(Option<PathBuf>, usize)>> = RefCell::new(Vec::new());
    let mtl_loader = |mtl: &Path| -> tobj::MTLLoadResult {
        let loaded = mtl_source(mtl).and_then(|lib| {
            let loaded = load_mtl(&lib.name, &lib.bytes)?;
            Ok((lib.folder, loaded))
        });
        match loaded {
            Ok((folder, loaded)) => {
                if let Ok((materials, _)) = &loaded {
                    libraries.borrow_mut().push((folder, materials.len()));
                }
                loaded
            }
            Err(reason) => {
                mtl_errors.borrow_mut().push(reason);
                Err(tobj::LoadError::GenericFailure)
            }
        }
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let parsed = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, mtl_loader);
    if let Some(reason) = mtl_errors.borrow().first() {
        return Err(fail(reason.clone()));
    }
    let (models, materials) = parsed.map_err(|e| fail(format!("OBJ parse error: {e}")))?;
    let materials = materials.map_err(|e| fail(format!("material library: {e}")))?;
    if let Some(missing) = used_materials
        .iter()
        .find(|name| !materials.iter().any(|m| &m.name == *name))
    {
        return Err(fail(format!(
            "usemtl '{missing}' names a material that no mtllib defines"
        )));
    }
    if models.iter().all(|m| m.mesh.indices.is_empty()) {
        return Err(fail("the file has no faces".into()));
    }

    // The MeshLab rule: when every material the faces use has `Tr 1` and no `d`, `Tr` is the
    // opacity (as transparency the whole model would be invisible).
    let tr_is_opacity = models
        .iter()
        .filter(|m| !m.mesh.indices.is_empty())
        .all(|model| {
            model
                .mesh
                .material_id
                .and_then(|id| materials.get(id))
                .is_some_and(|m| m.dissolve.is_none() && matches!(transparency(m), Some(Ok(1.0))))
        });
    let libraries = libraries.into_inner();
    let folder_of = |id: usize| -> Option<&Path> {
        let mut end = 0;
        for (folder, count) in &libraries {
            end += count;
            if id < end {
                return folder.as_deref();
            }
        }
        None
    };
    let source = path.display().to_string();
    // Each material is converted (and its textures read, and its warnings said) once.
    let mut converted: HashMap<usize, Material> = HashMap::new();

    let mut meshes = Vec::with_capacity(models.len());
    for (k, model) in models.into_iter().enumerate() {
        if model.mesh.indices.is_empty() {
            continue;
        }
        let material = match model.mesh.material_id {
            Some(id) => match materials.get(id) {
                Some(m) => {
                    let material = match converted.entry(id) {
                        Entry::Occupied(done) => done.get().clone(),
                        Entry::Vacant(slot) => {
                            let ctx = Context {
                                source: &source,
                                folder: folder_of(id),
                                tr_is_opacity,
                            };
                            let material = convert_material(m, &ctx)
                                .map_err(|r| fail(format!("material '{}': {r}", m.name)))?;
                            slot.insert(material).clone()
                        }
                    };
                    if let Some(texture) = &material.base_color_texture {
                        // Each mesh holds its own copy.
                        budget.charge_texture(texture.rgba8.len()).map_err(|r| {
                            fail(format!("material '{}': map_Kd/map_d: {r}", m.name))
                        })?;
                    }
                    material
                }
                None => {
                    return Err(fail(format!(
                        "object {k} uses material {id}, which does not exist"
                    )))
                }
            },
            None => Material::default(),
        };
        let name = if model.name.is_empty() {
            format!("object {k}")
        } else {
            model.name.clone()
        };
        let mesh = convert_mesh(name, model.mesh, material);
        mesh.validate().map_err(|e| fail(e.to_string()))?;
        meshes.push(mesh);
    }
    Ok(meshes)
}

/// Reads a whole file, refusing absurdly large ones.
fn read_limited(path: &Path) -> Result<Vec<u8>> {
    let fail = |reason: String| Error::Load {
        path: path.to_owned(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(fail("not a regular file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "the file is {} bytes; the limit is {MAX_FILE_BYTES}",
            meta.len()
        )));
    }
    std::fs::read(path).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod material_tests;
