//! Single-sided materials (glTF `doubleSided: false`) cull back faces in every technique: a
//! closed single-sided box of alpha 0.5 shows one layer — its near faces — and the same box
//! double-sided shows two.

use crate::common;

use common::{context, encode_one, render, settings};
use lamina::{Settings, TechniqueKind};
use lamina_core::scene::procedural::cube;
use lamina_core::scene::{AlphaMode, Camera, Material, Scene};

const SIZE: u32 = 48;
const BACKGROUND: [f32; 3] = [0.1, 0.2, 0.3];
const COLOR: [f32; 3] = [0.9, 0.6, 0.2];

/// An unlit box of alpha 0.5 seen head-on from +z, its triangles wound counter-clockwise seen
/// from outside (the test fixes the winding itself: a triangle whose normal points inward is
/// flipped), single- or double-sided.
fn boxed(double_sided: bool) -> Scene {
    let material = Material {
        base_color: [COLOR[0], COLOR[1], COLOR[2], 0.5],
        unlit: true,
        alpha_mode: AlphaMode::Blend,
        double_sided,
        ..Material::default()
    };
    let mut mesh = cube([0.0; 3], 0.5, material);
    let corner = |i: u32| glam::Vec3::from(mesh.positions[i as usize]);
    let inward: Vec<bool> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let (a, b, c) = (corner(t[0]), corner(t[1]), corner(t[2]));
            (b - a).cross(c - a).dot((a + b + c) / 3.0) < 0.0
        })
        .collect();
    for (tri, flip) in mesh.indices.chunks_exact_mut(3).zip(inward) {
        if flip {
            tri.swap(1, 2);
        }
    }
    Scene {
        camera: Camera {
            eye: [0.0, 0.0, 3.0],
            target: [0.0; 3],
            ..Camera::default()
        },
        meshes: vec![mesh],
        lights: Vec::new(),
        background: BACKGROUND,
        gi: None,
    }
}

/// `layers` layers of the box's colour at alpha 0.5 over the background (the closed form).
fn expected(layers: i32) -> [u8; 4] {
    let t = 0.5f32.powi(layers);
    let c: [f32; 3] = std::array::from_fn(|i| COLOR[i] * (1.0 - t) + BACKGROUND[i] * t);
    encode_one(c)
}

/// The centre pixel of a frame.
fn centre(rgba: &[u8]) -> [u8; 4] {
    let i = ((SIZE / 2 * SIZE + SIZE / 2) * 4) as usize;
    [rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]]
}

fn close(a: [u8; 4], b: [u8; 4]) -> bool {
    a.iter().zip(b).all(|(&x, y)| x.abs_diff(y) <= 1)
}

#[test]
fn a_single_sided_box_shows_one_layer_and_a_double_sided_one_two() {
    let ctx = context();
    for technique in [
        TechniqueKind::LinkedList,
        TechniqueKind::Precalc,
        TechniqueKind::DepthPeeling,
        TechniqueKind::DualDepthPeeling,
        TechniqueKind::WeightedBlended,
        TechniqueKind::Unsorted,
    ] {
        if !common::runs_or_says_why(&ctx, "double-sided box", technique) {
            continue;
        }
        for (double_sided, layers) in [(false, 1), (true, 2)] {
            let frame = render(
                &ctx,
                &boxed(double_sided),
                Settings {
                    technique,
                    ..settings(SIZE, SIZE)
                },
            );
            let got = centre(&frame.rgba8);
            assert!(
                close(got, expected(layers)),
                "{technique}, double-sided {double_sided}: centre {got:?}, expected {layers} \
                 layer(s) {:?}",
                expected(layers)
            );
        }
    }
}

/// The one fragment a single-sided box leaves at the centre is its near face's (z = +0.5),
/// closer than the far face's: the culling keeps front faces, not back ones.
#[test]
fn the_single_sided_box_keeps_its_near_face() {
    let ctx = context();
    let scene = boxed(false);
    let frame = render(
        &ctx,
        &scene,
        Settings {
            capture_lists: true,
            ..settings(SIZE, SIZE)
        },
    );
    let capture = frame.capture.expect("lists");
    let pixel = (SIZE / 2 * SIZE + SIZE / 2) as usize;
    let list = lamina_core::reference::walk_list(pixel, capture.heads[pixel], &capture.nodes)
        .expect("a valid list");
    assert_eq!(list.len(), 1, "{} fragments at the centre", list.len());
    let both = render(
        &ctx,
        &boxed(true),
        Settings {
            capture_lists: true,
            ..settings(SIZE, SIZE)
        },
    )
    .capture
    .expect("lists");
    let mut depths: Vec<f32> =
        lamina_core::reference::walk_list(pixel, both.heads[pixel], &both.nodes)
            .expect("a valid list")
            .iter()
            .map(|n| n.depth())
            .collect();
    depths.sort_by(f32::total_cmp);
    assert_eq!(depths.len(), 2);
    assert_eq!(
        list[0].depth(),
        depths[0],
        "the kept fragment is not the near face's"
    );
}
