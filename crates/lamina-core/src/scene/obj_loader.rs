//! Wavefront OBJ + MTL loading through `tobj`.
//!
//! One [`Mesh`] per OBJ object/group (per `tobj` model), polygons triangulated, one index per
//! vertex. Material keys read from the MTL file:
//! - `Kd r g b`: the base colour (linear RGB, default 0.8 grey);
//! - `d a`: opacity; `Tr t`: transparency, opacity = 1 − t (`d` wins when both are given);
//! - `illum 0`: unlit (colour shown as is).
//!
//! Opacity below 1 makes the mesh transparent ([`AlphaMode::Blend`](super::AlphaMode::Blend)). Missing normals are
//! computed ([`smooth_normals`]); missing texture coordinates are zeros. OBJ's `v` axis points
//! up, so `v` is flipped to Lamina's top-row-first convention. Textures (`map_Kd`, ...) and
//! vertex colours are ignored.
//!
//! An OBJ that names no `mtllib` gets the default material. One that names an MTL file that is
//! missing or malformed, or uses (`usemtl`) a material no MTL file defines, is an error.
//!
//! # Implementation details
//!
//! `tobj` trusts its input in places: a face index near `isize::MAX`, or a relative one that
//! reaches before the first vertex, overflows its index arithmetic, and a `Kd`/`Ka`/`Ks`/`Ke`
//! line with fewer than three numbers panics. So before `tobj` sees the text, [`check_obj`] and
//! [`check_mtl`] read it once, line by line as `tobj` does, refuse such lines with their line
//! number, and charge the triangles the faces will produce to the load's [`Budget`] (see
//! [`MAX_VERTICES`]), so a short file cannot make `tobj` allocate gigabytes.

use crate::scene::budget::{Budget, MAX_VERTICES};
use crate::scene::mesh::{smooth_normals, Material, Mesh};
use crate::{Error, Result};
use std::borrow::Cow;
use std::cell::RefCell;
use std::io::Cursor;
use std::path::Path;

/// Largest OBJ or MTL file accepted (tobj keeps all of it in memory, several times over).
const MAX_FILE_BYTES: u64 = 1 << 31;

/// How errors name an OBJ loaded from memory.
const IN_MEMORY: &str = "<in-memory OBJ>";

/// A material library's display name and contents, or why it cannot be had.
type MtlSource<'a> = std::result::Result<(String, Cow<'a, [u8]>), String>;

/// Loads every object of an OBJ file (and its MTL files) as world-space meshes.
pub(super) fn load(path: &Path, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let bytes = read_limited(path)?;
    let base = path.parent().map(Path::to_owned).unwrap_or_default();
    let mtl_source = |mtl: &Path| -> MtlSource<'static> {
        let full = base.join(mtl);
        let name = full.display().to_string();
        match read_limited(&full) {
            Ok(bytes) => Ok((name, Cow::Owned(bytes))),
            Err(Error::Load { reason, .. }) => Err(format!("material library {name}: {reason}")),
            Err(other) => Err(other.to_string()),
        }
    };
    parse(&bytes, path, &mtl_source, budget)
}

/// Loads an OBJ held in memory; every `mtllib` statement refers to `mtl`.
pub(super) fn load_bytes(obj: &[u8], mtl: Option<&[u8]>, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let path = Path::new(IN_MEMORY);
    if obj.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Load {
            path: path.to_owned(),
            reason: format!(
                "the OBJ is {} bytes; the limit is {MAX_FILE_BYTES}",
                obj.len()
            ),
        });
    }
    let mtl_source = |name: &Path| -> MtlSource<'_> {
        let name = name.display().to_string();
        match mtl {
            Some(bytes) => Ok((name, Cow::Borrowed(bytes))),
            None => Err(format!(
                "material library {name}: no MTL data was given with the in-memory OBJ"
            )),
        }
    };
    parse(obj, path, &mtl_source, budget)
}

/// Parses OBJ bytes; `mtl_source` supplies the material libraries it names. Errors name `path`.
fn parse<'m>(
    bytes: &[u8],
    path: &Path,
    mtl_source: &dyn Fn(&Path) -> MtlSource<'m>,
    budget: &mut Budget,
) -> Result<Vec<Mesh>> {
    let fail = |reason: String| Error::Load {
        path: path.to_owned(),
        reason,
    };
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(fail("the file is empty".into()));
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "not a text file (invalid UTF-8 at byte {})",
            e.valid_up_to()
        ))
    })?;
    let size = check_obj(text).map_err(|r| fail(format!("OBJ parse error: {r}")))?;
    budget
        .charge_geometry(size.vertices, size.indices)
        .map_err(&fail)?;
    let used_materials = used_material_names(text);

    let mtl_errors: RefCell<Vec<String>> = RefCell::new(Vec::new());
    let mtl_loader = |mtl: &Path| -> tobj::MTLLoadResult {
        match mtl_source(mtl).and_then(|(name, bytes)| load_mtl(&name, &bytes)) {
            Ok(loaded) => loaded,
            Err(reason) => {
                mtl_errors.borrow_mut().push(reason);
                Err(tobj::LoadError::GenericFailure)
            }
        }
    };
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let parsed = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, mtl_loader);
    if let Some(reason) = mtl_errors.borrow().first() {
        return Err(fail(reason.clone()));
    }
    let (models, materials) = parsed.map_err(|e| fail(format!("OBJ parse error: {e}")))?;
    let materials = materials.map_err(|e| fail(format!("material library: {e}")))?;
    if let Some(missing) = used_materials
        .iter()
        .find(|name| !materials.iter().any(|m| &m.name == *name))
    {
        return Err(fail(format!(
            "usemtl '{missing}' names a material that no mtllib defines"
        )));
    }
    if models.iter().all(|m| m.mesh.indices.is_empty()) {
        return Err(fail("the file has no faces".into()));
    }

    let mut meshes = Vec::with_capacity(models.len());
    for (k, model) in models.into_iter().enumerate() {
        if model.mesh.indices.is_empty() {
            continue;
        }
        let material = match model.mesh.material_id {
            Some(id) => match materials.get(id) {
                Some(m) => {
                    convert_material(m).map_err(|r| fail(format!("material '{}': {r}", m.name)))?
                }
                None => {
                    return Err(fail(format!(
                        "object {k} uses material {id}, which does not exist"
                    )))
                }
            },
            None => Material::default(),
        };
        let name = if model.name.is_empty() {
            format!("object {k}")
        } else {
            model.name.clone()
        };
        let mesh = convert_mesh(name, model.mesh, material);
        mesh.validate().map_err(|e| fail(e.to_string()))?;
        meshes.push(mesh);
    }
    Ok(meshes)
}

/// Reads a whole file, refusing absurdly large ones.
fn read_limited(path: &Path) -> Result<Vec<u8>> {
    let fail = |reason: String| Error::Load {
        path: path.to_owned(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(fail("not a regular file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "the file is {} bytes; the limit is {MAX_FILE_BYTES}",
            meta.len()
        )));
    }
    std::fs::read(path).map_err(|e| fail(e.to_string()))
}

/// An upper bound on what `tobj` will build from an OBJ (after triangulation).
#[derive(Debug, PartialEq)]
struct ObjSize {
    /// Face corners: no more distinct vertices than this can come out.
    vertices: usize,
    /// Three per triangle.
    indices: usize,
}

/// Reads the OBJ's lines as `tobj` will (first word of each line), refusing what `tobj` would
/// trip over: face indices that are 0, not integers, or outside the vertices, texture
/// coordinates and normals the file has (absolute ones against the whole file, relative ones
/// against those before the face). Returns the size of what the faces will produce.
fn check_obj(text: &str) -> std::result::Result<ObjSize, String> {
    // Totals of `v`, `vt` and `vn` lines, for absolute indices.
    let mut totals = [0usize; 3];
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => totals[0] += 1,
            Some("vt") => totals[1] += 1,
            Some("vn") => totals[2] += 1,
            _ => {}
        }
    }
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for (kind, total) in KINDS.iter().zip(totals) {
        if total > MAX_VERTICES {
            return Err(format!(
                "the file has {total} {kind} lines; the limit is {MAX_VERTICES}"
            ));
        }
    }
    let mut seen = [0usize; 3];
    let mut size = ObjSize {
        vertices: 0,
        indices: 0,
    };
    for (number, line) in text.lines().enumerate() {
        let number = number + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen[0] += 1,
            Some("vt") => seen[1] += 1,
            Some("vn") => seen[2] += 1,
            Some(keyword @ ("f" | "l")) => {
                let mut corners = 0usize;
                for word in words {
                    corners += 1;
                    if word.split('/').count() > 3 {
                        return Err(format!(
                            "line {number}: {keyword} '{word}' has more than three indices"
                        ));
                    }
                    for (k, part) in word.split('/').enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        let kind = KINDS[k];
                        let index: i64 = part.parse().map_err(|_| {
                            format!("line {number}: {keyword} '{word}': '{part}' is not an index")
                        })?;
                        let fits = match index {
                            0 => {
                                return Err(format!(
                                    "line {number}: {keyword} '{word}': {kind} index 0 \
                                     (OBJ indices start at 1)"
                                ))
                            }
                            i if i > 0 => i.unsigned_abs() <= totals[k] as u64,
                            i => i.unsigned_abs() <= seen[k] as u64,
                        };
                        if !fits {
                            let have = if index > 0 { totals[k] } else { seen[k] };
                            let whose = if index > 0 {
                                "the file has"
                            } else {
                                "before this line there are"
                            };
                            return Err(format!(
                                "line {number}: {keyword} '{word}': {kind} index {index} is out \
                                 of range ({whose} {have})"
                            ));
                        }
                    }
                }
                // tobj triangulates polygons as fans; points and lines are ignored.
                if corners >= 3 {
                    let triangles = corners - 2;
                    size.vertices = size.vertices.saturating_add(corners);
                    size.indices = size.indices.saturating_add(triangles.saturating_mul(3));
                }
            }
            _ => {}
        }
    }
    Ok(size)
}

/// Refuses MTL lines that `tobj` would trip over: a colour (`Ka`, `Kd`, `Ks`, `Ke`) needs three
/// numbers.
fn check_mtl(text: &str) -> std::result::Result<(), String> {
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            let given = words.count();
            if given < 3 {
                return Err(format!(
                    "line {}: {key} needs three numbers (r g b), found {given}",
                    number + 1
                ));
            }
        }
    }
    Ok(())
}

/// The names given to `usemtl` statements, in order of first use.
fn used_material_names(text: &str) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.trim_start();
        if let Some(rest) = line.strip_prefix("usemtl") {
            if rest.starts_with(char::is_whitespace) {
                let name = rest.trim();
                if !name.is_empty() && !names.iter().any(|n| n == name) {
                    names.push(name.to_owned());
                }
            }
        }
    }
    names
}

/// Parses one MTL library (`name` is for messages), with the reason in words on failure (the
/// inner result is always `Ok`).
fn load_mtl(name: &str, bytes: &[u8]) -> std::result::Result<tobj::MTLLoadResult, String> {
    let fail = |reason: String| format!("material library {name}: {reason}");
    let text = std::str::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "not a text file (invalid UTF-8 at byte {})",
            e.valid_up_to()
        ))
    })?;
    check_mtl(text).map_err(fail)?;
    let (materials, map) =
        tobj::load_mtl_buf(&mut Cursor::new(bytes)).map_err(|e| fail(e.to_string()))?;
    if materials.is_empty() {
        return Err(fail("it defines no material (no newmtl)".into()));
    }
    for m in &materials {
        if let Some(key) = m.unknown_param.keys().find(|k| !is_plausible_keyword(k)) {
            return Err(fail(format!(
                "material '{}': '{key}' is not an MTL statement",
                m.name
            )));
        }
    }
    Ok(Ok((materials, map)))
}

/// MTL statements are short ASCII words (`Ka`, `Tr`, `map_Kd`, `Pr`, `refl`, ...).
fn is_plausible_keyword(word: &str) -> bool {
    let mut chars = word.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        && word.len() <= 32
}

/// Turns a tobj material into a Lamina one.
fn convert_material(m: &tobj::Material) -> std::result::Result<Material, String> {
    let kd = m.diffuse.unwrap_or([0.8, 0.8, 0.8]);
    let opacity = match (m.dissolve, m.unknown_param.get("Tr")) {
        (Some(d), _) => d,
        (None, Some(tr)) => {
            let tr: f32 = tr
                .split_whitespace()
                .next()
                .and_then(|t| t.parse().ok())
                .ok_or_else(|| format!("Tr '{tr}' is not a number"))?;
            1.0 - tr
        }
        (None, None) => 1.0,
    };
    if !kd.iter().all(|c| c.is_finite()) {
        return Err(format!("Kd {kd:?} is not finite"));
    }
    if !(0.0..=1.0).contains(&opacity) {
        return Err(format!(
            "opacity {opacity} (from d or Tr) is outside [0, 1]"
        ));
    }
    let mut material = Material::with_alpha(kd, opacity);
    material.unlit = m.illumination_model == Some(0);
    Ok(material)
}

/// Turns a tobj mesh (single-indexed) into a Lamina mesh.
fn convert_mesh(name: String, m: tobj::Mesh, material: Material) -> Mesh {
    let positions: Vec<[f32; 3]> = m
        .positions
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    let count = positions.len();
    let normals = if m.normals.len() == count * 3 {
        m.normals
            .chunks_exact(3)
            .map(|n| {
                glam::Vec3::new(n[0], n[1], n[2])
                    .try_normalize()
                    .unwrap_or(glam::Vec3::Y)
                    .into()
            })
            .collect()
    } else {
        smooth_normals(&positions, &m.indices)
    };
    let uvs = if m.texcoords.len() == count * 2 {
        m.texcoords
            .chunks_exact(2)
            .map(|t| [t[0], 1.0 - t[1]])
            .collect()
    } else {
        vec![[0.0, 0.0]; count]
    };
    Mesh {
        name,
        positions,
        normals,
        uvs,
        indices: m.indices,
        material,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
}
