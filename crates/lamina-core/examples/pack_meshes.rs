//! Packs the benchmark meshes (the Stanford bunny and dragon, `../shared/assets/*.obj`) into the
//! compact indexed GLB files the project ships in `assets/` and `lamina_core::scene::procedural`
//! names `bunny` and `dragon` (see `assets/README.md`):
//!
//! ```sh
//! cargo run -p lamina-core --release --example pack_meshes -- ../shared/assets assets
//! ```
//!
//! Each OBJ is read with Lamina's own loader; vertices with bit-identical positions are welded
//! into one (the dragon's OBJ lists every triangle's corners anew), and the result is written
//! as one glTF 2.0 binary: float positions, `u16` indices where the vertices fit, else `u32`,
//! no normals (the loader computes smooth ones) and one default material marked `doubleSided`:
//! an OBJ has no sidedness and Lamina draws its faces from both sides, while a glTF material
//! without the flag (or no material at all) is single-sided. The triangles, their order and
//! every corner's coordinates are the OBJ's.

use std::collections::HashMap;
use std::path::Path;

/// The meshes packed, by file stem.
const MESHES: [&str; 2] = ["bunny", "dragon"];

/// The largest file this may write: the project ships each under 2 MiB.
const MAX_BYTES: usize = 2 << 20;

/// Welds the corners of `positions`/`indices` whose coordinates are bit-identical, keeping the
/// order of first use: the welded positions and the triangles re-indexed.
fn weld(positions: &[[f32; 3]], indices: &[u32]) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut first: HashMap<[u32; 3], u32> = HashMap::new();
    let mut welded = Vec::new();
    let remapped = indices
        .iter()
        .map(|&i| {
            let p = positions[i as usize];
            *first.entry(p.map(f32::to_bits)).or_insert_with(|| {
                welded.push(p);
                welded.len() as u32 - 1
            })
        })
        .collect();
    (welded, remapped)
}

/// Pads `bytes` to a multiple of four with `fill` (GLB chunks are 4-byte aligned).
fn pad4(bytes: &mut Vec<u8>, fill: u8) {
    while !bytes.len().is_multiple_of(4) {
        bytes.push(fill);
    }
}

/// One GLB holding `positions` and `indices` as mesh `name`.
fn glb(name: &str, positions: &[[f32; 3]], indices: &[u32]) -> Vec<u8> {
    let narrow = positions.len() <= usize::from(u16::MAX);
    let mut bin: Vec<u8> = bytemuck::cast_slice(positions).to_vec();
    let position_bytes = bin.len();
    let (component, index_bytes) = if narrow {
        let small: Vec<u16> = indices.iter().map(|&i| i as u16).collect();
        bin.extend_from_slice(bytemuck::cast_slice(&small));
        (5123, small.len() * 2)
    } else {
        bin.extend_from_slice(bytemuck::cast_slice(indices));
        (5125, indices.len() * 4)
    };
    pad4(&mut bin, 0);
    let (lo, hi) = positions
        .iter()
        .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
            (
                std::array::from_fn(|k| lo[k].min(p[k])),
                std::array::from_fn(|k| hi[k].max(p[k])),
            )
        });
    let json = serde_json::json!({
        "asset": { "version": "2.0", "generator": "lamina-core examples/pack_meshes.rs" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "name": name }],
        "materials": [{ "name": name, "doubleSided": true }],
        "meshes": [{ "name": name, "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1, "material": 0 }] }],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": position_bytes, "target": 34962 },
            { "buffer": 0, "byteOffset": position_bytes, "byteLength": index_bytes, "target": 34963 },
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
              "min": lo, "max": hi },
            { "bufferView": 1, "componentType": component, "count": indices.len(), "type": "SCALAR" },
        ],
    });
    let mut text = serde_json::to_vec(&json).expect("the glTF JSON serialises");
    pad4(&mut text, b' ');
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    let u32le = |v: usize| (v as u32).to_le_bytes();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&u32le(total));
    out.extend_from_slice(&u32le(text.len()));
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&u32le(bin.len()));
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [from, to] = args.as_slice() else {
        return Err(
            "usage: pack_meshes <folder of bunny.obj and dragon.obj> <output folder>".into(),
        );
    };
    for name in MESHES {
        let source = Path::new(from).join(format!("{name}.obj"));
        let scene = lamina_core::scene::load(&source).map_err(|e| e.to_string())?;
        let [mesh] = scene.meshes.as_slice() else {
            return Err(format!("{}: expected one mesh", source.display()));
        };
        let (positions, indices) = weld(&mesh.positions, &mesh.indices);
        let bytes = glb(name, &positions, &indices);
        if bytes.len() > MAX_BYTES {
            return Err(format!(
                "{name}: {} bytes, more than {MAX_BYTES}",
                bytes.len()
            ));
        }
        let target = Path::new(to).join(format!("{name}.glb"));
        std::fs::write(&target, &bytes).map_err(|e| format!("{}: {e}", target.display()))?;
        println!(
            "{}: {} triangles, {} vertices welded to {}, {} bytes",
            target.display(),
            indices.len() / 3,
            mesh.positions.len(),
            positions.len(),
            bytes.len()
        );
    }
    Ok(())
}
