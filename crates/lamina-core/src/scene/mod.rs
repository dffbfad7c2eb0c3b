//! Scenes: camera, meshes, materials and lights, plus their loaders and the built-in procedural scenes.
//!
//! Conventions, everywhere in Lamina:
//! - right-handed world space, +Y up; meshes are stored in world space (node transforms baked in);
//! - colours are linear RGB, alpha is straight (not premultiplied);
//! - a mesh is transparent exactly when its material's [`AlphaMode`] is [`AlphaMode::Blend`].

mod budget;
mod camera;
pub mod fuzzing;
mod gltf_loader;
mod light;
mod mesh;
mod obj_loader;
pub mod procedural;
pub mod proxy;
mod toml_loader;
mod warnings;
mod world;

pub(crate) use budget::Budget;
pub use budget::{MAX_IMAGE_BYTES, MAX_IMAGE_SIDE, MAX_INDICES, MAX_TEXTURE_BYTES, MAX_VERTICES};
pub use camera::Camera;
pub use light::{default_light, Light};
pub use mesh::{bounds, AlphaMode, BlendMode, Material, Mesh, Stencil, StencilTest, Texture};
pub use warnings::collect_warnings;
pub use world::{framed, Scene, DEFAULT_BACKGROUND};

use crate::{Error, Result};
use std::path::Path;

/// Resolves a `--scene` argument: a built-in name (see [`procedural::BUILTIN_SCENES`]), or a path
/// to a `.toml` scene or a bare `.obj`, `.gltf` or `.glb` model.
pub fn resolve(spec: &str) -> Result<Scene> {
    resolve_at(spec, 0.0)
}

/// [`resolve`] at `time_seconds`: an animated built-in scene is built at that time (see
/// [`procedural::builtin_at`]); files do not move.
pub fn resolve_at(spec: &str, time_seconds: f32) -> Result<Scene> {
    let looks_like_path = spec.contains('.') || spec.contains('/') || spec.contains('\\');
    if !looks_like_path {
        return procedural::builtin_at(spec, time_seconds);
    }
    load(Path::new(spec))
}

/// Loads a scene file, choosing the loader by extension. A bare model gets a camera framed to its
/// bounds and a default light.
pub fn load(path: &Path) -> Result<Scene> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    let mut budget = Budget::default();
    let scene = match ext.as_str() {
        "toml" => toml_loader::load(path)?,
        "obj" => framed(obj_loader::load(path, &mut budget)?),
        "gltf" | "glb" => framed(gltf_loader::load(path, &mut budget)?),
        _ => {
            return Err(Error::UnsupportedFormat {
                path: path.to_owned(),
            })
        }
    };
    scene.validate()?;
    Ok(scene)
}

/// Loads an OBJ held in memory, with the contents of its material library.
///
/// The same parser as [`load`] uses for `.obj` files. Every `mtllib` statement in `obj` refers to
/// `mtl`; an OBJ that names an `mtllib` when `mtl` is `None` is an error, as is one that uses a
/// material `mtl` does not define. Errors name the source as `<in-memory OBJ>`.
///
/// Hostile input gives an error, never a panic, and what is allocated is bounded (see
/// [`MAX_VERTICES`] and [`MAX_INDICES`]).
pub fn load_obj_bytes(obj: &[u8], mtl: Option<&[u8]>) -> Result<Vec<Mesh>> {
    obj_loader::load_bytes(obj, mtl, &mut Budget::default())
}

/// Loads a glTF 2.0 model held in memory: JSON `.gltf` text or a binary `.glb` container.
///
/// The same loader as [`load`] uses for `.gltf` and `.glb` files. Buffers and images must be in
/// the GLB's `BIN` chunk or in `data:` URIs: there is no folder to resolve external files against,
/// so a URI naming one is an error. Errors name the source as `<in-memory glTF>`.
///
/// Hostile input gives an error, never a panic, and what is allocated is bounded (see
/// [`MAX_VERTICES`], [`MAX_INDICES`], [`MAX_IMAGE_SIDE`], [`MAX_IMAGE_BYTES`] and
/// [`MAX_TEXTURE_BYTES`]).
pub fn load_gltf_bytes(bytes: &[u8]) -> Result<Vec<Mesh>> {
    gltf_loader::load_bytes(bytes, &mut Budget::default())
}

/// Parses a scene TOML held in memory (the format of `docs/scene-format.md`) and checks the
/// scene ([`Scene::validate`]).
///
/// The same code as [`load`] uses for `.toml` files; mesh `path`s are resolved against
/// `base_dir`. The whole scene, all its meshes together, is held to [`MAX_VERTICES`],
/// [`MAX_INDICES`] and [`MAX_TEXTURE_BYTES`].
pub fn parse_scene_toml(text: &str, base_dir: &Path) -> Result<Scene> {
    let scene = toml_loader::parse(text, base_dir, None)?;
    scene.validate()?;
    Ok(scene)
}
