//! The state of one glTF load, shared by the node walk, primitives, materials and textures.

use crate::scene::budget::Budget;
use crate::scene::gltf_loader::error::Fail;
use crate::scene::mesh::{Mesh, Texture};
use crate::scene::warnings::Once;
use std::collections::HashMap;
use std::path::Path;

/// State of one load: where to report, the data, and what has been built so far.
pub(super) struct Loader<'a> {
    pub(super) fail: Fail<'a>,
    /// The folder external files are read from; none for a glTF loaded from memory.
    pub(super) base: Option<&'a Path>,
    pub(super) buffers: &'a [gltf::buffer::Data],
    /// The document, for the JSON of images.
    pub(super) document: &'a gltf::Document,
    /// What the load has produced so far (shared with a scene that loads several files).
    pub(super) budget: &'a mut Budget,
    /// Converted base colour textures by image index; `None` for an image that cannot be used
    /// (already warned about).
    pub(super) textures: HashMap<usize, Option<Texture>>,
    pub(super) meshes: Vec<Mesh>,
    /// Primitives skipped because they are points or lines.
    pub(super) skipped: usize,
    pub(super) instances: usize,
    /// Nodes visited so far.
    pub(super) visits: usize,
    /// Nodes on the current root-to-node path, to catch cycles.
    pub(super) on_path: Vec<bool>,
    /// The load's warnings, each said once.
    pub(super) warnings: Once,
}

impl Loader<'_> {
    /// How warnings name the file.
    pub(super) fn source(&self) -> String {
        self.fail.0.display().to_string()
    }
}
