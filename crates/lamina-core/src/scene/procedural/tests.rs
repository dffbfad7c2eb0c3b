use super::teapot_data::PATCHES;
use super::*;
use crate::scene::AlphaMode;
use glam::{Vec3, Vec4};
use std::collections::HashMap;

fn face_normal(m: &Mesh, tri: &[u32]) -> Vec3 {
    let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| Vec3::from(m.positions[i as usize]));
    (b - a).cross(c - a)
}

/// Σ over triangles of a·(b × c) / 6: the enclosed volume, positive for outward CCW faces.
fn signed_volume(m: &Mesh) -> f32 {
    m.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| Vec3::from(m.positions[i as usize]));
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn mesh_bounds(m: &Mesh) -> (Vec3, Vec3) {
    let (lo, hi) = crate::scene::mesh::bounds(m.positions.iter()).unwrap();
    (lo.into(), hi.into())
}

/// Boundary rows or columns of the control net that collapse to a single point.
fn collapsed_edges_in_data() -> usize {
    PATCHES
        .iter()
        .map(|p| {
            let row = |i: usize| (0..4).all(|j| p[i * 4 + j] == p[i * 4]);
            let col = |j: usize| (0..4).all(|i| p[i * 4 + j] == p[j]);
            [row(0), row(3), col(0), col(3)]
                .iter()
                .filter(|&&b| b)
                .count()
        })
        .sum()
}

#[test]
fn teapot_triangle_count_drops_only_the_collapsed_edges() {
    let collapsed = collapsed_edges_in_data();
    assert_eq!(
        collapsed, 8,
        "4 lid-knob patches and 4 bottom patches pinch one edge each"
    );
    for n in [2u32, 5, 8] {
        let m = teapot(n, Material::default());
        let n = n as usize;
        assert_eq!(
            m.indices.len() / 3,
            32 * n * n * 2 - collapsed * n,
            "n = {n}"
        );
        assert_eq!(m.positions.len(), 32 * (n + 1) * (n + 1));
        m.validate().unwrap();
    }
    // Clamping. At n = 1 the spout tip patches (corners all on one line) vanish too.
    let one = teapot(1, Material::default());
    assert_eq!(one.indices.len() / 3, 64 - 8 - 4);
    assert_eq!(teapot(0, Material::default()), one);
    let big = teapot(1000, Material::default());
    assert_eq!(big.indices.len() / 3, 64 * 64 * 64 - 8 * 64);
}

#[test]
fn teapot_attributes_are_finite_and_normals_unit() {
    let m = teapot(8, Material::default());
    for (p, n) in m.positions.iter().zip(&m.normals) {
        assert!(p.iter().all(|x| x.is_finite()));
        let len = Vec3::from(*n).length();
        assert!((len - 1.0).abs() < 1e-4, "normal length {len}");
    }
    assert!(m.uvs.iter().flatten().all(|x| (0.0..=1.0).contains(x)));
}

#[test]
fn teapot_has_the_classic_proportions() {
    // Newell's teapot: 3.15 high, the body 4.0 across (radius 2), 6.434 from handle (x = −3.0)
    // to spout tip (x = 3.434) in the original Z-up data.
    let m = teapot(32, Material::default());
    let (lo, hi) = mesh_bounds(&m);
    let size = hi - lo;
    assert!((size.y - 3.15).abs() < 1e-4, "height {}", size.y);
    assert!((size.z - 4.0).abs() < 1e-4, "depth {}", size.z);
    assert!((size.x - 6.434).abs() < 0.005, "width {}", size.x);
    assert!(lo.y.abs() < 1e-6, "stands on y = 0");
    assert!(
        (lo.x + hi.x).abs() < 1e-5 && (lo.z + hi.z).abs() < 1e-5,
        "centred"
    );
    // The spout points along +X: the handle is at x = −3.0 in the data, so after centring
    // the handle side is at −3.217 and the spout at +3.217.
    let spout_side = m.positions.iter().filter(|p| p[0] > 2.5).count();
    assert!(spout_side > 0);
    // The spout tip is above the rim (2.4 + the lid's seating); the handle tip is not that far out.
    let far_right = m
        .positions
        .iter()
        .filter(|p| p[0] > hi.x - 0.2)
        .all(|p| p[1] > 2.0);
    assert!(far_right, "the +X extreme is the spout tip, high up");
}

#[test]
fn teapot_faces_point_outwards_and_agree_with_normals() {
    let m = teapot(8, Material::default());
    assert!(signed_volume(&m) > 0.0, "volume {}", signed_volume(&m));
    // Every face agrees with its vertices' analytic normals.
    for tri in m.indices.chunks_exact(3) {
        let f = face_normal(&m, tri).normalize();
        for &i in tri {
            let d = f.dot(Vec3::from(m.normals[i as usize]));
            assert!(
                d > 0.0,
                "face normal {f} disagrees with vertex normal (dot {d})"
            );
        }
    }
    // The rim, body, lid and bottom (patches 0..12 and 20..32, i.e. all but handle and spout)
    // wrap the vertical axis: their faces point away from it (or up/down for the lid/bottom).
    let n = 8usize;
    let per_patch = (n + 1) * (n + 1);
    let (lo, hi) = mesh_bounds(&m);
    let centre = (lo + hi) * 0.5;
    let mut score = 0.0;
    for tri in m.indices.chunks_exact(3) {
        let patch = tri[0] as usize / per_patch;
        if (12..20).contains(&patch) {
            continue;
        }
        let c = tri
            .iter()
            .map(|&i| Vec3::from(m.positions[i as usize]))
            .sum::<Vec3>()
            / 3.0;
        score += (c - centre).dot(face_normal(&m, tri));
    }
    assert!(score > 0.0);
}

#[test]
fn teapot_orientation_is_consistent_across_patch_seams() {
    // In a consistently oriented surface two neighbouring triangles run their shared edge in
    // opposite directions, so no directed edge appears twice (after welding the seams).
    let m = teapot(6, Material::default());
    let key = |i: u32| {
        let p = m.positions[i as usize];
        p.map(|x| (x * 1e4).round() as i64)
    };
    let mut directed: HashMap<([i64; 3], [i64; 3]), usize> = HashMap::new();
    for tri in m.indices.chunks_exact(3) {
        for k in 0..3 {
            let e = (key(tri[k]), key(tri[(k + 1) % 3]));
            *directed.entry(e).or_default() += 1;
        }
    }
    let shared = directed
        .keys()
        .filter(|(a, b)| directed.contains_key(&(*b, *a)))
        .count();
    assert!(shared > 1000, "seams and interiors share edges ({shared})");
    let twice: Vec<_> = directed.iter().filter(|(_, &c)| c > 1).collect();
    assert!(
        twice.is_empty(),
        "edges used twice in one direction: {}",
        twice.len()
    );
}

#[test]
fn sphere_is_outward_and_on_its_radius() {
    let (c, r) = ([1.0, -2.0, 0.5], 1.5);
    let m = sphere(c, r, 24, 12, Material::default());
    m.validate().unwrap();
    // 24 segments × (12 rings × 2 − 2 pole rows) triangles.
    assert_eq!(m.indices.len() / 3, 24 * (12 * 2 - 2));
    for (p, n) in m.positions.iter().zip(&m.normals) {
        let d = Vec3::from(*p) - Vec3::from(c);
        assert!((d.length() - r).abs() < 1e-5);
        assert!((d / r - Vec3::from(*n)).length() < 1e-5);
    }
    for tri in m.indices.chunks_exact(3) {
        let cen = tri
            .iter()
            .map(|&i| Vec3::from(m.positions[i as usize]))
            .sum::<Vec3>()
            / 3.0;
        let f = face_normal(&m, tri);
        assert!(f.length() > 0.0);
        assert!((cen - Vec3::from(c)).dot(f) > 0.0);
    }
    // Close to the analytic volume 4/3·π·r³ (measured about the centre).
    let mut centred = m.clone();
    centred.transform([-1.0, 2.0, -0.5], [1.0; 3], 0.0);
    let v = signed_volume(&centred);
    let exact = 4.0 / 3.0 * PI * r * r * r;
    assert!((v - exact).abs() / exact < 0.05, "volume {v} vs {exact}");
}

#[test]
fn quad_and_cube_face_outwards() {
    let q = quad([0.0, 0.0, -3.0], 2.0, Material::default());
    q.validate().unwrap();
    for tri in q.indices.chunks_exact(3) {
        let f = face_normal(&q, tri);
        assert!(f.z > 0.0 && f.x == 0.0 && f.y == 0.0);
    }
    let (lo, hi) = mesh_bounds(&q);
    assert_eq!(
        (lo, hi),
        (Vec3::new(-2.0, -2.0, -3.0), Vec3::new(2.0, 2.0, -3.0))
    );

    let c = cube([0.0; 3], 0.5, Material::default());
    c.validate().unwrap();
    assert_eq!(c.indices.len(), 36);
    assert!((signed_volume(&c) - 1.0).abs() < 1e-5);
    for tri in c.indices.chunks_exact(3) {
        let f = face_normal(&c, tri).normalize();
        for &i in tri {
            assert!((f - Vec3::from(c.normals[i as usize])).length() < 1e-6);
        }
    }
}

#[test]
fn builtin_meshes_by_name() {
    for name in BUILTIN_MESHES {
        let m = builtin_mesh(name, Material::with_alpha([1.0, 0.0, 0.0], 0.5)).unwrap();
        m.validate().unwrap();
        assert!(m.is_transparent());
    }
    let q = builtin_mesh("quad", Material::default()).unwrap();
    let (lo, hi) = mesh_bounds(&q);
    assert_eq!(hi - lo, Vec3::new(1.0, 1.0, 0.0));
    let s = builtin_mesh("sphere", Material::default()).unwrap();
    assert!(s
        .positions
        .iter()
        .all(|p| (Vec3::from(*p).length() - 1.0).abs() < 1e-5));
    let err = builtin_mesh("dragon", Material::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("dragon") && err.contains("teapot") && err.contains("cube"),
        "{err}"
    );
}

#[test]
fn quad_stack_covers_the_view() {
    let layers = random_quad_layers(8, 7);
    let scene = quad_stack(&layers);
    scene.validate().unwrap();
    assert!(scene.lights.is_empty());
    assert_eq!(scene.meshes.len(), 8);
    let vp = scene.camera.view_projection(4.0);
    for (mesh, layer) in scene.meshes.iter().zip(&layers) {
        assert!(mesh.material.unlit);
        assert_eq!(mesh.material.base_color[3], layer.alpha);
        assert_eq!(mesh.material.alpha_mode, AlphaMode::Blend);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &mesh.positions {
            assert_eq!(p[2], layer.z);
            let clip = vp * Vec4::new(p[0], p[1], p[2], 1.0);
            assert!(clip.w > 0.0, "in front of the camera");
            let ndc = clip.truncate() / clip.w;
            lo = lo.min(ndc);
            hi = hi.max(ndc);
        }
        assert!(
            lo.x < -1.0 && lo.y < -1.0 && hi.x > 1.0 && hi.y > 1.0,
            "{lo} {hi}"
        );
        assert!(lo.z > 0.0 && hi.z < 1.0, "within the depth range");
    }
}

#[test]
fn random_quad_layers_are_deterministic_distinct_and_in_range() {
    let a = random_quad_layers(8, 42);
    let b = random_quad_layers(8, 42);
    let c = random_quad_layers(8, 43);
    let key = |l: &[QuadLayer]| {
        l.iter()
            .map(|q| (q.z, q.color, q.alpha))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&a), key(&b));
    assert_ne!(key(&a), key(&c));
    let mut zs: Vec<f32> = a.iter().map(|l| l.z).collect();
    zs.sort_by(f32::total_cmp);
    zs.dedup();
    assert_eq!(zs.len(), 8);
    assert_eq!((zs[0], zs[7]), (-20.0, -1.0));
    for l in &a {
        assert!(l.color.iter().all(|c| (0.0..=1.0).contains(c)));
        assert!((0.1..=0.9).contains(&l.alpha));
    }
    // Shuffled, not sorted by depth.
    let drawn: Vec<f32> = a.iter().map(|l| l.z).collect();
    assert!(drawn.windows(2).any(|w| w[0] < w[1]) && drawn.windows(2).any(|w| w[0] > w[1]));
    assert_eq!(random_quad_layers(1, 1).len(), 1);
    assert!(random_quad_layers(0, 1).is_empty());
}

#[test]
fn every_builtin_scene_builds_and_validates() {
    for (name, description) in BUILTIN_SCENES {
        assert!(!description.is_empty());
        let scene = builtin(name).unwrap();
        scene.validate().unwrap();
        // The GI scenes are opaque but `glass` (light through transparent panes), and so are
        // the shipped meshes, as their files are (the bench makes them transparent, as it does
        // any bare model); every other built-in exercises transparency.
        let opaque_gi_scene = scene.gi.is_some() && *name != "glass";
        let shipped = matches!(*name, "bunny" | "dragon");
        assert_eq!(
            scene.meshes.iter().any(Mesh::is_transparent),
            !opaque_gi_scene && !shipped,
            "{name}: transparency"
        );
        if *name != "quads" {
            assert!(!scene.lights.is_empty(), "{name} is lit");
        }
    }
    let spheres = builtin("spheres").unwrap();
    assert_eq!(spheres.meshes.len(), 32);
    for m in &spheres.meshes {
        assert!((0.3..=0.6).contains(&m.material.base_color[3]));
    }
    let quads = builtin("quads").unwrap();
    assert_eq!(quads.meshes.len(), 8);
    assert!(quads.meshes.iter().all(|m| m.material.unlit));
}

#[test]
fn unknown_scene_lists_the_builtins() {
    match builtin("nope") {
        Err(Error::UnknownScene { name, available }) => {
            assert_eq!(name, "nope");
            assert_eq!(
                available,
                "default, teapot, spheres, quads, mecha, cornell, thin-wall, moving, glass, bunny, dragon"
            );
        }
        other => panic!("expected UnknownScene, got {other:?}"),
    }
}

/// Screen rectangle (NDC) of a mesh's vertices.
fn screen_rect(scene: &Scene, m: &Mesh, aspect: f32) -> (f32, f32, f32, f32) {
    let vp = scene.camera.view_projection(aspect);
    let mut r = (
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    );
    for p in &m.positions {
        let c = vp * Vec4::new(p[0], p[1], p[2], 1.0);
        let (x, y) = (c.x / c.w, c.y / c.w);
        r = (r.0.min(x), r.1.min(y), r.2.max(x), r.3.max(y));
    }
    r
}

#[test]
fn default_scene_teapots_overlap_on_screen_and_fit_the_view() {
    let scene = builtin("default").unwrap();
    let floor = &scene.meshes[0];
    assert!(!floor.is_transparent());
    assert!(floor
        .normals
        .iter()
        .all(|n| (Vec3::from(*n) - Vec3::Y).length() < 1e-6));
    assert!(floor
        .indices
        .chunks_exact(3)
        .all(|t| face_normal(floor, t).y > 0.0));
    let teapots: Vec<&Mesh> = scene
        .meshes
        .iter()
        .filter(|m| m.name.starts_with("teapot"))
        .collect();
    assert_eq!(teapots.len(), 3);
    for aspect in [1.0, 16.0 / 9.0] {
        let rects: Vec<_> = teapots
            .iter()
            .map(|m| screen_rect(&scene, m, aspect))
            .collect();
        for r in &rects {
            assert!(
                r.0 > -1.0 && r.1 > -1.0 && r.2 < 1.0 && r.3 < 1.0,
                "in view at {aspect}: {r:?}"
            );
        }
        let overlap = |a: &(f32, f32, f32, f32), b: &(f32, f32, f32, f32)| {
            (a.2.min(b.2) - a.0.max(b.0)).max(0.0) * (a.3.min(b.3) - a.1.max(b.1)).max(0.0)
        };
        assert!(
            overlap(&rects[0], &rects[1]) > 0.01,
            "red and green overlap"
        );
        assert!(
            overlap(&rects[1], &rects[2]) > 0.01,
            "green and blue overlap"
        );
    }
    for t in &teapots {
        assert!(t.is_transparent());
        let (lo, _) = mesh_bounds(t);
        assert!(lo.y.abs() < 1e-5, "stands on the floor");
    }
}

#[test]
fn the_light_and_the_block_move_and_time_zero_is_the_default() {
    let a = builtin_at("moving", 0.0).unwrap();
    let b = builtin_at("moving", 1.25).unwrap();
    a.validate().unwrap();
    b.validate().unwrap();
    assert_ne!(a.lights, b.lights);
    assert_ne!(a.meshes[3].positions, b.meshes[3].positions);
    assert_eq!(a.meshes[0], b.meshes[0], "the floor stays");
    let c = builtin("moving").unwrap();
    assert_eq!(a.lights, c.lights);
    assert_eq!(moving(f32::NAN).lights, a.lights);
    // The block stays on the floor and inside it; the light above the floor, aimed at it.
    for t in [0.0, 0.7, 2.1, 3.3, 7.9] {
        let s = moving(t);
        let (min, max) = crate::scene::bounds(s.meshes[3].positions.iter()).unwrap();
        assert!(
            min[1].abs() < 1e-5 && min[0] > -2.5 && max[0] < 2.5,
            "{min:?} {max:?}"
        );
        let Light::Spot { position, .. } = s.lights[0] else {
            panic!("a spot light");
        };
        assert!(position[1] > 3.0);
    }
    // Static scenes ignore time.
    let x = builtin_at("cornell", 0.0).unwrap();
    let y = builtin_at("cornell", 5.0).unwrap();
    assert_eq!(x.meshes, y.meshes);
}

/// The shipped benchmark meshes hold what `../shared/assets/README.md` says the Stanford OBJs
/// hold (69,451 and 100,000 triangles), welded (every vertex used, none repeated), under the
/// 2 MiB each may weigh, and load without a warning.
#[test]
fn the_shipped_meshes_are_the_benchmark_models() {
    assert_eq!(super::shipped::SHIPPED.len(), 2);
    for ((name, triangles), (shipped, file)) in [("bunny", 69_451), ("dragon", 100_000)]
        .into_iter()
        .zip(super::shipped::SHIPPED)
    {
        assert_eq!(name, shipped);
        let bytes = file.len();
        let (scene, warnings) = crate::scene::warnings::collect_warnings(|| builtin(name));
        let scene = scene.expect("shipped mesh");
        assert!(warnings.is_empty(), "{name}: {warnings:?}");
        let [mesh] = scene.meshes.as_slice() else {
            panic!("{name}: one mesh");
        };
        assert_eq!(mesh.indices.len(), 3 * triangles, "{name}");
        let mut used = vec![false; mesh.positions.len()];
        for &i in &mesh.indices {
            used[i as usize] = true;
        }
        assert!(used.iter().all(|&u| u), "{name}: an unused vertex");
        let distinct: std::collections::HashSet<[u32; 3]> =
            mesh.positions.iter().map(|p| p.map(f32::to_bits)).collect();
        assert_eq!(
            distinct.len(),
            mesh.positions.len(),
            "{name}: repeated vertices"
        );
        assert!(bytes < 2 << 20, "{name}: {bytes} bytes");
        assert_eq!(
            mesh.normals.len(),
            mesh.positions.len(),
            "{name}: normals computed"
        );
    }
}
