//! MTL material libraries: checking, parsing through `tobj`, and conversion to Lamina materials.

use crate::scene::mesh::Material;
use std::io::Cursor;

/// Refuses MTL lines that `tobj` would trip over: a colour (`Ka`, `Kd`, `Ks`, `Ke`) needs three
/// numbers.
pub(super) fn check_mtl(text: &str) -> std::result::Result<(), String> {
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

/// Parses one MTL library (`name` is for messages), with the reason in words on failure (the
/// inner result is always `Ok`).
pub(super) fn load_mtl(
    name: &str,
    bytes: &[u8],
) -> std::result::Result<tobj::MTLLoadResult, String> {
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
pub(super) fn convert_material(m: &tobj::Material) -> std::result::Result<Material, String> {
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
