//! Scene TOML files: a camera, meshes (model files or built-in shapes) with placement and
//! material overrides, and lights. The format is documented in `docs/scene-format.md`.

use crate::gi::{Divisor, GatherMode, GiMode, GiSettings};
use crate::scene::budget::Budget;
use crate::scene::camera::Camera;
use crate::scene::light::{default_light, Light};
use crate::scene::mesh::{BlendMode, Material, Mesh, Stencil, StencilTest};
use crate::scene::procedural;
use crate::scene::world::{Scene, DEFAULT_BACKGROUND};
use crate::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Largest scene file accepted.
const MAX_FILE_BYTES: u64 = 16 << 20;

/// How errors name a scene parsed from memory.
const IN_MEMORY: &str = "<in-memory scene TOML>";

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Option<CameraEntry>,
    #[serde(default)]
    mesh: Vec<MeshEntry>,
    #[serde(default)]
    light: Vec<LightEntry>,
    gi: Option<GiEntry>,
}

/// `[gi]`: the scene's indirect illumination settings, one key per CLI flag (snake_case, or
/// kebab-case as the flags spell them). Keys left out keep [`GiSettings::default`]'s values;
/// `mode` defaults to `"shadowed"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GiEntry {
    mode: Option<String>,
    gather: Option<String>,
    #[serde(alias = "rsm-size")]
    rsm_size: Option<u32>,
    kernel: Option<u32>,
    dither: Option<u32>,
    rays: Option<u32>,
    grid: Option<u32>,
    #[serde(alias = "gather-divisor")]
    gather_divisor: Option<DivisorEntry>,
    #[serde(alias = "shadow-divisor")]
    shadow_divisor: Option<DivisorEntry>,
    #[serde(alias = "distance-guard")]
    distance_guard: Option<f32>,
    #[serde(alias = "blocker-budget")]
    blocker_budget: Option<u32>,
    #[serde(alias = "transparent-light")]
    transparent_light: Option<bool>,
    #[serde(alias = "shadow-filter")]
    shadow_filter: Option<u32>,
    #[serde(alias = "shared-rays")]
    shared_rays: Option<bool>,
    #[serde(alias = "importance-rays")]
    importance_rays: Option<bool>,
    #[serde(alias = "shadow-roulette")]
    shadow_roulette: Option<f32>,
}

/// `[camera]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraEntry {
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov_y_degrees: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
    background: Option<[f32; 3]>,
}

/// `scale = 2.0` or `scale = [1, 2, 3]`.
#[derive(Debug, Deserialize)]
#[serde(untagged, expecting = "a number or an array [x, y, z] of numbers")]
enum Scale {
    Uniform(f32),
    PerAxis([f32; 3]),
}

/// One `[[mesh]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshEntry {
    path: Option<PathBuf>,
    builtin: Option<String>,
    translate: Option<[f32; 3]>,
    scale: Option<Scale>,
    rotate_y_degrees: Option<f32>,
    color: Option<[f32; 3]>,
    alpha: Option<f32>,
    unlit: Option<bool>,
    blend: Option<BlendEntry>,
    stencil_write: Option<i64>,
    stencil_invisible: Option<bool>,
    stencil_test: Option<StencilTestEntry>,
    stencil_ref: Option<i64>,
}

/// `stencil_test = "equal" | "not-equal"` of a `[[mesh]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum StencilTestEntry {
    Equal,
    NotEqual,
}

impl From<StencilTestEntry> for StencilTest {
    fn from(entry: StencilTestEntry) -> Self {
        match entry {
            StencilTestEntry::Equal => StencilTest::Equal,
            StencilTestEntry::NotEqual => StencilTest::NotEqual,
        }
    }
}

/// The stencil use of a `[[mesh]]` from its `stencil_*` keys, or what is wrong with them.
fn stencil(entry: &MeshEntry) -> std::result::Result<Option<Stencil>, String> {
    let value = |v: i64, key: &str| {
        u8::try_from(v).map_err(|_| format!("{key} = {v} must be an integer in 0..=255"))
    };
    match (entry.stencil_write, entry.stencil_test) {
        (Some(_), Some(_)) => Err(
            "a mesh either writes the stencil (stencil_write) or tests it (stencil_test), not both"
                .into(),
        ),
        (Some(write), None) => {
            if entry.stencil_ref.is_some() {
                return Err(
                    "stencil_ref goes with stencil_test; stencil_write is itself the value written"
                        .into(),
                );
            }
            Ok(Some(Stencil::Write {
                reference: value(write, "stencil_write")?,
                invisible: entry.stencil_invisible.unwrap_or(false),
            }))
        }
        (None, Some(test)) => {
            if entry.stencil_invisible.is_some() {
                return Err("stencil_invisible goes with stencil_write".into());
            }
            Ok(Some(Stencil::Test {
                test: test.into(),
                reference: value(entry.stencil_ref.unwrap_or(1), "stencil_ref")?,
            }))
        }
        (None, None) => match (entry.stencil_invisible, entry.stencil_ref) {
            (Some(_), _) => Err("stencil_invisible goes with stencil_write".into()),
            (_, Some(_)) => Err("stencil_ref goes with stencil_test".into()),
            (None, None) => Ok(None),
        },
    }
}

/// `blend = "over" | "additive" | "multiply"` of a `[[mesh]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
enum BlendEntry {
    Over,
    Additive,
    Multiply,
}

impl From<BlendEntry> for BlendMode {
    fn from(entry: BlendEntry) -> Self {
        match entry {
            BlendEntry::Over => BlendMode::Over,
            BlendEntry::Additive => BlendMode::Additive,
            BlendEntry::Multiply => BlendMode::Multiply,
        }
    }
}

/// `kind = "..."` of a `[[light]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
enum LightKind {
    Directional,
    Point,
    Spot,
}

impl LightKind {
    fn name(self) -> &'static str {
        match self {
            Self::Directional => "directional",
            Self::Point => "point",
            Self::Spot => "spot",
        }
    }
}

/// One `[[light]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightEntry {
    kind: LightKind,
    direction: Option<[f32; 3]>,
    position: Option<[f32; 3]>,
    color: Option<[f32; 3]>,
    intensity: Option<f32>,
    cone_degrees: Option<f32>,
}

/// Loads a scene TOML; mesh paths are relative to the file's folder.
pub(super) fn load(path: &Path) -> Result<Scene> {
    let load_err = |reason: String| Error::Load {
        path: path.to_owned(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| load_err(e.to_string()))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(load_err(format!(
            "the file is {} bytes; a scene file may have at most {MAX_FILE_BYTES}",
            meta.len()
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| load_err(e.to_string()))?;
    let base = path.parent().unwrap_or_else(|| Path::new("."));
    parse(&text, base, Some(path))
}

/// Parses scene TOML text; mesh paths are relative to `base`. `path` is the file the text came
/// from, for messages (`None`: it came from memory).
pub(super) fn parse(text: &str, base: &Path, path: Option<&Path>) -> Result<Scene> {
    let load_err = |reason: String| Error::Load {
        path: path.unwrap_or_else(|| Path::new(IN_MEMORY)).to_owned(),
        reason,
    };
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(load_err(format!(
            "the scene is {} bytes; a scene file may have at most {MAX_FILE_BYTES}",
            text.len()
        )));
    }
    let file: SceneFile =
        toml::from_str(text).map_err(|e| load_err(e.to_string().trim_end().to_owned()))?;
    build(file, base, &mut Budget::default()).map_err(|e| match (e, path) {
        (Error::InvalidScene(reason), Some(path)) => {
            Error::InvalidScene(format!("{}: {reason}", path.display()))
        }
        (other, _) => other,
    })
}

/// Turns the parsed file into a scene.
fn build(file: SceneFile, base: &Path, budget: &mut Budget) -> Result<Scene> {
    let mut meshes = Vec::new();
    for (i, entry) in file.mesh.iter().enumerate() {
        let loaded = load_mesh(entry, base, budget).map_err(|e| match e {
            Error::InvalidScene(reason) => {
                Error::InvalidScene(format!("[[mesh]] {}: {reason}", i + 1))
            }
            other => other,
        })?;
        meshes.extend(loaded);
    }
    if meshes.is_empty() {
        return Err(Error::InvalidScene(
            "the scene has no [[mesh]] entries".into(),
        ));
    }

    let lights = if file.light.is_empty() {
        vec![default_light()]
    } else {
        file.light
            .iter()
            .enumerate()
            .map(|(i, l)| {
                light(l).map_err(|reason| {
                    Error::InvalidScene(format!(
                        "[[light]] {} ({}): {reason}",
                        i + 1,
                        l.kind.name()
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?
    };

    let (camera, background) = camera(file.camera.as_ref(), &meshes)?;
    let gi = file
        .gi
        .as_ref()
        .map(gi_settings)
        .transpose()
        .map_err(|why| Error::InvalidScene(format!("[gi]: {why}")))?;
    Ok(Scene {
        camera,
        meshes,
        lights,
        background,
        gi,
    })
}

/// The settings of a `[gi]` table, checked by [`GiSettings::validate`].
fn gi_settings(entry: &GiEntry) -> std::result::Result<GiSettings, String> {
    let d = GiSettings::default();
    let settings = GiSettings {
        mode: match &entry.mode {
            Some(name) => GiMode::from_name(name)?,
            None => GiMode::Shadowed,
        },
        gather: match &entry.gather {
            Some(name) => GatherMode::from_name(name)?,
            None => d.gather,
        },
        rsm_size: entry.rsm_size.unwrap_or(d.rsm_size),
        kernel: entry.kernel.unwrap_or(d.kernel),
        dither: entry.dither.unwrap_or(d.dither),
        rays: entry.rays.unwrap_or(d.rays),
        shared_rays: entry.shared_rays.unwrap_or(d.shared_rays),
        importance_rays: entry.importance_rays.unwrap_or(d.importance_rays),
        shadow_roulette: entry.shadow_roulette.unwrap_or(d.shadow_roulette),
        grid: entry.grid.unwrap_or(d.grid),
        gather_divisor: divisor(&entry.gather_divisor, d.gather_divisor)?,
        shadow_divisor: divisor(&entry.shadow_divisor, d.shadow_divisor)?,
        distance_guard: entry.distance_guard.unwrap_or(d.distance_guard),
        blocker_budget: entry.blocker_budget.unwrap_or(d.blocker_budget),
        transparent_light: entry.transparent_light.unwrap_or(d.transparent_light),
        shadow_filter: entry.shadow_filter.unwrap_or(d.shadow_filter),
    };
    settings.validate()?;
    Ok(settings)
}

/// A `[gi]` divisor: a number, or `"auto"`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum DivisorEntry {
    Fixed(u32),
    Named(String),
}

/// The divisor an entry asks for (range-checked by [`GiSettings::validate`]), else `default`.
fn divisor(entry: &Option<DivisorEntry>, default: Divisor) -> std::result::Result<Divisor, String> {
    match entry {
        None => Ok(default),
        Some(DivisorEntry::Fixed(d)) => Ok(Divisor::Fixed(*d)),
        Some(DivisorEntry::Named(name)) => Divisor::from_name(name),
    }
}

fn finite(values: &[f32]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// The camera and background from `[camera]` (or framing the meshes when it gives no eye/target).
fn camera(entry: Option<&CameraEntry>, meshes: &[Mesh]) -> Result<(Camera, [f32; 3])> {
    let bad = |why: String| Error::InvalidScene(format!("[camera]: {why}"));
    let framed = || {
        let (min, max) = super::mesh::bounds(meshes.iter().flat_map(|m| m.positions.iter()))
            .unwrap_or(([-1.0; 3], [1.0; 3]));
        Camera::framing(min, max)
    };
    let Some(c) = entry else {
        return Ok((framed(), DEFAULT_BACKGROUND));
    };
    let mut camera = match (c.eye, c.target) {
        (Some(eye), Some(target)) => Camera {
            eye,
            target,
            ..Camera::default()
        },
        (None, None) => framed(),
        _ => {
            return Err(bad(
                "give both eye and target, or neither (to frame the meshes)".into(),
            ))
        }
    };
    if let Some(up) = c.up {
        camera.up = up;
    }
    if let Some(fov) = c.fov_y_degrees {
        camera.fov_y_degrees = fov;
    }
    if let Some(near) = c.near {
        camera.near = near;
    }
    if let Some(far) = c.far {
        camera.far = far;
    }
    let background = c.background.unwrap_or(DEFAULT_BACKGROUND);
    if !finite(&background) || background.iter().any(|&v| v < 0.0) {
        return Err(bad(format!(
            "background {background:?} must be finite and not negative"
        )));
    }
    camera.validate().map_err(|e| match e {
        Error::InvalidScene(reason) => {
            Error::InvalidScene(reason.replacen("camera: ", "[camera]: ", 1))
        }
        other => other,
    })?;
    Ok((camera, background))
}

/// Loads one `[[mesh]]` entry (possibly several meshes) with its placement and overrides applied,
/// charging what it produces to the scene's `budget`.
fn load_mesh(entry: &MeshEntry, base: &Path, budget: &mut Budget) -> Result<Vec<Mesh>> {
    let bad = |why: String| Error::InvalidScene(why);
    let translate = entry.translate.unwrap_or([0.0; 3]);
    let scale = match entry.scale {
        None => [1.0; 3],
        Some(Scale::Uniform(s)) => [s; 3],
        Some(Scale::PerAxis(s)) => s,
    };
    let rotate = entry.rotate_y_degrees.unwrap_or(0.0);
    if !finite(&translate) {
        return Err(bad(format!("translate {translate:?} is not finite")));
    }
    if !finite(&scale) || scale.contains(&0.0) {
        return Err(bad(format!(
            "scale {scale:?} must be finite and non-zero on every axis"
        )));
    }
    if !rotate.is_finite() {
        return Err(bad(format!("rotate_y_degrees {rotate} is not finite")));
    }
    if let Some(c) = entry.color {
        if !finite(&c) || c.iter().any(|&v| v < 0.0) {
            return Err(bad(format!("color {c:?} must be finite and not negative")));
        }
    }
    if let Some(a) = entry.alpha {
        if !(0.0..=1.0).contains(&a) {
            return Err(bad(format!("alpha {a} must lie in [0, 1]")));
        }
    }

    let stencil = stencil(entry).map_err(bad)?;

    let mut meshes = match (&entry.path, &entry.builtin) {
        (Some(_), Some(_)) => return Err(bad("give either path or builtin, not both".into())),
        (None, None) => return Err(bad("give a path (a model file) or a builtin name".into())),
        (None, Some(name)) => {
            let mesh = procedural::builtin_mesh(name, Material::default())?;
            budget.charge_mesh(&mesh).map_err(bad)?;
            vec![mesh]
        }
        (Some(rel), None) => {
            let full = base.join(rel);
            let ext = full
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .unwrap_or_default();
            match ext.as_str() {
                "obj" => super::obj_loader::load(&full, budget)?,
                "gltf" | "glb" => super::gltf_loader::load(&full, budget)?,
                _ => {
                    return Err(bad(format!(
                        "path {}: a mesh must be an .obj, .gltf or .glb file",
                        rel.display()
                    )))
                }
            }
        }
    };

    for mesh in &mut meshes {
        if let Some([r, g, b]) = entry.color {
            mesh.material.base_color[..3].copy_from_slice(&[r, g, b]);
        }
        if let Some(alpha) = entry.alpha {
            let color = [
                mesh.material.base_color[0],
                mesh.material.base_color[1],
                mesh.material.base_color[2],
            ];
            let with = Material::with_alpha(color, alpha);
            mesh.material.base_color = with.base_color;
            mesh.material.alpha_mode = with.alpha_mode;
        }
        if let Some(unlit) = entry.unlit {
            mesh.material.unlit = unlit;
        }
        if let Some(blend) = entry.blend {
            mesh.material.blend = blend.into();
        }
        if stencil.is_some() {
            mesh.material.stencil = stencil;
        }
        mesh.transform(translate, scale, rotate);
    }
    Ok(meshes)
}

/// Builds one light, or says in words what is wrong with it.
fn light(l: &LightEntry) -> std::result::Result<Light, String> {
    let color = l.color.unwrap_or([1.0; 3]);
    let intensity = l.intensity.unwrap_or(1.0);
    if !finite(&color) || color.iter().any(|&v| v < 0.0) {
        return Err(format!("color {color:?} must be finite and not negative"));
    }
    if !(intensity.is_finite() && intensity >= 0.0) {
        return Err(format!(
            "intensity {intensity} must be finite and not negative"
        ));
    }
    let need = |field: Option<[f32; 3]>, name: &str| -> std::result::Result<[f32; 3], String> {
        let v = field.ok_or_else(|| format!("{name} is required"))?;
        if !finite(&v) {
            return Err(format!("{name} {v:?} is not finite"));
        }
        Ok(v)
    };
    let direction_of = |field| -> std::result::Result<[f32; 3], String> {
        let d = need(field, "direction")?;
        if d == [0.0; 3] {
            return Err("direction must not be the zero vector".into());
        }
        Ok(d)
    };
    let unused = |present: bool, name: &str| -> std::result::Result<(), String> {
        if present {
            Err(format!("{name} does not apply to this kind of light"))
        } else {
            Ok(())
        }
    };
    match l.kind {
        LightKind::Directional => {
            unused(l.position.is_some(), "position")?;
            unused(l.cone_degrees.is_some(), "cone_degrees")?;
            Ok(Light::Directional {
                direction: direction_of(l.direction)?,
                color,
                intensity,
            })
        }
        LightKind::Point => {
            unused(l.direction.is_some(), "direction")?;
            unused(l.cone_degrees.is_some(), "cone_degrees")?;
            Ok(Light::Point {
                position: need(l.position, "position")?,
                color,
                intensity,
            })
        }
        LightKind::Spot => {
            let cone_degrees = l.cone_degrees.unwrap_or(30.0);
            if !(cone_degrees > 0.0 && cone_degrees <= 90.0) {
                return Err(format!("cone_degrees {cone_degrees} must lie in (0, 90]"));
            }
            Ok(Light::Spot {
                position: need(l.position, "position")?,
                direction: direction_of(l.direction)?,
                color,
                intensity,
                cone_degrees,
            })
        }
    }
}

#[cfg(test)]
mod stencil_tests;
#[cfg(test)]
mod tests;
