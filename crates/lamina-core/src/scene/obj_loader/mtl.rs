//! MTL material libraries: checking, parsing through `tobj`, and conversion to Lamina materials.

use super::textures;
use crate::scene::gltf_loader::ImageProblem;
use crate::scene::mesh::{AlphaMode, BlendMode, Material, Texture};
use crate::scene::warnings::warn;
use std::io::Cursor;
use std::path::Path;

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

/// What converting one material needs besides the material.
pub(super) struct Context<'a> {
    /// How warnings name the file.
    pub(super) source: &'a str,
    /// The folder of the MTL the material comes from, that its textures are relative to; none
    /// for an OBJ loaded from memory.
    pub(super) folder: Option<&'a Path>,
    /// Read `Tr` as opacity (the MeshLab rule, see the module documentation of `obj_loader`).
    pub(super) tr_is_opacity: bool,
}

/// The `illum` models of transmitting glass with ray-traced reflection or refraction (4, 6, 7):
/// drawn as a filter.
const GLASS_ILLUM: [u8; 3] = [4, 6, 7];

/// The number of a `Tr` (or `Tf` component) value, or a message naming it.
fn number(key: &str, text: &str) -> std::result::Result<f32, String> {
    text.parse()
        .ok()
        .filter(|v: &f32| v.is_finite())
        .ok_or_else(|| format!("{key} '{text}' is not a number"))
}

/// The `Tr` of a material, when it has one.
pub(super) fn transparency(m: &tobj::Material) -> Option<std::result::Result<f32, String>> {
    let tr = m.unknown_param.get("Tr")?;
    Some(number("Tr", tr.split_whitespace().next().unwrap_or("")))
}

/// The `Tf r g b` (or `Tf g`) filter colour of a material, when it has one Lamina can read;
/// warns about the spectral (`Tf spectral`) and CIE (`Tf xyz`) forms.
fn transmission_filter(
    m: &tobj::Material,
    ctx: &Context,
) -> std::result::Result<Option<[f32; 3]>, String> {
    let Some(tf) = m.unknown_param.get("Tf") else {
        return Ok(None);
    };
    let words: Vec<&str> = tf.split_whitespace().collect();
    match words.as_slice() {
        [form @ ("spectral" | "xyz"), ..] => {
            warn(format!(
                "{}: material '{}': Tf {form} is not supported; the filter colour is Kd",
                ctx.source, m.name
            ));
            Ok(None)
        }
        [g] => {
            let g = number("Tf", g)?;
            Ok(Some([g; 3]))
        }
        [r, g, b, ..] => Ok(Some([number("Tf", r)?, number("Tf", g)?, number("Tf", b)?])),
        _ => Err(format!("Tf '{tf}' needs one or three numbers")),
    }
}

/// Turns a tobj material into a Lamina one, warning about what of it is not drawn.
pub(super) fn convert_material(
    m: &tobj::Material,
    ctx: &Context,
) -> std::result::Result<Material, String> {
    let source = ctx.source;
    let name = &m.name;
    let kd = m.diffuse.unwrap_or([0.8, 0.8, 0.8]);
    let opacity = match (m.dissolve, transparency(m)) {
        (Some(d), _) => d,
        (None, Some(tr)) => {
            let tr = tr?;
            if ctx.tr_is_opacity {
                warn(format!(
                    "{source}: material '{name}': Tr {tr} without d is read as opacity {tr}, \
                     not transparency: as transparency every material of the model would be \
                     invisible (MeshLab writes Tr 1 for opaque; see docs/scene-format.md)"
                ));
                tr
            } else {
                1.0 - tr
            }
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
    let illum = m.illumination_model;
    material.unlit = illum == Some(0);

    // Filtering glass: a multiply filter of colour Tf (when given and not white) else Kd,
    // of strength the opacity.
    let tf = transmission_filter(m, ctx)?;
    let tinted_tf = tf.filter(|c| c.iter().any(|&v| v != 1.0));
    let glass = illum.is_some_and(|i| GLASS_ILLUM.contains(&i));
    if glass || tinted_tf.is_some() {
        if let Some(c) = tinted_tf {
            if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(format!("Tf {c:?} is outside [0, 1]"));
            }
        }
        let color = tinted_tf.unwrap_or(kd);
        material.base_color = [color[0], color[1], color[2], opacity];
        material.alpha_mode = AlphaMode::Blend;
        material.blend = BlendMode::Multiply;
        material.unlit = false;
        let why = match illum {
            Some(i) if glass => format!("illum {i}"),
            _ => "Tf".to_owned(),
        };
        warn(format!(
            "{source}: material '{name}': {why} (transmitting glass) is drawn as a multiply \
             filter of colour {color:?} ({}) and strength {opacity}; reflection and refraction \
             are not drawn",
            if tinted_tf.is_some() { "Tf" } else { "Kd" }
        ));
    } else if let Some(i @ (3 | 5 | 8..)) = illum {
        warn(format!(
            "{source}: material '{name}': illum {i} asks for reflections, which Lamina does not \
             draw; drawn as illum 2 (lit{})",
            if opacity < 1.0 {
                ", blended over with the opacity of d or Tr"
            } else {
                ""
            }
        ));
    }

    // Textures: map_Kd is the base colour texture; map_d its alpha.
    let mut texture = None;
    if let Some(value) = &m.diffuse_texture {
        texture = map(ctx, name, "map_Kd", value, "Kd only")?;
    }
    if let Some(value) = &m.dissolve_texture {
        if let Some(map_d) = map(ctx, name, "map_d", value, "the opacity of d or Tr only")? {
            let opacity_map = textures::opacity_of(&map_d);
            let mode = textures::mode_of(&opacity_map);
            texture = Some(textures::with_alpha(
                texture,
                &opacity_map,
                map_d.width,
                map_d.height,
            ));
            if material.blend == BlendMode::Over {
                // A partial `d` blends whatever the map is.
                material.alpha_mode = if opacity < 1.0 {
                    AlphaMode::Blend
                } else {
                    mode
                };
            }
        }
    }
    material.base_color_texture = texture;

    // What else the material asks for and Lamina does not draw.
    let mut ignored: Vec<String> = [
        ("map_Ka", &m.ambient_texture),
        ("map_Ks", &m.specular_texture),
        ("bump", &m.normal_texture),
        ("map_Ns", &m.shininess_texture),
    ]
    .into_iter()
    .filter(|(_, t)| t.is_some())
    .map(|(k, _)| k.to_owned())
    .collect();
    let mut unknown: Vec<&String> = m
        .unknown_param
        .keys()
        .filter(|k| {
            k.starts_with("map_") || matches!(k.as_str(), "disp" | "decal" | "refl" | "norm")
        })
        .collect();
    unknown.sort();
    ignored.extend(unknown.into_iter().cloned());
    if !ignored.is_empty() {
        warn(format!(
            "{source}: material '{name}': {} not supported; ignored",
            if ignored.len() == 1 {
                format!("{} is", ignored[0])
            } else {
                format!("{} are", ignored.join(", "))
            }
        ));
    }
    // `Ke`: the emitted colour, added to the shaded colour (negative values are clamped to 0).
    if let Some(ke) = m.emissive {
        material.emissive = ke.map(|e| e.max(0.0));
    }
    Ok(material)
}

/// Loads the texture of a `map_Kd` or `map_d` statement; `None`, with a warning naming it and
/// `fallback`, when it cannot be used.
fn map(
    ctx: &Context,
    material: &str,
    key: &str,
    value: &str,
    fallback: &str,
) -> std::result::Result<Option<Texture>, String> {
    let statement = textures::parse_map(value);
    let file = &statement.file;
    if !statement.options.is_empty() {
        warn(format!(
            "{}: material '{material}': {key} '{file}': the options {} are not supported; \
             ignored",
            ctx.source,
            statement.options.join(", ")
        ));
    }
    match textures::load_texture(ctx.folder, file) {
        Ok(texture) => Ok(Some(texture)),
        Err(ImageProblem::Refused(r)) => Err(format!("{key} '{file}': {r}")),
        Err(ImageProblem::Unusable(r)) => {
            warn(format!(
                "{}: material '{material}': {key} texture '{file}' cannot be used ({r}); drawn \
                 with {fallback}",
                ctx.source
            ));
            Ok(None)
        }
    }
}
