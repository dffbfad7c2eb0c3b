//! Fragments at exactly equal depth (issue 15): coincident faces such as a leaf modelled as two
//! triangles of opposite winding on the same vertices. Every fragment of a tie must count; the
//! peelers must peel tied fragments one at a time, the first drawn in front; linked-list and
//! precalc order ties by node contents, deterministically and alike.
//!
//! The faces lie in planes z = const facing the camera, so every fragment of a face has the same
//! depth bit for bit, and the closed form is the CPU composite of the layers in the stated order.

use crate::common;

use common::{assert_close, context, encode, render, settings};
use lamina::{Settings, TechniqueKind};
use lamina_core::reference::composite;
use lamina_core::scene::procedural::{self, quad};
use lamina_core::scene::{Material, Mesh, Scene, DEFAULT_BACKGROUND};

const W: u32 = 16;
const H: u32 = 12;

/// One face: a screen-covering quad in the plane z = `z` with a straight-alpha colour.
#[derive(Clone, Copy)]
struct Face {
    z: f32,
    rgba: [f32; 4],
}

fn material(rgba: [f32; 4]) -> Material {
    let mut m = Material::with_alpha([rgba[0], rgba[1], rgba[2]], rgba[3]);
    m.unlit = true;
    m.double_sided = true;
    m
}

/// A leaf: one mesh holding the face twice, the second copy wound the other way (the two sides
/// of a double-sided leaf on the same vertices).
fn leaf(face: Face) -> Mesh {
    let mut mesh = quad([0.0, 0.0, face.z], 10.0 * face.z.abs(), material(face.rgba));
    let reversed: Vec<u32> = mesh
        .indices
        .chunks_exact(3)
        .flat_map(|t| [t[0], t[2], t[1]])
        .collect();
    mesh.indices.extend(reversed);
    mesh.name = format!("leaf at z = {}", face.z);
    mesh
}

/// One mesh per face, drawn in the given order.
fn faces(faces: &[Face]) -> Vec<Mesh> {
    faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut mesh = quad([0.0, 0.0, f.z], 10.0 * f.z.abs(), material(f.rgba));
            mesh.name = format!("face {i}");
            mesh
        })
        .collect()
}

/// The quad-stack camera and background with `meshes`.
fn scene(meshes: Vec<Mesh>) -> Scene {
    Scene {
        meshes,
        ..procedural::quad_stack(&[])
    }
}

/// Every pixel the CPU composite of `nearest_first` over the background.
fn closed_form(nearest_first: &[[f32; 4]]) -> Vec<u8> {
    let c = composite(nearest_first, DEFAULT_BACKGROUND);
    encode(&vec![c; (W * H) as usize])
}

/// `faces` nearest first; ties keep the given (draw) order.
fn draw_ordered(faces: &[Face]) -> Vec<[f32; 4]> {
    let mut sorted = faces.to_vec();
    sorted.sort_by(|a, b| b.z.total_cmp(&a.z));
    sorted.iter().map(|f| f.rgba).collect()
}

fn frame(ctx: &lamina::gpu::Context, scene: &Scene, technique: TechniqueKind) -> Vec<u8> {
    let frame = render(
        ctx,
        scene,
        Settings {
            technique,
            max_layers: 16,
            pool_fragments: Some(u64::from(W * H) * 16),
            ..settings(W, H)
        },
    );
    assert_eq!(frame.stats.fragments_dropped, 0, "{technique}");
    assert_eq!(frame.stats.pixels_over_limit, 0, "{technique}");
    frame.rgba8
}

/// The exact techniques this adapter runs; depth peeling only where it ranks ties.
fn exact_techniques(ctx: &lamina::gpu::Context, test: &str) -> Vec<TechniqueKind> {
    let mut kinds = Vec::new();
    for technique in [
        TechniqueKind::LinkedList,
        TechniqueKind::Precalc,
        TechniqueKind::DepthPeeling,
        TechniqueKind::DualDepthPeeling,
    ] {
        if !common::runs_or_says_why(ctx, test, technique) {
            continue;
        }
        if technique == TechniqueKind::DepthPeeling
            && !common::has_or_says_why(
                ctx,
                test,
                wgpu::Features::PRIMITIVE_INDEX,
                "depth peeling (it ranks ties by primitive index)",
            )
        {
            continue;
        }
        kinds.push(technique);
    }
    kinds
}

/// Three double-sided leaves of alpha 0.4, each two coincident opposite-wound faces of one
/// colour, and two single faces between them: depth complexity 8 in 5 distinct depths. Every
/// exact technique must show all 8 layers (a collapsed tie shows 5) within 1/255.
#[test]
fn coincident_faces_of_one_colour_all_count_in_every_exact_technique() {
    let ctx = context();
    let leaves = [
        Face {
            z: -3.0,
            rgba: [0.2, 0.7, 0.1, 0.4],
        },
        Face {
            z: -6.0,
            rgba: [0.5, 0.8, 0.2, 0.4],
        },
        Face {
            z: -9.0,
            rgba: [0.1, 0.4, 0.1, 0.4],
        },
    ];
    let singles = [
        Face {
            z: -4.5,
            rgba: [0.9, 0.3, 0.2, 0.3],
        },
        Face {
            z: -7.5,
            rgba: [0.2, 0.3, 0.9, 0.3],
        },
    ];
    // Drawn back leaf first, so that draw order is not depth order.
    let mut meshes: Vec<Mesh> = leaves.iter().rev().map(|&f| leaf(f)).collect();
    meshes.extend(faces(&singles));
    let scene = scene(meshes);
    let mut layers: Vec<Face> = leaves.iter().flat_map(|&f| [f, f]).collect();
    layers.extend(singles);
    let expected = closed_form(&draw_ordered(&layers));
    let collapsed = {
        let mut distinct = leaves.to_vec();
        distinct.extend(singles);
        closed_form(&draw_ordered(&distinct))
    };
    let gap = lamina_core::metrics::compare_rgba8(&expected, &collapsed)
        .expect("same size")
        .max_abs;
    assert!(gap > 8, "the fixture must tell 8 layers from 5 ({gap}/255)");
    for technique in exact_techniques(&ctx, "coincident faces") {
        let got = frame(&ctx, &scene, technique);
        // Measured: 0 for linked-list and precalc, 1 for the peelers (f16/f32 accumulators).
        assert_close(
            &format!("ties_one_colour_{technique}"),
            W,
            H,
            &got,
            &expected,
            1,
        );
    }
}

/// Tied faces of different colours, in each draw order, at the front, middle and back of the
/// depth range (dual depth peeling meets ties at both ends and in its last, single-ended pass):
/// the peelers composite each tie in draw order, the first drawn in front, within 1/255.
#[test]
fn the_peelers_peel_unlike_ties_one_at_a_time_first_drawn_in_front() {
    let ctx = context();
    let red = [0.9, 0.2, 0.1, 0.5];
    let blue = [0.1, 0.2, 0.9, 0.6];
    let green = [0.1, 0.9, 0.2, 0.45];
    let grey = [0.5, 0.5, 0.5, 0.3];
    let tie = |z: f32, a: [f32; 4], b: [f32; 4]| [Face { z, rgba: a }, Face { z, rgba: b }];
    let orders: Vec<Vec<Face>> = vec![
        [
            tie(-3.0, red, blue),
            tie(-5.0, green, grey),
            tie(-7.0, blue, green),
        ]
        .concat(),
        [
            tie(-7.0, green, blue),
            tie(-3.0, blue, red),
            tie(-5.0, grey, green),
        ]
        .concat(),
    ];
    let peelers: Vec<TechniqueKind> = exact_techniques(&ctx, "unlike ties")
        .into_iter()
        .filter(|t| {
            matches!(
                t,
                TechniqueKind::DepthPeeling | TechniqueKind::DualDepthPeeling
            )
        })
        .collect();
    let mut images = Vec::new();
    for (i, order) in orders.iter().enumerate() {
        let scene = scene(faces(order));
        let expected = closed_form(&draw_ordered(order));
        for &technique in &peelers {
            let got = frame(&ctx, &scene, technique);
            // Measured: at most 1 (the accumulators' rounding).
            assert_close(
                &format!("ties_draw_order_{i}_{technique}"),
                W,
                H,
                &got,
                &expected,
                1,
            );
        }
        images.push(expected);
    }
    let swapped = lamina_core::metrics::compare_rgba8(&images[0], &images[1])
        .expect("same size")
        .max_abs;
    assert!(
        swapped > 8,
        "the two draw orders must give different composites ({swapped}/255)"
    );
}

/// Linked-list and precalc order ties by node contents: the same image, bit for bit, whatever
/// the draw order, and the same as each other.
#[test]
fn linked_list_and_precalc_order_unlike_ties_alike_in_any_draw_order() {
    let ctx = context();
    let red = [0.9, 0.2, 0.1, 0.5];
    let blue = [0.1, 0.2, 0.9, 0.6];
    let green = [0.1, 0.9, 0.2, 0.45];
    let order = [
        Face { z: -3.0, rgba: red },
        Face {
            z: -3.0,
            rgba: blue,
        },
        Face {
            z: -3.0,
            rgba: green,
        },
        Face {
            z: -6.0,
            rgba: blue,
        },
        Face { z: -6.0, rgba: red },
    ];
    let reversed: Vec<Face> = order.iter().rev().copied().collect();
    let lists: Vec<TechniqueKind> = exact_techniques(&ctx, "list ties")
        .into_iter()
        .filter(|t| matches!(t, TechniqueKind::LinkedList | TechniqueKind::Precalc))
        .collect();
    let reference = frame(&ctx, &scene(faces(&order)), TechniqueKind::LinkedList);
    for technique in lists {
        for (name, faces_in_order) in [("given", &order[..]), ("reversed", &reversed[..])] {
            let got = frame(&ctx, &scene(faces(faces_in_order)), technique);
            assert_eq!(
                got, reference,
                "{technique}, {name} draw order: differs from linked-list's image"
            );
        }
    }
}
