use super::*;
use crate::scene::AlphaMode;
use std::fs;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// The example from the format's documentation, with `builtin = "teapot"` for the mesh.
const EXAMPLE: &str = r#"
[camera]
eye = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]          # optional, default +Y
fov_y_degrees = 45.0          # optional, default 45
near = 0.1                    # optional
far = 100.0                   # optional
background = [0.1, 0.1, 0.12] # optional, linear RGB

[[mesh]]
builtin = "teapot"
translate = [0.0, 0.0, 0.0]   # optional
scale = 1.0                   # optional: a number, or [x, y, z]
rotate_y_degrees = 0.0        # optional
color = [0.8, 0.2, 0.2]       # optional override of the base colour, linear RGB
alpha = 0.5                   # optional override
unlit = false                 # optional
blend = "over"                # optional: "over", "additive" or "multiply"

[[light]]
kind = "directional"          # "directional", "point" or "spot"
direction = [-0.3, -1.0, -0.2]  # directional and spot
color = [1.0, 1.0, 1.0]
intensity = 3.0
"#;

#[test]
fn the_documented_example_parses() {
    let dir = tempfile::tempdir().unwrap();
    let scene = load(&write(dir.path(), "scene.toml", EXAMPLE)).unwrap();
    scene.validate().unwrap();
    assert_eq!(
        scene.camera,
        Camera {
            eye: [0.0, 1.0, 5.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0,
        }
    );
    assert_eq!(scene.background, [0.1, 0.1, 0.12]);
    assert_eq!(scene.meshes.len(), 1);
    let teapot = &scene.meshes[0];
    assert_eq!(teapot.material.base_color, [0.8, 0.2, 0.2, 0.5]);
    assert_eq!(teapot.material.alpha_mode, AlphaMode::Blend);
    assert!(!teapot.material.unlit);
    assert_eq!(teapot.material.blend, BlendMode::Over);
    // The identity placement leaves the built-in teapot as it is.
    let reference =
        procedural::teapot(procedural::TEAPOT_DEFAULT_SUBDIVISIONS, Material::default());
    assert_eq!(teapot.positions, reference.positions);
    assert_eq!(
        scene.lights,
        vec![Light::Directional {
            direction: [-0.3, -1.0, -0.2],
            color: [1.0, 1.0, 1.0],
            intensity: 3.0
        }]
    );
}

#[test]
fn path_meshes_placement_overrides_and_all_light_kinds() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("models")).unwrap();
    write(d, "models/tri.mtl", "newmtl m\nKd 0.1 0.2 0.3\n");
    write(
        d,
        "models/tri.obj",
        "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\no a\nusemtl m\nf 1 2 3\no b\nusemtl m\nf 1 3 2\n",
    );
    let toml = r#"
[[mesh]]
path = "models/tri.obj"
translate = [10.0, 0.0, 0.0]
scale = [1, 2, 3]
rotate_y_degrees = 90.0
alpha = 0.25
unlit = true

[[mesh]]
builtin = "quad"
color = [0.0, 1.0, 0.0]

[[light]]
kind = "point"
position = [0.0, 5.0, 0.0]

[[light]]
kind = "spot"
position = [1.0, 2.0, 3.0]
direction = [0.0, -1.0, 0.0]
color = [1.0, 0.5, 0.25]
intensity = 7.5
cone_degrees = 20.0
"#;
    let scene = load(&write(d, "s.toml", toml)).unwrap();
    // The OBJ gives two meshes; the overrides apply to both.
    assert_eq!(scene.meshes.len(), 3);
    for m in &scene.meshes[..2] {
        assert_eq!(m.material.base_color, [0.1, 0.2, 0.3, 0.25]);
        assert_eq!(m.material.alpha_mode, AlphaMode::Blend);
        assert!(m.material.unlit);
        // (0, 0, 0) moved by +10 x; (1, 0, 0) scaled to (1, 0, 0), turned 90° about +Y to
        // (0, 0, −1), moved; (0, 1, 0) scaled by 2 on y, moved.
        for expected in [[10.0, 0.0, 0.0], [10.0, 0.0, -1.0], [10.0, 2.0, 0.0]] {
            let near =
                |p: &[f32; 3]| (glam::Vec3::from(*p) - glam::Vec3::from(expected)).length() < 1e-5;
            assert!(
                m.positions.iter().any(near),
                "{expected:?} not in {:?}",
                m.positions
            );
        }
        assert_eq!(m.positions.len(), 3);
    }
    // Colour override keeps the (default, opaque) alpha.
    let quad = &scene.meshes[2];
    assert_eq!(quad.material.base_color, [0.0, 1.0, 0.0, 1.0]);
    assert_eq!(quad.material.alpha_mode, AlphaMode::Opaque);
    assert_eq!(
        scene.lights,
        vec![
            Light::Point {
                position: [0.0, 5.0, 0.0],
                color: [1.0; 3],
                intensity: 1.0
            },
            Light::Spot {
                position: [1.0, 2.0, 3.0],
                direction: [0.0, -1.0, 0.0],
                color: [1.0, 0.5, 0.25],
                intensity: 7.5,
                cone_degrees: 20.0
            }
        ]
    );
    // No [camera]: framed on the meshes, default background.
    let (min, max) = scene.bounds().unwrap();
    assert_eq!(scene.camera, Camera::framing(min, max));
    assert_eq!(scene.background, DEFAULT_BACKGROUND);
}

#[test]
fn defaults_apply() {
    let dir = tempfile::tempdir().unwrap();
    let toml = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n\n[[mesh]]\nbuiltin = \"sphere\"\n";
    let scene = load(&write(dir.path(), "s.toml", toml)).unwrap();
    assert_eq!(scene.camera.up, [0.0, 1.0, 0.0]);
    assert_eq!(scene.camera.fov_y_degrees, 45.0);
    assert_eq!((scene.camera.near, scene.camera.far), (0.1, 100.0));
    assert_eq!(scene.background, DEFAULT_BACKGROUND);
    assert_eq!(scene.lights, vec![default_light()]);
    let m = &scene.meshes[0];
    assert_eq!(m.material, Material::default());
    assert!(m
        .positions
        .iter()
        .all(|p| (glam::Vec3::from(*p).length() - 1.0).abs() < 1e-5));

    // A [camera] with only a background frames the meshes; a spot light defaults to 30°.
    let toml = "[camera]\nbackground = [0, 0, 0]\n[[mesh]]\nbuiltin = \"cube\"\nalpha = 1.0\n\
                [[light]]\nkind = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\n";
    let scene = load(&write(dir.path(), "t.toml", toml)).unwrap();
    assert_eq!(scene.background, [0.0; 3]);
    assert_eq!(scene.camera, Camera::framing([-0.5; 3], [0.5; 3]));
    assert!(matches!(scene.lights[0], Light::Spot { cone_degrees, .. } if cone_degrees == 30.0));
    assert_eq!(scene.meshes[0].material.alpha_mode, AlphaMode::Opaque);
}

/// Loads `text` as a scene file and returns the error message.
fn error(dir: &Path, name: &str, text: &str) -> String {
    match load(&write(dir, name, text)) {
        Ok(_) => panic!("{name}: expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_scene_files_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mesh = "[[mesh]]\nbuiltin = \"teapot\"\n";
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("syntax.toml", "[camera\neye = [0, 0, 1]\n".into(), &["syntax.toml", "line 1"]),
        ("unknown.toml", format!("{mesh}colour = [1, 0, 0]\n"), &["unknown field `colour`", "line 3"]),
        ("unknowntop.toml", format!("{mesh}[lights]\n"), &["unknown field `lights`"]),
        ("type.toml", "[[mesh]]\nbuiltin = 3\n".into(), &["builtin", "line 2"]),
        ("both.toml", "[[mesh]]\nbuiltin = \"quad\"\npath = \"a.obj\"\n".into(), &["[[mesh]] 1", "not both"]),
        ("neither.toml", format!("{mesh}[[mesh]]\nalpha = 0.5\n"), &["[[mesh]] 2", "builtin"]),
        ("nomesh.toml", "[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\n".into(), &["no [[mesh]]"]),
        ("builtin.toml", "[[mesh]]\nbuiltin = \"dragon\"\n".into(), &["dragon", "teapot, sphere"]),
        ("ext.toml", "[[mesh]]\npath = \"other.toml\"\n".into(), &[".obj, .gltf or .glb"]),
        ("missing.toml", "[[mesh]]\npath = \"nowhere.obj\"\n".into(), &["nowhere.obj"]),
        ("scale0.toml", format!("{mesh}scale = [1, 0, 1]\n"), &["scale", "non-zero"]),
        ("scalebad.toml", format!("{mesh}scale = \"big\"\n"), &["a number or an array"]),
        ("alpha.toml", format!("{mesh}alpha = 1.5\n"), &["alpha 1.5"]),
        ("nan.toml", format!("{mesh}translate = [nan, 0, 0]\n"), &["translate"]),
        ("inf.toml", format!("{mesh}rotate_y_degrees = inf\n"), &["rotate_y_degrees"]),
        ("kind.toml", format!("{mesh}[[light]]\nkind = \"area\"\n"), &["area", "directional"]),
        ("nopos.toml", format!("{mesh}[[light]]\nkind = \"directional\"\ndirection = [0, -1, 0]\n[[light]]\nkind = \"point\"\n"), &["[[light]] 2", "position is required"]),
        ("nodir.toml", format!("{mesh}[[light]]\nkind = \"spot\"\nposition = [0, 1, 0]\n"), &["[[light]] 1", "direction is required"]),
        ("zerodir.toml", format!("{mesh}[[light]]\nkind = \"directional\"\ndirection = [0, 0, 0]\n"), &["zero vector"]),
        ("extra.toml", format!("{mesh}[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\ncone_degrees = 10\n"), &["cone_degrees does not apply"]),
        ("cone.toml", format!("{mesh}[[light]]\nkind = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncone_degrees = 95\n"), &["cone_degrees 95"]),
        ("intensity.toml", format!("{mesh}[[light]]\nkind = \"point\"\nposition = [0, 1, 0]\nintensity = -1\n"), &["intensity -1"]),
        ("halfcam.toml", format!("[camera]\neye = [0, 0, 1]\n{mesh}"), &["[camera]", "both eye and target"]),
        ("samecam.toml", format!("[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 1]\n{mesh}"), &["[camera]", "same point"]),
        ("fov.toml", format!("[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\nfov_y_degrees = 180\n{mesh}"), &["fov_y_degrees"]),
        ("nearfar.toml", format!("[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\nnear = 5\nfar = 1\n{mesh}"), &["near"]),
        ("bg.toml", format!("[camera]\nbackground = [0, -1, 0]\n{mesh}"), &["background"]),
        ("camkey.toml", format!("[camera]\nposition = [0, 0, 1]\n{mesh}"), &["unknown field `position`"]),
        ("binary.toml", "\u{0}\u{1}garbage = = =".into(), &["binary.toml"]),
    ];
    for (name, text, expected) in cases {
        let e = error(d, name, &text);
        for want in expected {
            assert!(e.contains(want), "{name}: '{want}' not in: {e}");
        }
        assert!(
            e.contains(name) || e.contains(".obj"),
            "{name}: the message names the file: {e}"
        );
    }
    let e = load(&d.join("absent.toml")).unwrap_err().to_string();
    assert!(e.contains("absent.toml"), "{e}");
    fs::write(
        d.join("latin1.toml"),
        [b'a', b' ', b'=', b' ', b'"', 0xe9, b'"'],
    )
    .unwrap();
    assert!(load(&d.join("latin1.toml")).is_err());
}

#[test]
fn a_gltf_path_mesh_loads_through_the_gltf_loader() {
    let dir = tempfile::tempdir().unwrap();
    // A glTF with one triangle in a data: URI (positions only; no indices, no normals).
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    // Base64 (36 bytes: whole 3-byte groups, so no padding).
    let b64 = {
        const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut s = String::new();
        for c in bin.chunks(3) {
            let n = (u32::from(c[0]) << 16) | (u32::from(c[1]) << 8) | u32::from(c[2]);
            for k in 0..4 {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            }
        }
        s
    };
    let gltf = format!(
        r#"{{"asset": {{"version": "2.0"}}, "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
  "buffers": [{{"byteLength": 36, "uri": "data:application/octet-stream;base64,{b64}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}}]}}"#
    );
    write(dir.path(), "tri.gltf", &gltf);
    let scene = load(&write(
        dir.path(),
        "s.toml",
        "[[mesh]]\npath = \"tri.gltf\"\nscale = 2\nalpha = 0.5\n",
    ))
    .unwrap();
    assert_eq!(scene.meshes.len(), 1);
    let m = &scene.meshes[0];
    assert_eq!(
        m.positions,
        vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
    );
    assert_eq!(m.material.base_color, [1.0, 1.0, 1.0, 0.5]);
    assert!(m.is_transparent());
}

#[test]
fn scene_load_dispatches_on_extension() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), "scene.toml", EXAMPLE);
    let scene = crate::scene::load(&path).unwrap();
    assert_eq!(scene.meshes.len(), 1);
    let obj = write(dir.path(), "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let framed = crate::scene::load(&obj).unwrap();
    assert_eq!(framed.lights, vec![default_light()]);
    let spec = obj.to_string_lossy().into_owned();
    assert_eq!(crate::scene::resolve(&spec).unwrap().meshes.len(), 1);
    assert!(matches!(
        crate::scene::load(&dir.path().join("x.ply")),
        Err(Error::UnsupportedFormat { .. })
    ));
    assert!(matches!(
        crate::scene::resolve("teapots"),
        Err(Error::UnknownScene { .. })
    ));
}

#[test]
fn text_parses_the_same_as_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let from_file = load(&write(dir.path(), "scene.toml", EXAMPLE)).unwrap();
    let from_text = crate::scene::parse_scene_toml(EXAMPLE, dir.path()).unwrap();
    assert_eq!(from_file.meshes, from_text.meshes);
    assert_eq!(from_file.lights, from_text.lights);
    assert_eq!(from_file.background, from_text.background);
    // Errors from text name no file.
    let e = crate::scene::parse_scene_toml("[[mesh\n", dir.path())
        .unwrap_err()
        .to_string();
    assert!(e.contains("<in-memory scene TOML>"), "{e}");
}

#[test]
fn repeated_meshes_are_held_to_one_budget_for_the_scene() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(
        dir.path(),
        "tri.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    assert!(obj.exists());
    let text = "[[mesh]]\nbuiltin = \"cube\"\n[[mesh]]\npath = \"tri.obj\"\n";
    let file: SceneFile = toml::from_str(text).unwrap();
    // Room for the cube (24 vertices) but not for the triangle after it.
    let mut budget = Budget::default();
    budget
        .charge_geometry(crate::scene::MAX_VERTICES - 26, 0)
        .unwrap();
    let e = build(file, dir.path(), &mut budget)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("tri.obj") && e.contains("more than 16777216 vertices"),
        "{e}"
    );
    // A built-in mesh is charged too.
    let file: SceneFile = toml::from_str(text).unwrap();
    let mut budget = Budget::default();
    budget
        .charge_geometry(crate::scene::MAX_VERTICES - 1, 0)
        .unwrap();
    let e = build(file, dir.path(), &mut budget)
        .unwrap_err()
        .to_string();
    assert!(e.contains("[[mesh]] 1") && e.contains("vertices"), "{e}");
}

#[test]
fn blend_modes_load_and_default_to_over() {
    let text = r#"
[[mesh]]
builtin = "sphere"
alpha = 0.5
blend = "additive"

[[mesh]]
builtin = "sphere"
alpha = 0.5
blend = "multiply"

[[mesh]]
builtin = "sphere"
alpha = 0.5
blend = "over"

[[mesh]]
builtin = "sphere"
alpha = 0.5
"#;
    let scene = parse(text, Path::new("."), None).unwrap();
    let modes: Vec<BlendMode> = scene.meshes.iter().map(|m| m.material.blend).collect();
    assert_eq!(
        modes,
        [
            BlendMode::Additive,
            BlendMode::Multiply,
            BlendMode::Over,
            BlendMode::Over
        ]
    );
}

#[test]
fn an_unknown_blend_mode_is_a_clear_error() {
    let text = "[[mesh]]\nbuiltin = \"sphere\"\nalpha = 0.5\nblend = \"screen\"\n";
    let message = parse(text, Path::new("."), None).unwrap_err().to_string();
    for needle in ["screen", "blend", "over", "additive", "multiply", "line 4"] {
        assert!(
            message.contains(needle),
            "{needle:?} missing from: {message}"
        );
    }
    let not_a_string = "[[mesh]]\nbuiltin = \"sphere\"\nblend = 2\n";
    let message = parse(not_a_string, Path::new("."), None)
        .unwrap_err()
        .to_string();
    assert!(message.contains("blend"), "{message}");
}

#[test]
fn a_gi_table_sets_the_scene_settings() {
    let mesh = "[[mesh]]\nbuiltin = \"cube\"\n";
    let base = Path::new(".");
    // No table: no settings.
    assert_eq!(parse(mesh, base, None).unwrap().gi, None);
    // An empty table: the defaults, mode shadowed.
    let scene = parse(&format!("{mesh}[gi]\n"), base, None).unwrap();
    assert_eq!(
        scene.gi,
        Some(GiSettings {
            mode: GiMode::Shadowed,
            ..GiSettings::default()
        })
    );
    // Every key, in both spellings.
    let text = format!(
        "{mesh}[gi]\nmode = \"indirect\"\nrsm_size = 64\nkernel = 32\ndither = 2\nrays = 4\n\
         grid = 16\ngather = \"local\"\ngather-divisor = 1\nshadow_divisor = 4\ndistance-guard = 0.25\n\
         blocker-budget = 4000\ntransparent-light = false\nshadow-filter = 5\nshared-rays = false\nimportance_rays = false\nshadow-roulette = 2.0\n"
    );
    let gi = parse(&text, base, None).unwrap().gi.unwrap();
    assert_eq!(
        gi,
        GiSettings {
            mode: GiMode::Indirect,
            gather: GatherMode::Local,
            rsm_size: 64,
            kernel: 32,
            dither: 2,
            rays: 4,
            shared_rays: false,
            importance_rays: false,
            shadow_roulette: 2.0,
            grid: 16,
            gather_divisor: Divisor::Fixed(1),
            shadow_divisor: Divisor::Fixed(4),
            distance_guard: 0.25,
            blocker_budget: 4000,
            transparent_light: false,
            shadow_filter: 5,
        }
    );
    // A divisor may be auto.
    let text = format!("{mesh}[gi]\ngather_divisor = \"auto\"\nshadow-divisor = 3\n");
    let gi = parse(&text, base, None).unwrap().gi.unwrap();
    assert_eq!(
        (gi.gather_divisor, gi.shadow_divisor),
        (Divisor::Auto, Divisor::Fixed(3))
    );
}

#[test]
fn bad_gi_tables_are_clear_errors() {
    let mesh = "[[mesh]]\nbuiltin = \"cube\"\n";
    let base = Path::new(".");
    let cases: &[(&str, &[&str])] = &[
        ("mode = \"on\"", &["[gi]", "unknown GI mode `on`"]),
        ("kernel = 9999", &["[gi]", "kernel = 9999", "out of range"]),
        ("rsm_size = 0", &["[gi]", "rsm-size = 0"]),
        ("distance_guard = -1.0", &["[gi]", "distance-guard"]),
        ("rays = -3", &["rays"]),
        (
            "gather_divisor = 0",
            &["[gi]", "gather-divisor = 0", "or auto"],
        ),
        ("shadow_divisor = \"half\"", &["[gi]", "`half`", "auto"]),
        (
            "blocker_budget = 0",
            &["[gi]", "blocker-budget = 0", "out of range"],
        ),
        (
            "blocker-budget = 60000000",
            &["[gi]", "blocker-budget = 60000000"],
        ),
        (
            "shadow_filter = 0",
            &["[gi]", "shadow-filter = 0", "out of range 1..=9"],
        ),
        ("shadow-filter = 10", &["[gi]", "shadow-filter = 10"]),
        ("bounces = 2", &["unknown field `bounces`"]),
    ];
    for (line, needles) in cases {
        let text = format!("{mesh}[gi]\n{line}\n");
        let message = parse(&text, base, None).unwrap_err().to_string();
        for needle in *needles {
            assert!(message.contains(needle), "{line}: {message}");
        }
    }
}
