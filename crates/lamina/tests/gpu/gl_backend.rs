//! The GL backend (on a CPU machine: Mesa's llvmpipe GL, which wgpu falls back to without a
//! Vulkan driver) tells the truth: every technique either renders the image the Vulkan adapter
//! renders, or is refused before any GPU work with [`Error::Unsupported`] naming exactly what
//! `TechniqueKind::missing_on` says it lacks. GI and linked-list's MSAA and explicit depth test
//! likewise.
//!
//! The GL adapter is opened in this process on an instance with `Backends::GL` only. Without
//! one the tests say why and return, unless `LAMINA_REQUIRE_GL` is set (CI sets it once it has
//! installed GL), when they fail.

use crate::common::{assert_close, context, lists::random_stack, settings};
use lamina::gpu::Context;
use lamina::{Error, FrameOutput, Renderer, Settings, TechniqueKind};
use lamina_core::gi::{GiMode, GiSettings};
use lamina_core::scene::procedural;
use lamina_core::scene::Scene;

/// GL images may differ from Vulkan ones by this many 8-bit steps per channel. Measured on
/// llvmpipe: 1 on the lit scene, with the same RMSE in every technique (so from the shared
/// opaque pass and lighting, which GLSL rounds differently in the last bit), 0 on the unlit quads.
const TOLERANCE: u8 = 1;

/// A device on the GL adapter, or `None` (having said why) where there is none and
/// `LAMINA_REQUIRE_GL` is unset.
fn gl_context(test: &str) -> Option<Context> {
    let instance = lamina::gpu::instance_with(wgpu::Backends::GL);
    let adapter = lamina::gpu::enumerate(&instance).into_iter().next();
    let Some(adapter) = adapter else {
        let why = "no GL adapter (Debian/Ubuntu: `apt-get install libegl1 libgl1-mesa-dri`)";
        if std::env::var_os("LAMINA_REQUIRE_GL").is_some() {
            panic!("{test}: LAMINA_REQUIRE_GL is set but there is {why}");
        }
        eprintln!("{test}: skipped: {why}");
        return None;
    };
    Some(Context::open(adapter).expect("a device on the GL adapter"))
}

/// The adapter `lamina` chooses, which must not be GL itself for a comparison to mean anything.
fn reference_context(test: &str) -> Option<Context> {
    let ctx = context();
    if ctx.info.backend == wgpu::Backend::Gl {
        eprintln!(
            "{test}: skipped: the only adapter, '{}', is GL: nothing to compare with",
            ctx.info.name
        );
        return None;
    }
    Some(ctx)
}

/// The frame of `scene` under `settings`, or the error building its renderer gave.
fn try_render(ctx: &Context, scene: &Scene, settings: Settings) -> Result<FrameOutput, Error> {
    let mut renderer = Renderer::new(ctx, settings)?;
    let gpu_scene = renderer.upload(ctx, scene)?;
    renderer.render(ctx, &gpu_scene, &scene.camera)
}

/// The scenes each technique is compared on: three overlapping lit teapots over an opaque floor,
/// and a stack of eight unlit quads with pseudo-random colours and alphas.
fn scenes() -> Vec<(&'static str, Scene)> {
    let default = procedural::builtin("default").expect("builtin");
    vec![("default", default), ("quads", random_stack(8, 14).1)]
}

/// Asserts that `result` is the refusal of `what` naming exactly `expected` (non-empty).
fn assert_refused(
    what: &str,
    result: Result<FrameOutput, Error>,
    expected: &[lamina::gpu::requirements::Missing],
) {
    assert!(!expected.is_empty(), "{what}: nothing missing to refuse");
    match result {
        Err(Error::Unsupported { missing, .. }) => {
            assert_eq!(
                missing, expected,
                "{what}: the refusal names other capabilities"
            )
        }
        Err(e) => panic!("{what}: refused, but not as unsupported: {e}"),
        Ok(_) => panic!("{what}: rendered, but missing_on says it lacks {expected:?}"),
    }
}

#[test]
fn every_technique_on_gl_renders_as_on_vulkan_or_is_refused_naming_what_it_lacks() {
    let test = "gl_backend";
    let (Some(gl), Some(vk)) = (gl_context(test), reference_context(test)) else {
        return;
    };
    let (w, h) = (96, 64);
    let mut rendered = 0;
    for &technique in TechniqueKind::ALL {
        let missing = technique.missing_on(&gl.adapter);
        for (name, scene) in scenes() {
            let what = format!("{technique} on '{}' ({name})", gl.info.name);
            let s = Settings {
                technique,
                ..settings(w, h)
            };
            let result = try_render(&gl, &scene, s.clone());
            if !missing.is_empty() {
                assert_refused(&what, result, &missing);
                eprintln!("{what}: refused: {}", describe(&missing));
                continue;
            }
            let frame = result.unwrap_or_else(|e| panic!("{what}: {e}"));
            let expected = try_render(&vk, &scene, s).expect("the Vulkan image");
            let err = assert_close(
                &format!("gl_{technique}_{name}"),
                w,
                h,
                &frame.rgba8,
                &expected.rgba8,
                TOLERANCE,
            );
            eprintln!(
                "{what}: vs '{}' ({:?}): max {} rmse {:.4}",
                vk.info.name, vk.info.backend, err.max_abs, err.rmse
            );
            rendered += 1;
        }
    }
    assert!(rendered > 0, "{test}: no technique rendered on GL");
}

#[test]
fn gi_on_gl_runs_or_is_refused_naming_what_it_lacks() {
    let test = "gl_backend_gi";
    let Some(gl) = gl_context(test) else {
        return;
    };
    let missing = lamina::gi::support::missing_on(&gl.adapter);
    let scene = procedural::builtin("default").expect("builtin");
    for mode in [GiMode::Indirect, GiMode::Shadowed] {
        let s = Settings {
            gi: GiSettings {
                mode,
                ..GiSettings::default()
            },
            ..settings(64, 64)
        };
        let what = format!("GI {mode} on '{}'", gl.info.name);
        let result = try_render(&gl, &scene, s);
        if missing.is_empty() {
            result.unwrap_or_else(|e| panic!("{what}: {e}"));
        } else {
            assert_refused(&what, result, &missing);
            eprintln!("{what}: refused: {}", describe(&missing));
        }
    }
}

#[test]
fn linked_list_options_on_gl_render_or_are_refused_naming_what_they_lack() {
    let test = "gl_backend_linked_list_options";
    let Some(gl) = gl_context(test) else {
        return;
    };
    use lamina::oit::linked_list::{EXPLICIT_DEPTH_REQUIREMENTS, MSAA_REQUIREMENTS};
    let options = [
        (
            "4× MSAA",
            MSAA_REQUIREMENTS,
            Settings {
                msaa: 4,
                ..settings(64, 64)
            },
        ),
        (
            "the explicit depth test",
            EXPLICIT_DEPTH_REQUIREMENTS,
            Settings {
                depth_test: lamina::DepthTest::Explicit,
                ..settings(64, 64)
            },
        ),
    ];
    for (option, requirements, s) in options {
        let missing = lamina::gpu::requirements::missing(&gl.adapter, requirements);
        let what = format!("linked-list with {option} on '{}'", gl.info.name);
        let result = try_render(&gl, &random_stack(4, 3).1, s);
        if let Err(e @ Error::InvalidSetting { .. }) = &result {
            eprintln!("{what}: skipped: the adapter cannot take the setting at all: {e}");
        } else if missing.is_empty() {
            result.unwrap_or_else(|e| panic!("{what}: {e}"));
        } else {
            assert_refused(&what, result, &missing);
            eprintln!("{what}: refused: {}", describe(&missing));
        }
    }
}

fn describe(missing: &[lamina::gpu::requirements::Missing]) -> String {
    let parts: Vec<String> = missing.iter().map(ToString::to_string).collect();
    parts.join("; ")
}
