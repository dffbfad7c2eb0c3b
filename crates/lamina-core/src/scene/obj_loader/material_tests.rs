//! The MTL statements that change how a model looks beyond `Kd`/`d`: the `Tr` rule, `map_Kd`,
//! `map_d`, `Tf` and glass `illum`, and the warnings for what is not drawn. Fixtures are written
//! here (OBJ, MTL and images in a temporary folder).

use super::*;
use crate::scene::{collect_warnings, AlphaMode, BlendMode};
use std::fs;
use std::path::PathBuf;

/// One triangle with texture coordinates (0,0), (1,0), (0,1) per object `o <name>` using
/// material `<name>`.
fn obj_using(mtllib: &str, materials: &[&str]) -> String {
    let mut obj = format!("mtllib {mtllib}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n");
    for m in materials {
        obj.push_str(&format!("o {m}\nusemtl {m}\nf 1/1 2/2 3/3\n"));
    }
    obj
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        fs::create_dir_all(parent).unwrap();
    }
    fs::write(&p, bytes).unwrap();
    p
}

/// A PNG of the given size and colour type (`rgba` texels, row-major; grey images take the red
/// channel).
fn png(width: u32, height: u32, color: png::ColorType, rgba: &[[u8; 4]]) -> Vec<u8> {
    let data: Vec<u8> = rgba
        .iter()
        .flat_map(|t| match color {
            png::ColorType::Grayscale => vec![t[0]],
            png::ColorType::Rgb => vec![t[0], t[1], t[2]],
            _ => t.to_vec(),
        })
        .collect();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(color);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&data).unwrap();
    }
    out
}

/// Loads `obj` (with `mtl` beside it as `m.mtl`) from a new folder; returns the meshes and the
/// warnings.
fn load_with(dir: &Path, obj: &str, mtl: &str) -> (Result<Vec<Mesh>>, Vec<String>) {
    write(dir, "m.mtl", mtl.as_bytes());
    let path = write(dir, "m.obj", obj.as_bytes());
    collect_warnings(|| load(&path, &mut Budget::default()))
}

#[test]
fn meshlab_tr_1_without_d_loads_opaque_with_a_warning_per_material() {
    let dir = tempfile::tempdir().unwrap();
    // As MeshLab writes it: Tr 1.000000 meaning opaque, no d.
    let mtl =
        "newmtl material_0\nKa 0.2 0.2 0.2\nKd 0.6 0.5 0.4\nKs 1 1 1\nTr 1.000000\nillum 2\nNs 0\n\
               newmtl material_1\nKd 0.1 0.2 0.3\nTr 1.000000\n";
    let (meshes, warnings) = load_with(
        dir.path(),
        &obj_using("m.mtl", &["material_0", "material_1"]),
        mtl,
    );
    let meshes = meshes.unwrap();
    assert_eq!(meshes[0].material.base_color, [0.6, 0.5, 0.4, 1.0]);
    assert_eq!(meshes[1].material.base_color, [0.1, 0.2, 0.3, 1.0]);
    for m in &meshes {
        assert_eq!(m.material.alpha_mode, AlphaMode::Opaque, "{}", m.name);
        assert!(!m.is_transparent());
    }
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    for (w, name) in warnings.iter().zip(["material_0", "material_1"]) {
        assert!(
            w.contains(&format!("material '{name}'"))
                && w.contains("Tr 1 without d is read as opacity 1")
                && w.contains("every material of the model would be invisible"),
            "{w}"
        );
    }
}

#[test]
fn mixed_tr_keeps_the_standard_meaning() {
    let dir = tempfile::tempdir().unwrap();
    // Only one material has Tr 1: Tr is transparency, so it is invisible and the other is 75 %.
    let mtl = "newmtl ghost\nKd 1 1 1\nTr 1.000000\nnewmtl glass\nKd 1 0 0\nTr 0.25\n";
    let (meshes, warnings) = load_with(dir.path(), &obj_using("m.mtl", &["ghost", "glass"]), mtl);
    let meshes = meshes.unwrap();
    assert_eq!(meshes[0].material.base_color[3], 0.0);
    assert_eq!(meshes[1].material.base_color[3], 0.75);
    assert!(meshes.iter().all(Mesh::is_transparent));
    assert!(warnings.is_empty(), "{warnings:?}");
    // A `d` on the other material also keeps the standard meaning.
    let mtl = "newmtl ghost\nTr 1\nnewmtl solid\nd 1\n";
    let (meshes, warnings) = load_with(dir.path(), &obj_using("m.mtl", &["ghost", "solid"]), mtl);
    let meshes = meshes.unwrap();
    assert_eq!(meshes[0].material.base_color[3], 0.0);
    assert_eq!(meshes[1].material.alpha_mode, AlphaMode::Opaque);
    assert!(warnings.is_empty(), "{warnings:?}");
}

#[test]
fn map_kd_is_the_base_colour_texture_read_relative_to_the_mtl() {
    let dir = tempfile::tempdir().unwrap();
    let texels = [
        [255, 0, 0, 255],
        [0, 255, 0, 255],
        [0, 0, 255, 255],
        [10, 20, 30, 255],
    ];
    // The MTL is in a sub-folder; the texture is relative to it, not to the OBJ.
    write(
        dir.path(),
        "mat/tex/wood grain.png",
        &png(2, 2, png::ColorType::Rgb, &texels),
    );
    write(
        dir.path(),
        "mat/m.mtl",
        b"newmtl wood\nKd 1 0.5 1\nmap_Kd tex/wood grain.png\n",
    );
    let path = write(
        dir.path(),
        "m.obj",
        obj_using("mat/m.mtl", &["wood"]).as_bytes(),
    );
    let (meshes, warnings) = collect_warnings(|| load(&path, &mut Budget::default()));
    let meshes = meshes.unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let m = &meshes[0].material;
    assert_eq!(m.base_color, [1.0, 0.5, 1.0, 1.0]);
    assert_eq!(m.alpha_mode, AlphaMode::Opaque);
    let tex = m.base_color_texture.as_ref().unwrap();
    assert_eq!((tex.width, tex.height), (2, 2));
    assert_eq!(tex.rgba8, texels.concat());
    // v is flipped: the vertex with vt (0, 1) samples the top row.
    assert_eq!(meshes[0].uvs, vec![[0.0, 1.0], [1.0, 1.0], [0.0, 0.0]]);
}

#[test]
fn map_kd_reads_jpeg_too() {
    let dir = tempfile::tempdir().unwrap();
    let mut jpeg = Vec::new();
    let rgb: Vec<u8> = [200u8, 100, 50].repeat(64);
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 100)
        .encode(&rgb, 8, 8, image::ExtendedColorType::Rgb8)
        .unwrap();
    write(dir.path(), "t.jpg", &jpeg);
    let (meshes, warnings) = load_with(
        dir.path(),
        &obj_using("m.mtl", &["j"]),
        "newmtl j\nmap_Kd t.jpg\n",
    );
    assert!(warnings.is_empty(), "{warnings:?}");
    let tex = meshes.unwrap()[0]
        .material
        .base_color_texture
        .clone()
        .unwrap();
    assert_eq!((tex.width, tex.height), (8, 8));
    for t in tex.rgba8.chunks(4) {
        for (got, want) in t.iter().zip([200u8, 100, 50, 255]) {
            assert!(got.abs_diff(want) <= 3, "{t:?}");
        }
    }
}

#[test]
fn map_d_cuts_out_a_binary_mask_and_blends_a_graded_one() {
    let dir = tempfile::tempdir().unwrap();
    let colour = [[255, 0, 0, 255], [0, 255, 0, 255]];
    write(
        dir.path(),
        "c.png",
        &png(2, 1, png::ColorType::Rgb, &colour),
    );
    // Luminance masks (grey PNGs): 0/255 is a cut-out, 0/128 graded.
    let black_white = [[0, 0, 0, 255], [255, 255, 255, 255]];
    write(
        dir.path(),
        "cut.png",
        &png(2, 1, png::ColorType::Grayscale, &black_white),
    );
    let graded = [[0, 0, 0, 255], [128, 128, 128, 255]];
    write(
        dir.path(),
        "soft.png",
        &png(2, 1, png::ColorType::Grayscale, &graded),
    );
    // An alpha-channel mask on a 1×1 map: resampled over the 2×1 colour texture.
    write(
        dir.path(),
        "a.png",
        &png(1, 1, png::ColorType::Rgba, &[[9, 9, 9, 100]]),
    );
    let mtl = "newmtl cut\nmap_Kd c.png\nmap_d cut.png\n\
               newmtl soft\nmap_Kd c.png\nmap_d soft.png\n\
               newmtl alpha\nmap_Kd c.png\nmap_d -clamp on a.png\n\
               newmtl only\nKd 0 0 1\nmap_d cut.png\n";
    let (meshes, warnings) = load_with(
        dir.path(),
        &obj_using("m.mtl", &["cut", "soft", "alpha", "only"]),
        mtl,
    );
    let meshes = meshes.unwrap();
    let texels = |i: usize| meshes[i].material.base_color_texture.clone().unwrap().rgba8;
    assert_eq!(
        meshes[0].material.alpha_mode,
        AlphaMode::Mask { cutoff: 0.5 }
    );
    assert_eq!(texels(0), vec![255, 0, 0, 0, 0, 255, 0, 255]);
    assert_eq!(meshes[1].material.alpha_mode, AlphaMode::Blend);
    assert_eq!(texels(1), vec![255, 0, 0, 0, 0, 255, 0, 128]);
    assert_eq!(meshes[2].material.alpha_mode, AlphaMode::Blend);
    assert_eq!(texels(2), vec![255, 0, 0, 100, 0, 255, 0, 100]);
    // Without map_Kd the colour is Kd and the texture is white with the map as alpha.
    assert_eq!(meshes[3].material.base_color, [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(texels(3), vec![255, 255, 255, 0, 255, 255, 255, 255]);
    // The ignored option is named.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("material 'alpha'")
            && warnings[0].contains("map_d 'a.png'")
            && warnings[0].contains("-clamp on"),
        "{warnings:?}"
    );
}

#[test]
fn a_texture_that_cannot_be_used_warns_and_falls_back() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "junk.png", b"not a png at all");
    let mtl = "newmtl gone\nKd 0.3 0.6 0.9\nmap_Kd missing.png\n\
               newmtl junk\nd 0.5\nmap_d junk.png\n";
    let (meshes, warnings) = load_with(dir.path(), &obj_using("m.mtl", &["gone", "junk"]), mtl);
    let meshes = meshes.unwrap();
    assert_eq!(meshes[0].material.base_color, [0.3, 0.6, 0.9, 1.0]);
    assert!(meshes[0].material.base_color_texture.is_none());
    assert_eq!(meshes[1].material.base_color[3], 0.5);
    assert_eq!(meshes[1].material.alpha_mode, AlphaMode::Blend);
    assert!(meshes[1].material.base_color_texture.is_none());
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].contains("material 'gone': map_Kd texture 'missing.png' cannot be used")
            && warnings[0].contains("drawn with Kd only"),
        "{warnings:?}"
    );
    assert!(
        warnings[1].contains("material 'junk': map_d texture 'junk.png' cannot be used")
            && warnings[1].contains("drawn with the opacity of d or Tr only"),
        "{warnings:?}"
    );
    // From memory there is no folder: the same fallback, saying why.
    let obj = obj_using("m.mtl", &["gone"]);
    let (meshes, warnings) =
        collect_warnings(|| crate::scene::load_obj_bytes(obj.as_bytes(), Some(mtl.as_bytes())));
    assert!(meshes.unwrap()[0].material.base_color_texture.is_none());
    assert!(
        warnings[0].contains("map_Kd texture 'missing.png'")
            && warnings[0].contains("no folder to read textures from"),
        "{warnings:?}"
    );
}

#[test]
fn tf_and_glass_illum_are_multiply_filters() {
    let dir = tempfile::tempdir().unwrap();
    let mtl = "newmtl tinted\nKd 0.9 0.9 0.9\nTf 0.2 0.6 1.0\n\
               newmtl glass\nKd 0.5 0.7 0.9\nd 0.8\nillum 4\n\
               newmtl white\nKd 0.3 0.3 0.3\nTf 1 1 1\nillum 7\n\
               newmtl plain\nKd 0.3 0.3 0.3\nTf 1 1 1\nillum 2\n";
    let (meshes, warnings) = load_with(
        dir.path(),
        &obj_using("m.mtl", &["tinted", "glass", "white", "plain"]),
        mtl,
    );
    let meshes = meshes.unwrap();
    let expect = [
        ("tinted", [0.2, 0.6, 1.0, 1.0]),
        ("glass", [0.5, 0.7, 0.9, 0.8]),
        ("white", [0.3, 0.3, 0.3, 1.0]),
    ];
    for (m, (name, colour)) in meshes.iter().zip(expect) {
        assert_eq!(m.name, name);
        assert_eq!(m.material.blend, BlendMode::Multiply, "{name}");
        assert_eq!(m.material.alpha_mode, AlphaMode::Blend, "{name}");
        assert_eq!(m.material.base_color, colour, "{name}");
    }
    // A full-strength filter passes Tf of the light behind it, and adds none.
    let behind = [0.5, 0.5, 0.5];
    let seen = BlendMode::Multiply.blend(meshes[0].material.base_color, behind);
    assert_eq!(seen, [0.1, 0.3, 0.5]);
    // A white Tf under illum 2 is the ordinary opaque material.
    assert_eq!(meshes[3].material.blend, BlendMode::Over);
    assert_eq!(meshes[3].material.alpha_mode, AlphaMode::Opaque);
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    assert!(warnings[0].contains("material 'tinted': Tf (transmitting glass) is drawn as a multiply filter of colour [0.2, 0.6, 1.0] (Tf)"), "{warnings:?}");
    assert!(
        warnings[1].contains("material 'glass': illum 4")
            && warnings[1].contains("(Kd) and strength 0.8"),
        "{warnings:?}"
    );
    assert!(
        warnings[2].contains("material 'white': illum 7"),
        "{warnings:?}"
    );
}

#[test]
fn statements_lamina_does_not_draw_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let mtl = "newmtl m\nKe 1 0.5 0\nmap_Ks s.png\nmap_Bump -bm 2 n.png\nrefl -type sphere r.png\nillum 3\n";
    let (meshes, warnings) = load_with(dir.path(), &obj_using("m.mtl", &["m"]), mtl);
    // Ke is drawn: the emitted colour.
    assert_eq!(meshes.unwrap()[0].material.emissive, [1.0, 0.5, 0.0]);
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(
        warnings[0].contains("illum 3 asks for reflections"),
        "{warnings:?}"
    );
    assert!(
        warnings[1].contains("material 'm': map_Ks, bump, refl are not supported; ignored"),
        "{warnings:?}"
    );
}

#[test]
fn vertex_colours_are_read_as_srgb() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v 0 0 0 1 0.5 0\nv 1 0 0 1 0.5 0\nv 0 1 0 0 0 1\nf 1 2 3\n";
    std::fs::write(dir.path().join("c.obj"), obj).unwrap();
    let (meshes, warnings) =
        crate::scene::collect_warnings(|| crate::scene::load(&dir.path().join("c.obj")));
    let meshes = meshes.unwrap().meshes;
    assert!(warnings.is_empty(), "{warnings:?}");
    // sRGB 0.5 is linear 0.2140 (the sRGB curve), 0 and 1 are themselves.
    let half = crate::color::srgb_to_linear(0.5);
    assert!((half - 0.2140).abs() < 1e-3);
    let colors = &meshes[0].colors;
    assert_eq!(colors.len(), meshes[0].positions.len());
    assert!(colors.contains(&[1.0, half, 0.0, 1.0]), "{colors:?}");
    assert!(colors.contains(&[0.0, 0.0, 1.0, 1.0]), "{colors:?}");
}
