//! The benchmark meshes the project ships, as built-in scenes: the Stanford bunny and dragon
//! (`assets/bunny.glb`, `assets/dragon.glb`, packed from the OBJs of the paper's comparison by
//! `examples/pack_meshes.rs`; provenance and acknowledgement in `assets/README.md`), framed and
//! lit as a bare model file is ([`framed`]), so `--scene dragon` is what `--scene dragon.obj`
//! was.

use crate::scene::budget::Budget;
use crate::scene::gltf_loader;
use crate::scene::world::{framed, Scene};
use crate::Result;

/// `assets/bunny.glb`: 69,451 triangles.
const BUNNY: &[u8] = include_bytes!("../../../../../assets/bunny.glb");
/// `assets/dragon.glb`: 100,000 triangles.
const DRAGON: &[u8] = include_bytes!("../../../../../assets/dragon.glb");

/// The shipped meshes by built-in scene name.
pub const SHIPPED: [(&str, &[u8]); 2] = [("bunny", BUNNY), ("dragon", DRAGON)];

/// The scene of shipped mesh `name` ([`SHIPPED`]); `None` for another name.
pub fn shipped(name: &str) -> Option<Result<Scene>> {
    let (_, bytes) = SHIPPED.iter().find(|(n, _)| *n == name)?;
    Some(gltf_loader::load_bytes(bytes, &mut Budget::default()).map(framed))
}
