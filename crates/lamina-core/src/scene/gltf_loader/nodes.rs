//! The node walk: each node's matrix composed with its parent's, and each mesh instanced there.

use crate::scene::budget::Budget;
use crate::scene::gltf_loader::error::Fail;
use crate::scene::gltf_loader::loader::Loader;
use crate::scene::mesh::Mesh;
use crate::scene::warnings::Once;
use crate::Result;
use glam::Mat4;
use std::collections::HashMap;
use std::path::Path;

/// Deepest node hierarchy accepted (deeper ones are almost certainly cycles or hostile).
const MAX_DEPTH: usize = 128;
/// Most primitive instances accepted (nodes may share meshes).
const MAX_INSTANCES: usize = 100_000;
/// Most node visits in the walk of the hierarchy (a node reached along several paths counts
/// once per path).
const MAX_NODE_VISITS: usize = 1_000_000;

/// Walks the default scene (else the first scene, else every root node) and builds the meshes
/// of every node on the way.
pub(super) fn walk<'a>(
    fail: Fail<'a>,
    base: Option<&'a Path>,
    buffers: &'a [gltf::buffer::Data],
    document: &'a gltf::Document,
    budget: &'a mut Budget,
    warnings: Once,
) -> Result<Vec<Mesh>> {
    let roots: Vec<gltf::Node> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().len()];
            for node in document.nodes() {
                for child in node.children() {
                    if let Some(flag) = is_child.get_mut(child.index()) {
                        *flag = true;
                    }
                }
            }
            document.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };

    let mut loader = Loader {
        fail,
        base,
        buffers,
        document,
        budget,
        textures: HashMap::new(),
        meshes: Vec::new(),
        skipped: 0,
        instances: 0,
        visits: 0,
        on_path: vec![false; document.nodes().len()],
        warnings,
    };

    for root in roots {
        loader.visit(&root, Mat4::IDENTITY, 0)?;
    }
    if loader.meshes.is_empty() {
        let why = if loader.skipped > 0 {
            format!(
                "nothing drawable: {} primitive(s) are points or lines, which are not supported",
                loader.skipped
            )
        } else {
            "the scene has no meshes".to_owned()
        };
        return Err(loader.fail.err(why));
    }
    Ok(loader.meshes)
}

impl Loader<'_> {
    fn visit(&mut self, node: &gltf::Node, parent: Mat4, depth: usize) -> Result<()> {
        let index = node.index();
        self.visits += 1;
        if self.visits > MAX_NODE_VISITS {
            return Err(self.fail.err(format!(
                "the node hierarchy has more than {MAX_NODE_VISITS} node instances \
                 (nodes reached along several paths count once per path)"
            )));
        }
        if depth > MAX_DEPTH {
            return Err(self
                .fail
                .err(format!("the node hierarchy is deeper than {MAX_DEPTH}")));
        }
        if self.on_path.get(index).copied().unwrap_or(true) {
            return Err(self
                .fail
                .err(format!("node {index} is its own ancestor (a cycle)")));
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(self
                .fail
                .err(format!("node {index} has a non-finite transform")));
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            self.add_mesh(&mesh, &world)?;
        }
        self.on_path[index] = true;
        for child in node.children() {
            self.visit(&child, world, depth + 1)?;
        }
        self.on_path[index] = false;
        Ok(())
    }

    fn add_mesh(&mut self, mesh: &gltf::Mesh, world: &Mat4) -> Result<()> {
        let base_name = mesh
            .name()
            .map(str::to_owned)
            .unwrap_or_else(|| format!("mesh {}", mesh.index()));
        let several = mesh.primitives().len() > 1;
        for primitive in mesh.primitives() {
            let name = if several {
                format!("{base_name}.{}", primitive.index())
            } else {
                base_name.clone()
            };
            self.instances += 1;
            if self.instances > MAX_INSTANCES {
                return Err(self
                    .fail
                    .err(format!("more than {MAX_INSTANCES} primitive instances")));
            }
            let Some(mut out) = self
                .primitive(&primitive, name.clone())
                .map_err(|r| self.fail.err(format!("{name}: {r}")))?
            else {
                self.skipped += 1;
                continue;
            };
            out.transform_by(world);
            out.validate().map_err(|e| self.fail.err(e.to_string()))?;
            self.meshes.push(out);
        }
        Ok(())
    }
}
