//! glTF extensions and images Lamina cannot use: required and optional extensions,
//! `KHR_materials_pbrSpecularGlossiness`, `KHR_materials_transmission` + `KHR_materials_volume`,
//! `KHR_texture_transform`, undecodable images, and the warnings for emission and vertex
//! colours. Documents are written here as JSON with `data:` URIs.

use super::tests::{base64, geometry, png_rgb};
use super::*;
use crate::scene::mesh::{AlphaMode, BlendMode, Texture};
use crate::scene::warnings::collect_warnings;

/// A document: one mesh whose primitives (`POSITION` 0, `TEXCOORD_0` 2, indices 1) use the
/// materials `0..materials.len()` in turn; `images` are image JSON objects, each its own
/// texture; `top` is extra top-level JSON (ending in a comma).
fn document(top: &str, materials: &[&str], images: &[String]) -> String {
    let bin = geometry();
    let primitives: Vec<String> = (0..materials.len().max(1))
        .map(|i| {
            let material = if materials.is_empty() {
                String::new()
            } else {
                format!(r#", "material": {i}"#)
            };
            format!(
                r#"{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 2}}, "indices": 1{material}}}"#
            )
        })
        .collect();
    let textures: Vec<String> = (0..images.len())
        .map(|i| format!(r#"{{"source": {i}}}"#))
        .collect();
    format!(
        r#"{{
  "asset": {{"version": "2.0"}}, {top}
  "nodes": [{{"mesh": 0}}],
  "meshes": [{{"name": "tri", "primitives": [{primitives}]}}],
  "materials": [{materials}],
  "textures": [{textures}],
  "images": [{images}],
  "buffers": [{{"byteLength": {len}, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
    {{"buffer": 0, "byteOffset": 36, "byteLength": 6}},
    {{"buffer": 0, "byteOffset": 44, "byteLength": 24}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}},
    {{"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"}}
  ]
}}"#,
        primitives = primitives.join(", "),
        materials = materials.join(", "),
        textures = textures.join(", "),
        images = images.join(", "),
        len = bin.len(),
        data = base64(&bin),
    )
}

/// The PNG of the shared tests (2×1: red, then (0, 128, 255)) as an image object.
fn png_image() -> String {
    format!(
        r#"{{"uri": "data:image/png;base64,{}"}}"#,
        base64(&png_rgb())
    )
}

fn load_json(json: &str) -> (Result<Vec<Mesh>>, Vec<String>) {
    collect_warnings(|| load_bytes(json.as_bytes(), &mut Budget::default()))
}

/// The texel a sampler with `Repeat` wrapping and nearest filtering reads at `uv`.
fn sample(texture: &Texture, uv: [f32; 2]) -> [u8; 4] {
    let wrap = |t: f32, n: u32| ((t.rem_euclid(1.0) * n as f32) as u32).min(n - 1) as usize;
    let (x, y) = (wrap(uv[0], texture.width), wrap(uv[1], texture.height));
    let at = (y * texture.width as usize + x) * 4;
    texture.rgba8[at..at + 4].try_into().unwrap()
}

#[test]
fn an_unsupported_required_extension_is_an_error_naming_it_and_the_supported_ones() {
    let top = r#""extensionsUsed": ["KHR_draco_mesh_compression", "KHR_texture_transform"],
                 "extensionsRequired": ["KHR_draco_mesh_compression", "KHR_texture_transform"],"#;
    let (meshes, _) = load_json(&document(top, &[], &[]));
    let e = meshes.unwrap_err().to_string();
    assert!(
        e.contains("requires extension KHR_draco_mesh_compression (extensionsRequired)")
            && e.contains("Lamina supports KHR_materials_emissive_strength, KHR_materials_unlit, KHR_materials_pbrSpecularGlossiness, KHR_materials_transmission, KHR_materials_volume, KHR_texture_transform"),
        "{e}"
    );
    // A supported one may be required.
    let top = r#""extensionsUsed": ["KHR_texture_transform"],
                 "extensionsRequired": ["KHR_texture_transform"],"#;
    let (meshes, warnings) = load_json(&document(top, &[], &[]));
    assert_eq!(meshes.unwrap().len(), 1);
    assert!(warnings.is_empty(), "{warnings:?}");
}

#[test]
fn an_unsupported_optional_extension_is_one_warning() {
    let top = r#""extensionsUsed": ["KHR_materials_clearcoat", "EXT_meshopt_compression", "KHR_materials_clearcoat"],"#;
    let clearcoat = r#"{"extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}}"#;
    let (meshes, warnings) = load_json(&document(top, &[clearcoat, clearcoat], &[]));
    assert_eq!(meshes.unwrap().len(), 2);
    assert_eq!(
        warnings,
        vec![
            "<in-memory glTF>: glTF extension KHR_materials_clearcoat is not supported; what it \
             adds is ignored (the file does not require it)"
                .to_owned(),
            "<in-memory glTF>: glTF extension EXT_meshopt_compression is not supported; what it \
             adds is ignored (the file does not require it)"
                .to_owned(),
        ]
    );
}

#[test]
fn specular_glossiness_diffuse_is_the_base_colour() {
    let top = r#""extensionsUsed": ["KHR_materials_pbrSpecularGlossiness"],"#;
    let material = r#"{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]},
        "extensions": {"KHR_materials_pbrSpecularGlossiness": {
            "diffuseFactor": [0.1, 0.2, 0.3, 0.4], "diffuseTexture": {"index": 0},
            "specularFactor": [1, 1, 1], "glossinessFactor": 0.5}},
        "alphaMode": "BLEND"}"#;
    let (meshes, warnings) = load_json(&document(top, &[material], &[png_image()]));
    let meshes = meshes.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let m = &meshes[0].material;
    assert_eq!(m.base_color, [0.1, 0.2, 0.3, 0.4]);
    assert_eq!(m.alpha_mode, AlphaMode::Blend);
    let tex = m.base_color_texture.as_ref().unwrap();
    assert_eq!(tex.rgba8, vec![255, 0, 0, 255, 0, 128, 255, 255]);
}

#[test]
fn transmission_is_a_multiply_filter_attenuated_by_the_volume() {
    let top = r#""extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume"],"#;
    let clear = r#"{"name": "clear", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.8, 1, 1]},
        "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}}}"#;
    // Beer–Lambert through thickness 2 with attenuationColor reached at distance 1: c².
    let thick = r#"{"name": "thick", "extensions": {
        "KHR_materials_transmission": {"transmissionFactor": 0.5},
        "KHR_materials_volume": {"thicknessFactor": 2, "attenuationDistance": 1,
                                 "attenuationColor": [0.25, 0.5, 1]}}}"#;
    // Thickness 0 is a thin wall: the volume changes nothing.
    let thin = r#"{"name": "thin", "extensions": {
        "KHR_materials_transmission": {"transmissionFactor": 1},
        "KHR_materials_volume": {"attenuationDistance": 1, "attenuationColor": [0.25, 0.5, 1]}}}"#;
    let none = r#"{"name": "none", "extensions": {"KHR_materials_transmission": {}}}"#;
    let (meshes, warnings) = load_json(&document(top, &[clear, thick, thin, none], &[]));
    let meshes = meshes.unwrap();
    let expect = [
        [0.5, 0.8, 1.0, 1.0],
        [0.0625, 0.25, 1.0, 0.5],
        [1.0, 1.0, 1.0, 1.0],
    ];
    for (m, colour) in meshes.iter().zip(expect) {
        assert_eq!(m.material.blend, BlendMode::Multiply, "{}", m.name);
        assert_eq!(m.material.alpha_mode, AlphaMode::Blend, "{}", m.name);
        assert_eq!(m.material.base_color, colour, "{}", m.name);
    }
    // Full transmission through base colour c: what is behind, times c.
    let seen = BlendMode::Multiply.blend(meshes[0].material.base_color, [0.5, 0.5, 0.5]);
    assert_eq!(seen, [0.25, 0.4, 0.5]);
    // transmissionFactor defaults to 0: an ordinary opaque material.
    assert_eq!(meshes[3].material.blend, BlendMode::Over);
    assert_eq!(meshes[3].material.alpha_mode, AlphaMode::Opaque);
    // Half transmission loses the reflected half: said once.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("material 'thick': KHR_materials_transmission factor 0.5"),
        "{warnings:?}"
    );
}

#[test]
fn texture_transform_is_baked_into_the_uvs() {
    let top = r#""extensionsUsed": ["KHR_texture_transform"],"#;
    let offset = r#"{"name": "offset", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0]}}}}}"#;
    let all = r#"{"name": "all", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "scale": [2, 1],
                                                 "rotation": 1.5707963267948966}}}}}"#;
    let (meshes, warnings) = load_json(&document(top, &[offset, all], &[png_image()]));
    let meshes = meshes.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    // The file's UVs are (0,0), (1,0), (0,1). Offset 0.5: vertex 0 now reads the second texel.
    let tex = meshes[0].material.base_color_texture.as_ref().unwrap();
    assert_eq!(meshes[0].uvs, vec![[0.5, 0.0], [1.5, 0.0], [0.5, 1.0]]);
    assert_eq!(sample(tex, meshes[0].uvs[0]), [0, 128, 255, 255]);
    assert_eq!(sample(tex, [0.0, 0.0]), [255, 0, 0, 255]);
    // The extension's matrix T·R·S, R = [[cos, −sin], [sin, cos]] (its GLSL, column-major):
    // (1,0) → scale (2,0) → rotate (0,2) → offset (0.5, 2); (0,1) → (0,1) → (−1,0) → (−0.5, 0).
    let expect = [[0.5, 0.0], [0.5, 2.0], [-0.5, 0.0]];
    for (got, want) in meshes[1].uvs.iter().zip(expect) {
        assert!(
            (got[0] - want[0]).abs() < 1e-6 && (got[1] - want[1]).abs() < 1e-6,
            "{:?}",
            meshes[1].uvs
        );
    }
}

#[test]
fn images_that_cannot_be_decoded_warn_and_fall_back_to_the_factor() {
    // A KTX2 file's identifier, then nothing Lamina can decode.
    let ktx2 = [
        0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
    ];
    let image = format!(
        r#"{{"uri": "data:image/ktx2;base64,{}", "mimeType": "image/ktx2"}}"#,
        base64(&ktx2)
    );
    let material = r#"{"name": "ktx", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.2, 0.3, 1], "baseColorTexture": {"index": 0}}}"#;
    let (meshes, warnings) = load_json(&document("", &[material, material], &[image]));
    let meshes = meshes.unwrap();
    for m in &meshes {
        assert_eq!(m.material.base_color, [0.1, 0.2, 0.3, 1.0]);
        assert!(m.material.base_color_texture.is_none());
    }
    // Once for the image, though two primitives use it.
    assert_eq!(
        warnings,
        vec![
            "<in-memory glTF>: material 'ktx': base colour texture (image 0): the image is \
             neither PNG nor JPEG (MIME type image/ktx2); drawn with the baseColorFactor only"
                .to_owned()
        ]
    );
    // A missing external image: the file is named.
    let dir = tempfile::tempdir().unwrap();
    let json = document("", &[material], &[r#"{"uri": "gone.png"}"#.to_owned()]);
    let path = dir.path().join("a.gltf");
    std::fs::write(&path, json).unwrap();
    let (meshes, warnings) = collect_warnings(|| super::load(&path, &mut Budget::default()));
    assert!(meshes.unwrap()[0].material.base_color_texture.is_none());
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("image 0): 'gone.png'")
            && warnings[0].contains("gone.png: No such file")
            && warnings[0].contains("drawn with the baseColorFactor only"),
        "{warnings:?}"
    );
}

#[test]
fn emission_and_vertex_colours_are_read() {
    let lamp = r#"{"name": "lamp", "emissiveFactor": [1, 0.5, 0],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}}"#;
    let plain = r#"{"name": "plain", "emissiveFactor": [0.25, 0, 0.5]}"#;
    // COLOR_0 points at the POSITION accessor (VEC3 float): each colour is its position, alpha 1.
    let json = document("", &[lamp, plain], &[])
        .replace(r#""TEXCOORD_0": 2}"#, r#""TEXCOORD_0": 2, "COLOR_0": 0}"#);
    let (meshes, warnings) = load_json(&json);
    let meshes = meshes.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(
        meshes[0].material.emissive,
        [4.0, 2.0, 0.0],
        "factor × strength"
    );
    assert_eq!(
        meshes[1].material.emissive,
        [0.25, 0.0, 0.5],
        "strength 1 without the extension"
    );
    for mesh in &meshes {
        let expected: Vec<[f32; 4]> = mesh
            .positions
            .iter()
            .map(|&[x, y, z]| [x, y, z, 1.0])
            .collect();
        assert_eq!(mesh.colors, expected, "COLOR_0 read as RGBA");
    }
}

#[test]
fn a_textured_emission_is_left_out_and_named() {
    let material =
        r#"{"name": "screen", "emissiveFactor": [1, 1, 1], "emissiveTexture": {"index": 0}}"#;
    let (meshes, warnings) = load_json(&document("", &[material], &[png_image()]));
    let meshes = meshes.unwrap();
    assert_eq!(meshes[0].material.emissive, [0.0; 3]);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("screen") && warnings[0].contains("emissiveTexture is not supported"),
        "{warnings:?}"
    );
}

#[test]
fn double_sided_follows_the_material_and_defaults_to_single_sided() {
    let materials = [
        r#"{"doubleSided": true}"#,
        r#"{"doubleSided": false}"#,
        r#"{"name": "unsaid"}"#,
    ];
    let (meshes, warnings) = load_json(&document("", &materials, &[]));
    let meshes = meshes.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let sides: Vec<bool> = meshes.iter().map(|m| m.material.double_sided).collect();
    // glTF 2.0: `doubleSided` defaults to false.
    assert_eq!(sides, [true, false, false]);
}
