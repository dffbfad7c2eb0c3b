use super::*;
use crate::scene::gltf_loader::textures::{check_image_size, to_rgba8};
use crate::scene::gltf_loader::uri::{base64_capacity, base64_decode};
use crate::scene::mesh::AlphaMode;
use std::fs;
use std::path::PathBuf;

fn load(path: &Path) -> Result<Vec<Mesh>> {
    super::load(path, &mut Budget::default())
}

/// Standard base64 with padding (RFC 4648), written here for the tests' data URIs.
pub(super) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[test]
fn base64_matches_rfc_4648_vectors() {
    assert_eq!(base64(b""), "");
    assert_eq!(base64(b"f"), "Zg==");
    assert_eq!(base64(b"fo"), "Zm8=");
    assert_eq!(base64(b"foo"), "Zm9v");
    assert_eq!(base64(b"foobar"), "Zm9vYmFy");
}

/// A 2×1 RGB PNG: red, then (0, 128, 255).
pub(super) fn png_rgb() -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, 2, 1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[255, 0, 0, 0, 128, 255]).unwrap();
    }
    out
}

/// Geometry: one triangle (0,0,0), (1,0,0), (0,1,0); u16 indices; UVs. 68 bytes.
pub(super) fn geometry() -> Vec<u8> {
    let mut b = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u16, 1, 2] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]);
    for v in [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    assert_eq!(b.len(), 68);
    b
}

/// The test document. `glb`: the buffer is the GLB's BIN chunk and the image lives in a buffer
/// view; otherwise both are base64 `data:` URIs.
fn document(glb: bool) -> (String, Vec<u8>) {
    let png = png_rgb();
    let mut bin = geometry();
    let png_offset = if glb { bin.len() } else { 0 };
    if glb {
        bin.extend_from_slice(&png);
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
    }
    let buffer = if glb {
        format!(r#"{{"byteLength": {}}}"#, bin.len())
    } else {
        format!(
            r#"{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}"#,
            bin.len(),
            base64(&bin)
        )
    };
    let image = if glb {
        r#"{"bufferView": 3, "mimeType": "image/png"}"#.to_owned()
    } else {
        format!(r#"{{"uri": "data:image/png;base64,{}"}}"#, base64(&png))
    };
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_materials_unlit"],
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [
    {{"name": "parent", "scale": [2, 2, 2], "children": [1]}},
    {{"name": "child", "translation": [1, 0, 0], "mesh": 0}},
    {{"name": "not in the scene", "translation": [0, 0, 5], "mesh": 0}}
  ],
  "meshes": [{{"name": "tri", "primitives": [
    {{"attributes": {{"POSITION": 0, "TEXCOORD_0": 2}}, "indices": 1, "material": 0}},
    {{"attributes": {{"POSITION": 0}}, "material": 1}},
    {{"attributes": {{"POSITION": 0}}, "mode": 0}}
  ]}}],
  "materials": [
    {{"name": "glass", "alphaMode": "BLEND",
      "pbrMetallicRoughness": {{"baseColorFactor": [0.2, 0.4, 0.6, 0.5], "baseColorTexture": {{"index": 0}}}},
      "extensions": {{"KHR_materials_unlit": {{}}}}}},
    {{"name": "cutout", "alphaMode": "MASK", "alphaCutoff": 0.3,
      "pbrMetallicRoughness": {{"baseColorFactor": [1, 0, 0, 0.8]}}}}
  ],
  "textures": [{{"source": 0}}],
  "images": [{image}],
  "buffers": [{buffer}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
    {{"buffer": 0, "byteOffset": 36, "byteLength": 6}},
    {{"buffer": 0, "byteOffset": 44, "byteLength": 24}},
    {{"buffer": 0, "byteOffset": {png_offset}, "byteLength": {png_len}}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}}
  ]
}}"#,
        png_len = if glb { png.len() } else { 4 },
    );
    (json, bin)
}

/// A GLB container: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
fn glb_bytes(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, bytes).unwrap();
    p
}

fn check_loaded(meshes: &[Mesh]) {
    // The points primitive is skipped; node 2 is not in the scene.
    assert_eq!(meshes.len(), 2);
    // world = scale(2) · translate(1, 0, 0): p ↦ 2·(p + (1, 0, 0)).
    let expected = vec![[2.0, 0.0, 0.0], [4.0, 0.0, 0.0], [2.0, 2.0, 0.0]];
    for m in meshes {
        assert_eq!(m.positions, expected, "{}", m.name);
        assert_eq!(m.indices, vec![0, 1, 2]);
        for n in &m.normals {
            assert!((glam::Vec3::from(*n) - glam::Vec3::Z).length() < 1e-6);
        }
    }
    let (glass, cutout) = (&meshes[0], &meshes[1]);
    assert_eq!(glass.name, "tri.0");
    assert_eq!(glass.material.base_color, [0.2, 0.4, 0.6, 0.5]);
    assert_eq!(glass.material.alpha_mode, AlphaMode::Blend);
    assert!(glass.material.unlit);
    assert!(glass.is_transparent());
    assert_eq!(glass.uvs, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let tex = glass.material.base_color_texture.as_ref().unwrap();
    assert_eq!((tex.width, tex.height), (2, 1));
    assert_eq!(tex.rgba8, vec![255, 0, 0, 255, 0, 128, 255, 255]);

    assert_eq!(cutout.name, "tri.1");
    assert_eq!(cutout.material.base_color, [1.0, 0.0, 0.0, 0.8]);
    assert_eq!(cutout.material.alpha_mode, AlphaMode::Mask { cutoff: 0.3 });
    assert!(!cutout.material.unlit && !cutout.is_transparent());
    assert!(cutout.material.base_color_texture.is_none());
    assert_eq!(cutout.uvs, vec![[0.0, 0.0]; 3]);
}

#[test]
fn gltf_with_data_uris_applies_node_transforms_and_materials() {
    let dir = tempfile::tempdir().unwrap();
    let (json, _) = document(false);
    let path = write(dir.path(), "tri.gltf", json.as_bytes());
    check_loaded(&load(&path).unwrap());
}

#[test]
fn glb_container_loads_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let (json, bin) = document(true);
    let path = write(dir.path(), "tri.glb", &glb_bytes(&json, &bin));
    check_loaded(&load(&path).unwrap());
}

#[test]
fn opaque_forces_alpha_one_and_strips_and_fans_become_lists() {
    let dir = tempfile::tempdir().unwrap();
    let bin = {
        let mut b = Vec::new();
        // A unit square: (0,0), (1,0), (0,1), (1,1) in z = 0.
        for v in [
            0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b
    };
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}},
  "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [
    {{"attributes": {{"POSITION": 0}}, "mode": 5, "material": 0}},
    {{"attributes": {{"POSITION": 0}}, "mode": 6}}
  ]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.5, 0.5, 0.2]}}}}],
  "buffers": [{{"byteLength": 48, "uri": "data:application/octet-stream;base64,{}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 48}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}}]
}}"#,
        base64(&bin)
    );
    // No scenes: the root nodes are used.
    let path = write(dir.path(), "strip.gltf", json.as_bytes());
    let meshes = load(&path).unwrap();
    assert_eq!(meshes.len(), 2);
    let strip = &meshes[0];
    assert_eq!(strip.material.base_color, [0.5, 0.5, 0.5, 1.0]);
    assert_eq!(strip.material.alpha_mode, AlphaMode::Opaque);
    assert_eq!(strip.indices, vec![0, 1, 2, 2, 1, 3]);
    // Default material is white (glTF's default), opaque.
    let fan = &meshes[1];
    assert_eq!(fan.material.base_color, [1.0; 4]);
    assert_eq!(fan.indices, vec![1, 2, 0, 2, 3, 0]);
    // Both CCW seen from +Z? The strip is; the fan (0,1,2,3) folds, so only check the strip.
    for tri in strip.indices.chunks_exact(3) {
        let [a, b, c] =
            [tri[0], tri[1], tri[2]].map(|i| glam::Vec3::from(strip.positions[i as usize]));
        assert!((b - a).cross(c - a).z > 0.0);
    }
}

/// Replaces `from` by `to` in the data-URI document and returns the file's load error.
fn error_after_edit(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let (json, _) = document(false);
    assert!(json.contains(from), "test bug: {from} not in the document");
    let path = write(dir, name, json.replacen(from, to, 1).as_bytes());
    match load(&path) {
        Ok(m) => panic!("{name}: expected an error, got {} meshes", m.len()),
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains(name), "{e}");
            e
        }
    }
}

#[test]
fn malformed_gltf_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases = [
        (
            "syntax.gltf",
            r#""asset": {"version": "2.0"},"#,
            r#""asset": {"version": "2.0"} oops"#,
            "glTF",
        ),
        (
            "count.gltf",
            r#""count": 3, "type": "VEC2""#,
            r#""count": 3000000000, "type": "VEC2""#,
            "do not fit",
        ),
        (
            "view.gltf",
            r#""byteOffset": 44, "byteLength": 24"#,
            r#""byteOffset": 44, "byteLength": 2400"#,
            "runs past",
        ),
        (
            "imgview.gltf",
            r#""uri": "data:image/png"#,
            r#""bufferView": 9, "mimeType": "image/png", "x": "data:image/png"#,
            "images[0].bufferView",
        ),
        (
            "postype.gltf",
            r#""type": "VEC3", "min""#,
            r#""type": "VEC2", "min""#,
            "POSITION",
        ),
        (
            "idxtype.gltf",
            r#""componentType": 5123"#,
            r#""componentType": 5126"#,
            "indices",
        ),
        (
            "cycle.gltf",
            r#""mesh": 0},"#,
            r#""mesh": 0, "children": [0]},"#,
            "cycle",
        ),
        (
            "extbuf.gltf",
            r#""uri": "data:application/octet-stream;base64,"#,
            r#""uri": "nothere.bin", "x": ""#,
            "'nothere.bin'",
        ),
        (
            "badidx.gltf",
            r#""indices": 1, "material": 0"#,
            r#""indices": 0, "material": 0"#,
            "indices",
        ),
    ];
    for (name, from, to, expect) in cases {
        let e = error_after_edit(d, name, from, to);
        assert!(e.contains(expect), "{name}: {e}");
    }
    // Sparse accessors.
    let e = error_after_edit(
        d,
        "sparse.gltf",
        r#""count": 3, "type": "VEC2"}"#,
        r#""count": 3, "type": "VEC2", "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123}, "values": {"bufferView": 2}}}"#,
    );
    assert!(e.contains("sparse"), "{e}");

    // Only points: nothing drawable.
    let (json, _) = document(false);
    let only_points = json
        .replace(r#""indices": 1, "material": 0}"#, r#""mode": 0}"#)
        .replace(r#""material": 1}"#, r#""mode": 1}"#);
    let path = write(d, "points.gltf", only_points.as_bytes());
    let e = load(&path).unwrap_err().to_string();
    assert!(e.contains("nothing drawable"), "{e}");

    for (name, text) in [
        ("empty.gltf", ""),
        ("garbage.gltf", "{ this is not json"),
        ("notgltf.gltf", "{}"),
        ("array.gltf", "[1, 2, 3]"),
    ] {
        let path = write(d, name, text.as_bytes());
        let e = load(&path).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    let e = load(&d.join("missing.gltf")).unwrap_err().to_string();
    assert!(e.contains("missing.gltf"), "{e}");
}

#[test]
fn malformed_glb_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (json, bin) = document(true);
    let good = glb_bytes(&json, &bin);
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("magic.glb", b"glTF".to_vec()),
        ("short.glb", b"glTF\x02\x00\x00\x00\x05".to_vec()),
        (
            "garbage.glb",
            (0..200u32).map(|i| (i * 7919 % 251) as u8).collect(),
        ),
        ("truncated.glb", good[..good.len() / 2].to_vec()),
    ];
    let mut tiny = good.clone();
    tiny[8..12].copy_from_slice(&4u32.to_le_bytes());
    cases.push(("tinylen.glb", tiny));
    let mut huge = good.clone();
    huge[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    cases.push(("hugelen.glb", huge));
    let mut version = good.clone();
    version[4..8].copy_from_slice(&1u32.to_le_bytes());
    cases.push(("version.glb", version));
    let mut chunk = good.clone();
    chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    cases.push(("chunklen.glb", chunk));
    let mut chunk_type = good.clone();
    chunk_type[16..20].copy_from_slice(b"BIN\0");
    cases.push(("chunktype.glb", chunk_type));
    // An image buffer view past the end of the buffer.
    let png_view = format!(r#""byteOffset": 68, "byteLength": {}}}"#, png_rgb().len());
    assert!(json.contains(&png_view));
    let past = json.replace(&png_view, r#""byteOffset": 68, "byteLength": 100000}"#);
    cases.push(("imagepast.glb", glb_bytes(&past, &bin)));
    // The BIN chunk shorter than the buffer's byteLength.
    cases.push(("shortbin.glb", glb_bytes(&json, &bin[..40])));
    for (name, bytes) in cases {
        let path = write(d, name, &bytes);
        match load(&path) {
            Ok(_) => panic!("{name}: expected an error"),
            Err(e) => {
                assert!(e.to_string().contains(name), "{e}")
            }
        }
    }
}

#[test]
fn pixel_formats_convert_to_rgba8() {
    use gltf::image::{Data, Format};
    let data = |format, pixels: Vec<u8>| Data {
        format,
        width: 1,
        height: 1,
        pixels,
    };
    let cases = [
        (data(Format::R8, vec![7]), [7, 7, 7, 255]),
        (data(Format::R8G8, vec![7, 9]), [7, 7, 7, 9]),
        (data(Format::R8G8B8, vec![1, 2, 3]), [1, 2, 3, 255]),
        (data(Format::R8G8B8A8, vec![1, 2, 3, 4]), [1, 2, 3, 4]),
        (
            data(
                Format::R16G16B16A16,
                [0x1234u16, 0xff00, 0x0080, 0xffff]
                    .iter()
                    .flat_map(|v| v.to_ne_bytes())
                    .collect(),
            ),
            [0x12, 0xff, 0x00, 0xff],
        ),
    ];
    for (d, expected) in cases {
        assert_eq!(
            to_rgba8(&d).unwrap().rgba8,
            expected.to_vec(),
            "{:?}",
            d.format
        );
    }
    let float = data(Format::R32G32B32FLOAT, vec![0; 12]);
    assert!(to_rgba8(&float).unwrap_err().contains("not supported"));
    let short = data(Format::R8G8B8, vec![1, 2]);
    assert!(to_rgba8(&short).is_err());
}

/// Loads bytes through the in-memory entry point, with a fresh budget.
fn from_memory(bytes: &[u8]) -> Result<Vec<Mesh>> {
    load_bytes(bytes, &mut Budget::default())
}

fn memory_err(bytes: &[u8]) -> String {
    match from_memory(bytes) {
        Ok(m) => panic!("expected an error, got {} meshes", m.len()),
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains("<in-memory glTF>"), "{e}");
            e
        }
    }
}

#[test]
fn bytes_load_the_same_as_files() {
    let (json, _) = document(false);
    check_loaded(&from_memory(json.as_bytes()).unwrap());
    let (json, bin) = document(true);
    check_loaded(&from_memory(&glb_bytes(&json, &bin)).unwrap());
}

#[test]
fn base64_decoding_round_trips_and_refuses_junk() {
    for len in 0..40u32 {
        let bytes: Vec<u8> = (0..len).map(|i| (i * 37 + 11) as u8).collect();
        let text = base64(&bytes);
        assert_eq!(base64_decode(&text).unwrap(), bytes);
        assert_eq!(base64_decode(text.trim_end_matches('=')).unwrap(), bytes);
        assert!(base64_capacity(&text) >= bytes.len());
    }
    assert!(base64_decode("Zm9v!").unwrap_err().contains("alphabet"));
    assert!(base64_decode("Zm9vY").unwrap_err().contains("lone"));
    assert!(base64_decode("Zg===").unwrap_err().contains("padding"));
}

#[test]
fn a_byte_length_claim_larger_than_the_data_is_refused_before_decoding() {
    let (json, bin) = document(false);
    let claim = format!(r#""byteLength": {}, "uri""#, bin.len());
    assert!(json.contains(&claim));
    let huge = json.replace(&claim, r#""byteLength": 4000000000, "uri""#);
    let e = memory_err(huge.as_bytes());
    assert!(
        e.contains("declares byteLength 4000000000 but its payload holds at most"),
        "{e}"
    );
    // In a GLB: the BIN chunk is 1288 − 20 − JSON bytes, the claim 4 GB.
    let (json, bin) = document(true);
    let claim = format!(r#"{{"byteLength": {}}}"#, bin.len());
    let huge = json.replace(&claim, r#"{"byteLength": 4000000000}"#);
    let e = memory_err(&glb_bytes(&huge, &bin));
    assert!(e.contains("runs past") || e.contains("byteLength"), "{e}");
}

/// A PNG whose IHDR claims `width × height` while its data is a few bytes.
fn png_claiming(width: u32, height: u32) -> Vec<u8> {
    let mut png = png_rgb();
    // Signature (8), IHDR length and type (8), then width and height, then the CRC at 29..33.
    png[16..20].copy_from_slice(&width.to_be_bytes());
    png[20..24].copy_from_slice(&height.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    png
}

/// CRC-32 (IEEE), as PNG chunks use.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = u32::MAX;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

#[test]
fn images_claiming_huge_sizes_are_refused_before_decoding() {
    let (json, _) = document(false);
    let good = format!(r#""uri": "data:image/png;base64,{}""#, base64(&png_rgb()));
    assert!(json.contains(&good));
    for (w, h, expect) in [
        (100_000, 100_000, "the image is 100000×100000"),
        (16_385, 1, "16384 texels per side"),
        (1, 16_385, "16384 texels per side"),
        // Within the side limit but 1 GiB as RGBA8.
        (16_384, 16_384, "268435456 bytes"),
    ] {
        let bad = format!(
            r#""uri": "data:image/png;base64,{}""#,
            base64(&png_claiming(w, h))
        );
        let started = std::time::Instant::now();
        let e = memory_err(json.replace(&good, &bad).as_bytes());
        assert!(e.contains("image 0") && e.contains(expect), "{e}");
        assert!(
            started.elapsed().as_secs() < 5,
            "{w}×{h} took {:?}",
            started.elapsed()
        );
    }
    // The limits themselves.
    assert!(check_image_size(8192, 8192).is_ok());
    assert!(check_image_size(16384, 4096).is_ok());
    assert!(check_image_size(16384, 4097).is_err());
    assert!(check_image_size(u32::MAX, u32::MAX).is_err());
}

#[test]
fn shared_children_cannot_make_the_node_walk_exponential() {
    // 63 levels of two edges to the next node (2^63 paths), no meshes: this hung the walk.
    let nodes: Vec<String> = (0..63)
        .map(|i| format!(r#"{{"children": [{0}, {0}]}}"#, i + 1))
        .chain(std::iter::once("{}".to_owned()))
        .collect();
    let json = format!(
        r#"{{"asset": {{"version": "2.0"}}, "scenes": [{{"nodes": [0]}}], "nodes": [{}]}}"#,
        nodes.join(",")
    );
    let e = memory_err(json.as_bytes());
    assert!(e.contains("more than 1000000 node instances"), "{e}");
}

#[test]
fn instancing_is_held_to_the_load_budget() {
    let (json, bin) = document(true);
    let glb = glb_bytes(&json, &bin);
    // Nearly full: the first primitive's 3 vertices no longer fit.
    let mut budget = Budget::default();
    budget
        .charge_geometry(crate::scene::budget::MAX_VERTICES - 2, 0)
        .unwrap();
    let e = load_bytes(&glb, &mut budget).unwrap_err().to_string();
    assert!(e.contains("more than 16777216 vertices"), "{e}");
    // Texture copies count too: each mesh holds one.
    let mut budget = Budget::default();
    budget
        .charge_texture(crate::scene::budget::MAX_TEXTURE_BYTES - 4)
        .unwrap();
    let e = load_bytes(&glb, &mut budget).unwrap_err().to_string();
    assert!(
        e.contains("image 0") && e.contains("textures would take"),
        "{e}"
    );
}

#[test]
fn uris_are_checked_without_panicking() {
    let (json, _) = document(false);
    let data = r#""uri": "data:application/octet-stream;base64,"#;
    // A %-escape that decodes to invalid UTF-8 made the gltf crate panic (an unwrap).
    let dir = tempfile::tempdir().unwrap();
    let e = error_after_edit(
        dir.path(),
        "percent.gltf",
        data,
        r#""uri": "%ff.bin", "x": ""#,
    );
    assert!(
        e.contains("not UTF-8 once its %-escapes are decoded"),
        "{e}"
    );
    // From memory there is no folder for external files.
    let e = memory_err(
        json.replacen(data, r#""uri": "a.bin", "x": ""#, 1)
            .as_bytes(),
    );
    assert!(
        e.contains("cannot be read for a glTF loaded from memory"),
        "{e}"
    );
    let e = memory_err(
        json.replacen(data, r#""uri": "http://x/a.bin", "x": ""#, 1)
            .as_bytes(),
    );
    assert!(e.contains("scheme"), "{e}");
    let e = memory_err(
        json.replacen(data, r#""uri": "data:,", "x": ""#, 1)
            .as_bytes(),
    );
    assert!(e.contains("not base64"), "{e}");
    // An external buffer that is not a regular file (the gltf crate would read a FIFO forever).
    fs::create_dir(dir.path().join("folder.bin")).unwrap();
    let e = error_after_edit(
        dir.path(),
        "dir.gltf",
        data,
        r#""uri": "folder.bin", "x": ""#,
    );
    assert!(e.contains("not a regular file"), "{e}");
    // %-escapes are decoded for files, as the gltf crate does.
    let (json, bin) = document(false);
    let inline = format!(
        r#""uri": "data:application/octet-stream;base64,{}""#,
        base64(&bin)
    );
    fs::write(dir.path().join("my data.bin"), &bin).unwrap();
    let path = write(
        dir.path(),
        "external.gltf",
        json.replace(&inline, r#""uri": "my%20data.bin""#)
            .as_bytes(),
    );
    check_loaded(&load(&path).unwrap());
}

/// Found by `cargo fuzz run gltf` (and `glb`): `gltf-json`'s validation indexed the accessors
/// with a primitive's POSITION unchecked and panicked. The inputs are in
/// `fuzz/regressions/gltf/` and `fuzz/regressions/glb/`.
#[test]
fn a_position_naming_a_missing_accessor_is_an_error() {
    let json = r#"{"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 5}}]}]}"#;
    let e = memory_err(json.as_bytes());
    assert!(
        e.contains("POSITION names accessor 5, but there are 0 accessors"),
        "{e}"
    );
    let (json, bin) = document(true);
    let bad = json.replacen(
        r#""POSITION": 0, "TEXCOORD_0""#,
        r#""POSITION": 7, "TEXCOORD_0""#,
        1,
    );
    assert_ne!(bad, json);
    let e = memory_err(&glb_bytes(&bad, &bin));
    assert!(e.contains("POSITION names accessor 7"), "{e}");
}

/// Found by `cargo fuzz run gltf`: `gltf::Image::source` unwraps a missing `uri` (and a missing
/// `mimeType` beside a `bufferView`). The inputs are in `fuzz/regressions/gltf/`.
#[test]
fn an_image_with_no_source_is_an_error() {
    let (json, _) = document(false);
    let image = format!(
        r#"{{"uri": "data:image/png;base64,{}"}}"#,
        base64(&png_rgb())
    );
    assert!(json.contains(&image));
    let e = memory_err(json.replace(&image, "{}").as_bytes());
    assert!(
        e.contains("image 0") && e.contains("neither a bufferView nor a uri"),
        "{e}"
    );
    // A bufferView without a mimeType: the format is read from the data's signature.
    let (json, bin) = document(true);
    let with_mime = r#"{"bufferView": 3, "mimeType": "image/png"}"#;
    assert!(json.contains(with_mime));
    let without = json.replace(with_mime, r#"{"bufferView": 3}"#);
    check_loaded(&from_memory(&glb_bytes(&without, &bin)).unwrap());
    // Bytes that are no image: the texture is dropped with a warning, not the model.
    let not_an_image = json.replace(with_mime, r#"{"bufferView": 0}"#);
    let (meshes, warnings) =
        crate::scene::warnings::collect_warnings(|| from_memory(&glb_bytes(&not_an_image, &bin)));
    let meshes = meshes.unwrap();
    assert!(meshes[0].material.base_color_texture.is_none());
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("material 'glass'")
            && warnings[0].contains("image 0")
            && warnings[0].contains("neither PNG nor JPEG")
            && warnings[0].contains("drawn with the baseColorFactor only"),
        "{warnings:?}"
    );
}
