use super::*;
use crate::scene::obj_loader::check::ObjSize;
use crate::scene::AlphaMode;
use std::fs;
use std::path::PathBuf;

fn load(path: &Path) -> Result<Vec<Mesh>> {
    super::load(path, &mut Budget::default())
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

fn load_err(path: &Path) -> String {
    match load(path) {
        Ok(m) => panic!("expected an error, got {} meshes", m.len()),
        Err(e) => e.to_string(),
    }
}

const QUAD: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

#[test]
fn materials_kd_d_tr_illum() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "m.mtl",
        "# test\nnewmtl red\nKd 0.9 0.1 0.2\nd 0.25\n\nnewmtl glass\nKd 0.1 0.2 0.3\nTr 0.7\nillum 0\n\
         \nnewmtl solid\nKd 0.5 0.5 0.5\nillum 2\nNs 10\n",
    );
    let obj = format!(
        "mtllib m.mtl\n{QUAD}vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         o a\nusemtl red\nf 1/1 2/2 3/3 4/4\n\
         o b\nusemtl glass\nf 1 2 3\n\
         o c\nusemtl solid\nf 1 3 4\n"
    );
    let path = write(dir.path(), "m.obj", &obj);
    let meshes = load(&path).unwrap();
    assert_eq!(meshes.len(), 3);
    let [a, b, c] = [&meshes[0], &meshes[1], &meshes[2]];
    assert_eq!(a.name, "a");
    assert_eq!(a.material.base_color, [0.9, 0.1, 0.2, 0.25]);
    assert_eq!(a.material.alpha_mode, AlphaMode::Blend);
    assert!(!a.material.unlit);
    // The quad was triangulated into 2 triangles; UV v flipped.
    assert_eq!(a.indices.len(), 6);
    assert!(a.uvs.contains(&[1.0, 0.0]) && a.uvs.contains(&[0.0, 1.0]));
    // Tr 0.7 → opacity 0.3; illum 0 → unlit.
    assert_eq!(&b.material.base_color[..3], &[0.1, 0.2, 0.3]);
    assert!((b.material.base_color[3] - 0.3).abs() < 1e-6);
    assert!(b.is_transparent() && b.material.unlit);
    assert_eq!(b.uvs, vec![[0.0, 0.0]; b.positions.len()]);
    // Opaque, lit, normals computed: the triangle lies in z = 0 and is CCW from +Z.
    assert_eq!(c.material.base_color, [0.5, 0.5, 0.5, 1.0]);
    assert_eq!(c.material.alpha_mode, AlphaMode::Opaque);
    assert!(!c.material.unlit);
    assert!(c.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
}

#[test]
fn without_mtllib_gets_the_default_material_and_keeps_normals() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(
        dir.path(),
        "n.obj",
        &format!("{QUAD}vn 0 0 2\nf 1//1 2//1 3//1\n"),
    );
    let meshes = load(&path).unwrap();
    assert_eq!(meshes.len(), 1);
    assert_eq!(meshes[0].material, Material::default());
    assert_eq!(meshes[0].normals, vec![[0.0, 0.0, 1.0]; 3]);
    assert_eq!(
        meshes[0].positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
    );
}

#[test]
fn d_wins_over_tr_and_opacity_one_is_opaque() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.mtl", "newmtl x\nKd 1 1 1\nd 1.0\nTr 0.5\n");
    let path = write(
        dir.path(),
        "m.obj",
        &format!("mtllib m.mtl\n{QUAD}usemtl x\nf 1 2 3\n"),
    );
    let m = &load(&path).unwrap()[0];
    assert_eq!(m.material.base_color[3], 1.0);
    assert_eq!(m.material.alpha_mode, AlphaMode::Opaque);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(PathBuf, &str)> = vec![
        (d.join("missing.obj"), "missing.obj"),
        (write(d, "empty.obj", ""), "empty"),
        (write(d, "blank.obj", "\n  \n"), "empty"),
        (write(d, "nofaces.obj", QUAD), "no faces"),
        (
            write(d, "garbage.obj", "v 1 2 banana\nf 1 2 3\n"),
            "parse error",
        ),
        (
            write(d, "badface.obj", &format!("{QUAD}f 1 2 9\n")),
            "parse error",
        ),
        (
            write(d, "nan.obj", "v 0 0 0\nv 1 0 0\nv NaN 1 0\nf 1 2 3\n"),
            "non-finite",
        ),
        (
            write(
                d,
                "nomtl.obj",
                &format!("mtllib absent.mtl\n{QUAD}f 1 2 3\n"),
            ),
            "absent.mtl",
        ),
        (
            write(
                d,
                "undefined.obj",
                &format!("{QUAD}usemtl ghost\nf 1 2 3\n"),
            ),
            "ghost",
        ),
    ];
    fs::write(d.join("binary.obj"), [0xff, 0xfe, 0x00, 0x81]).unwrap();
    for (path, expect) in cases.iter().chain(&[(d.join("binary.obj"), "UTF-8")]) {
        let e = load_err(path);
        assert!(e.contains(expect), "{}: {e}", path.display());
        assert!(
            e.contains(&*path.file_name().unwrap().to_string_lossy()),
            "{e}"
        );
    }
}

#[test]
fn malformed_mtl_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let obj = |mtl: &str| format!("mtllib {mtl}\n{QUAD}usemtl x\nf 1 2 3\n");
    let cases = [
        (
            "junk.mtl",
            "this is not a material file\n\u{1}\u{2} 3\n",
            "no newmtl",
        ),
        ("badkd.mtl", "newmtl x\nKd red green blue\n", "badkd.mtl"),
        ("badtr.mtl", "newmtl x\nTr lots\n", "Tr"),
        ("range.mtl", "newmtl x\nd 1.5\n", "outside [0, 1]"),
        (
            "weird.mtl",
            "newmtl x\nKd 1 1 1\n%%% 1\n",
            "not an MTL statement",
        ),
    ];
    for (name, text, expect) in cases {
        write(d, name, text);
        let path = write(d, &format!("{name}.obj"), &obj(name));
        let e = load_err(&path);
        assert!(e.contains(expect), "{name}: {e}");
    }
    fs::write(d.join("bin.mtl"), [b'n', 0xff, 0xfe]).unwrap();
    let path = write(d, "bin.obj", &obj("bin.mtl"));
    assert!(load_err(&path).contains("bin.mtl"));
}

fn bytes_err(obj: &str, mtl: Option<&str>) -> String {
    match load_bytes(
        obj.as_bytes(),
        mtl.map(str::as_bytes),
        &mut Budget::default(),
    ) {
        Ok(m) => panic!("expected an error, got {} meshes", m.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bytes_and_files_load_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let mtl = "newmtl red\nKd 0.9 0.1 0.2\nd 0.25\n";
    write(dir.path(), "m.mtl", mtl);
    let obj = format!("mtllib m.mtl\n{QUAD}vn 0 0 1\nusemtl red\nf 1//1 2//1 3//1 4//1\n");
    let path = write(dir.path(), "m.obj", &obj);
    let from_file = load(&path).unwrap();
    let from_bytes =
        load_bytes(obj.as_bytes(), Some(mtl.as_bytes()), &mut Budget::default()).unwrap();
    assert_eq!(from_file, from_bytes);
    assert_eq!(from_bytes[0].indices.len(), 6);
    // Without the MTL: a clear error naming the library.
    let e = bytes_err(&obj, None);
    assert!(e.contains("<in-memory OBJ>") && e.contains("m.mtl"), "{e}");
    assert!(e.contains("no MTL data"), "{e}");
}

/// Each of these made `tobj` panic (an `unwrap`, or index arithmetic that overflows in debug
/// builds) before `check_obj` and `check_mtl`; the inputs are also in
/// `fuzz/regressions/obj/`.
#[test]
fn indices_tobj_would_overflow_on_are_refused() {
    let cases = [
        // A relative normal index before the first normal: usize::MAX − 1 in tobj.
        (
            format!("{QUAD}vn 0 0 1\nf 1//-3 2//1 3//1\n"),
            "normal index -3 is out of range",
        ),
        (
            format!("{QUAD}vt 0 0\nf 1/-3 2/1 3/1\n"),
            "texture coordinate index -3",
        ),
        (
            format!("{QUAD}vn 0 0 1\nf 1//9223372036854775807 2//1 3//1\n"),
            "normal index 9223372036854775807 is out of range (the file has 1)",
        ),
        (
            format!("{QUAD}f 1 2 4294967295\n"),
            "vertex index 4294967295",
        ),
        (
            format!("{QUAD}f 1 2 -4294967295\n"),
            "before this line there are 4",
        ),
        (format!("{QUAD}f 0 1 2\n"), "OBJ indices start at 1"),
        (
            format!("{QUAD}vt 0 0\nf 1/0 2/1 3/1\n"),
            "texture coordinate index 0",
        ),
        (
            format!("{QUAD}f 1 2 99999999999999999999\n"),
            "is not an index",
        ),
        (format!("{QUAD}f 1 2 3/1/1/1\n"), "more than three indices"),
        (
            format!("{QUAD}l 1 x\n"),
            "line 5: l 'x': 'x' is not an index",
        ),
    ];
    for (obj, expect) in &cases {
        let e = bytes_err(obj, None);
        assert!(e.contains(expect), "{expect}: {e}");
    }
}

#[test]
fn colours_with_fewer_than_three_numbers_are_refused() {
    let obj = format!("mtllib m.mtl\n{QUAD}usemtl x\nf 1 2 3\n");
    for key in ["Ka", "Kd", "Ks", "Ke"] {
        let mtl = format!("newmtl x\n{key} 1 1\n");
        let e = bytes_err(&obj, Some(&mtl));
        assert!(
            e.contains(&format!(
                "line 2: {key} needs three numbers (r g b), found 2"
            )),
            "{e}"
        );
    }
    let e = bytes_err(&obj, Some("newmtl x\nKd\n"));
    assert!(e.contains("found 0"), "{e}");
}

#[test]
fn the_size_of_the_faces_is_known_before_tobj_runs() {
    let size = check_obj(&format!("{QUAD}f 1 2 3 4\nf 1 2 3\nl 1 2\nf 1\n")).unwrap();
    // The quad: 4 corners, 2 triangles; the triangle: 3, 1; lines and points: nothing.
    assert_eq!(
        size,
        ObjSize {
            vertices: 7,
            indices: 9
        }
    );
    // A polygon of n corners is n − 2 triangles, so a long `f` line is linear, not more.
    let corners = (1..=1000)
        .map(|i| format!(" {}", (i % 4) + 1))
        .collect::<String>();
    let size = check_obj(&format!("{QUAD}f{corners}\n")).unwrap();
    assert_eq!(size.indices, 998 * 3);
}

#[test]
fn a_load_that_would_exceed_the_budget_is_refused_before_parsing() {
    let obj = format!("{QUAD}f 1 2 3 4\n");
    let mut budget = Budget::default();
    budget
        .charge_geometry(crate::scene::MAX_VERTICES - 3, 0)
        .unwrap();
    let e = load_bytes(obj.as_bytes(), None, &mut budget)
        .unwrap_err()
        .to_string();
    assert!(e.contains("more than 16777216 vertices"), "{e}");
    let mut budget = Budget::default();
    budget
        .charge_geometry(0, crate::scene::MAX_INDICES - 5)
        .unwrap();
    let e = load_bytes(obj.as_bytes(), None, &mut budget)
        .unwrap_err()
        .to_string();
    assert!(e.contains("indices"), "{e}");
}
