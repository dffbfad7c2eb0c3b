//! The [`Scene`] the renderer draws, and [`framed`], which wraps bare meshes in one.

use crate::scene::camera::Camera;
use crate::scene::light::{default_light, Light};
use crate::scene::mesh::{bounds, Mesh};
use crate::Result;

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
        bounds(self.meshes.iter().flat_map(|m| m.positions.iter()))
    }

    /// Total triangle count over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }
}

/// Wraps bare meshes in a scene: camera framed to their bounds, one default directional light.
pub fn framed(meshes: Vec<Mesh>) -> Scene {
    let (min, max) =
        bounds(meshes.iter().flat_map(|m| m.positions.iter())).unwrap_or(([-1.0; 3], [1.0; 3]));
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
