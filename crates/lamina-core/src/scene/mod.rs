//! Scenes: camera, meshes, materials and lights, plus their loaders and the built-in procedural scenes.
//!
//! Conventions, everywhere in Lamina:
//! - right-handed world space, +Y up; meshes are stored in world space (node transforms baked in);
//! - colours are linear RGB, alpha is straight (not premultiplied);
//! - a mesh is transparent exactly when its material's [`AlphaMode`] is [`AlphaMode::Blend`].

mod camera;
pub mod fuzzing;
mod gltf_loader;
mod mesh;
mod obj_loader;
pub mod procedural;
mod toml_loader;

pub use camera::Camera;
pub use mesh::{bounds, AlphaMode, BlendMode, Material, Mesh, Stencil, StencilTest, Texture};

use crate::{Error, Result};
use std::path::Path;

/// A light source. Intensities are in arbitrary linear units; `color × intensity` is the radiance scale.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// Light from infinitely far away, travelling along `direction`.
    Directional {
        /// Direction the light travels (need not be normalised).
        direction: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
    },
    /// An omnidirectional point light with inverse-square fall-off.
    Point {
        /// World position.
        position: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
    },
    /// A spot light: a point light restricted to a cone around `direction`.
    Spot {
        /// World position.
        position: [f32; 3],
        /// Axis of the cone (need not be normalised).
        direction: [f32; 3],
        /// Linear RGB colour.
        color: [f32; 3],
        /// Scale applied to `color`.
        intensity: f32,
        /// Half angle of the cone, in degrees.
        cone_degrees: f32,
    },
}

/// Everything the renderer draws: one camera, any number of meshes and lights.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The viewpoint.
    pub camera: Camera,
    /// Meshes in draw order (world space).
    pub meshes: Vec<Mesh>,
    /// Light sources.
    pub lights: Vec<Light>,
    /// Linear RGB colour behind everything.
    pub background: [f32; 3],
    /// The scene's own indirect illumination settings (a scene TOML's `[gi]` table, or a
    /// built-in GI scene's choice); `None` leaves them to the caller.
    pub gi: Option<crate::gi::GiSettings>,
}

impl Scene {
    /// Checks every mesh (see [`Mesh::validate`]) and the camera.
    pub fn validate(&self) -> Result<()> {
        self.camera.validate()?;
        for mesh in &self.meshes {
            mesh.validate()?;
        }
        Ok(())
    }

    /// Axis-aligned bounds `(min, max)` of all mesh positions, or `None` for a scene without vertices.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        mesh::bounds(self.meshes.iter().flat_map(|m| m.positions.iter()))
    }

    /// Total triangle count over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }
}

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

/// Wraps bare meshes in a scene: camera framed to their bounds, one default directional light.
pub fn framed(meshes: Vec<Mesh>) -> Scene {
    let (min, max) = mesh::bounds(meshes.iter().flat_map(|m| m.positions.iter()))
        .unwrap_or(([-1.0; 3], [1.0; 3]));
    Scene {
        camera: Camera::framing(min, max),
        meshes,
        lights: vec![default_light()],
        background: DEFAULT_BACKGROUND,
        gi: None,
    }
}

/// The background used when a scene names none.
pub const DEFAULT_BACKGROUND: [f32; 3] = [0.1, 0.1, 0.12];

/// The light given to scenes that name none: white, from above and in front.
pub fn default_light() -> Light {
    Light::Directional {
        direction: [-0.3, -1.0, -0.4],
        color: [1.0, 1.0, 1.0],
        intensity: 1.5,
    }
}
