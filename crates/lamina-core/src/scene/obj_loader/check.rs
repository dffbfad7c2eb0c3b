//! The pass over the OBJ text before `tobj` sees it: refuses what `tobj` would trip over and
//! measures what the faces will produce.

use crate::scene::budget::MAX_VERTICES;

/// An upper bound on what `tobj` will build from an OBJ (after triangulation).
#[derive(Debug, PartialEq)]
pub(super) struct ObjSize {
    /// Face corners: no more distinct vertices than this can come out.
    pub(super) vertices: usize,
    /// Three per triangle.
    pub(super) indices: usize,
}

/// Reads the OBJ's lines as `tobj` will (first word of each line), refusing what `tobj` would
/// trip over: face indices that are 0, not integers, or outside the vertices, texture
/// coordinates and normals the file has (absolute ones against the whole file, relative ones
/// against those before the face). Returns the size of what the faces will produce.
pub(super) fn check_obj(text: &str) -> std::result::Result<ObjSize, String> {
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

/// The names given to `usemtl` statements, in order of first use.
pub(super) fn used_material_names(text: &str) -> Vec<String> {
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
