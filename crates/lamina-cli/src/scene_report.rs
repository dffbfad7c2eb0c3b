//! `lamina info --scene SPEC`: what a scene file gave Lamina — meshes, materials, lights,
//! camera — and every loader warning about what the file asks for that Lamina does not do, so
//! a user can see why a model looks the way it does.

use anyhow::{Context as _, Result};
use lamina_core::scene::{AlphaMode, Light, Material, Scene};
use std::fmt::Write as _;

/// Loads `spec` (a built-in name or a file) as `lamina render` would and prints the report.
pub fn run(spec: &str) -> Result<()> {
    let (scene, warnings) =
        lamina_core::scene::collect_warnings(|| lamina_core::scene::resolve(spec));
    let scene = scene.with_context(|| format!("loading scene '{spec}'"))?;
    print!("{}", report(spec, &scene, &warnings));
    Ok(())
}

/// The report's text.
pub fn report(spec: &str, scene: &Scene, warnings: &[String]) -> String {
    let mut out = String::new();
    let triangles: usize = scene.meshes.iter().map(|m| m.indices.len() / 3).sum();
    let transparent = scene.meshes.iter().filter(|m| m.is_transparent()).count();
    let _ = writeln!(out, "scene: {spec}");
    let _ = writeln!(
        out,
        "  meshes: {} ({triangles} triangles), {transparent} transparent",
        scene.meshes.len()
    );
    for mesh in &scene.meshes {
        let _ = writeln!(
            out,
            "    {:?}: {} triangles, {}",
            mesh.name,
            mesh.indices.len() / 3,
            describe(&mesh.material)
        );
    }
    let _ = writeln!(out, "  lights: {}", scene.lights.len());
    for light in &scene.lights {
        let _ = writeln!(out, "    {}", describe_light(light));
    }
    let c = &scene.camera;
    let _ = writeln!(
        out,
        "  camera: eye {:?}, target {:?}, vertical field of view {}°",
        c.eye, c.target, c.fov_y_degrees
    );
    let _ = writeln!(out, "  background: {:?} (linear RGB)", scene.background);
    if let Some(gi) = &scene.gi {
        let _ = writeln!(out, "  indirect light (the scene's own): {}", gi.mode);
    }
    if warnings.is_empty() {
        let _ = writeln!(out, "  ignored: nothing (no loader warnings)");
    } else {
        let _ = writeln!(out, "  ignored or read differently ({}):", warnings.len());
        for w in warnings {
            let _ = writeln!(out, "    - {w}");
        }
    }
    out
}

/// A material in one line: how it is drawn, its colour, its texture and its faces.
fn describe(m: &Material) -> String {
    let [r, g, b, a] = m.base_color;
    let drawn = match m.alpha_mode {
        AlphaMode::Opaque => "opaque".to_owned(),
        AlphaMode::Mask { cutoff } => format!("alpha-tested (cut-off {cutoff})"),
        AlphaMode::Blend => format!("transparent ({}, alpha {a})", m.blend),
    };
    let texture = m.base_color_texture.as_ref().map_or_else(
        || "no texture".to_owned(),
        |t| format!("texture {}×{}", t.width, t.height),
    );
    let faces = if m.double_sided {
        "double-sided"
    } else {
        "single-sided (back faces culled)"
    };
    let mut text = format!("{drawn}, base colour [{r}, {g}, {b}], {texture}, {faces}");
    if m.unlit {
        text.push_str(", unlit");
    }
    if m.stencil.is_some() {
        text.push_str(", stencil");
    }
    text
}

fn describe_light(light: &Light) -> String {
    match light {
        Light::Directional { direction, color, intensity } => {
            format!("directional along {direction:?}, colour {color:?} × {intensity}")
        }
        Light::Point { position, color, intensity } => {
            format!("point at {position:?}, colour {color:?} × {intensity}")
        }
        Light::Spot { position, direction, color, intensity, cone_degrees } => format!(
            "spot at {position:?} towards {direction:?}, {cone_degrees}° half-angle, colour {color:?} × {intensity}"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_obj_with_tr_one_reports_the_warning_and_its_materials() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.mtl"), "newmtl glass\nKd 1 0 0\nTr 1.0\n").unwrap();
        std::fs::write(
            dir.path().join("m.obj"),
            "mtllib m.mtl\nusemtl glass\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        let spec = dir.path().join("m.obj");
        let spec = spec.to_str().unwrap();
        let (scene, warnings) =
            lamina_core::scene::collect_warnings(|| lamina_core::scene::resolve(spec));
        let text = report(spec, &scene.unwrap(), &warnings);
        assert!(text.contains("meshes: 1 (1 triangles)"), "{text}");
        assert!(text.contains("Tr"), "the Tr warning is listed:\n{text}");
        assert!(text.contains("ignored or read differently (1)"), "{text}");
    }

    #[test]
    fn a_built_in_scene_reports_no_warnings() {
        let scene = lamina_core::scene::resolve("teapot").unwrap();
        let text = report("teapot", &scene, &[]);
        assert!(text.contains("ignored: nothing"), "{text}");
        assert!(text.contains("transparent (over"), "{text}");
    }
}
