use super::*;
use crate::scene::mesh::Material;
use crate::scene::procedural::{sphere, teapot};

fn counts(p: &Proxies) -> (u64, u64) {
    (p.source_triangles(), p.triangle_count())
}

fn bounds(tris: &[Triangle]) -> (Vec3, Vec3) {
    tris.iter().flatten().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

#[test]
fn targets_are_exact_under_budget_and_bounded_over_it() {
    assert_eq!(proxy_targets(&[10, 20, 30], 60), vec![10, 20, 30]);
    // 1,000 + 100 + 5 over a budget of 500: the 5-triangle mesh is under the minimum (exact),
    // the others share the rest in proportion.
    let t = proxy_targets(&[1000, 100, 5], 500);
    assert_eq!(t[2], 5);
    assert!(t[0] < 1000 && t[1] < 100, "{t:?}");
    assert!(t[0] > 8 * t[1], "{t:?}");
    // A mesh at or under the minimum is kept exact and what it uses is taken from the others.
    let t = proxy_targets(&[100_000, 12], 1000);
    assert_eq!(t, vec![988, 12]);
    // Many meshes with tiny shares: each keeps the minimum; the bound holds exactly.
    let many = vec![5_000u32; 400];
    let t = proxy_targets(&many, 1000);
    assert!(t.iter().all(|&x| x == MIN_PROXY_TRIANGLES), "{t:?}");
    let sum: u64 = t.iter().map(|&x| u64::from(x)).sum();
    assert!(sum <= budget_bound(1000, 400), "{sum}");
    for budget in [1, 7, 100, 4096, 8192, 100_000] {
        let counts = [3, 12, 13, 500, 4096, 65_536, 1, 838_000];
        let t = proxy_targets(&counts, budget);
        let sum: u64 = t.iter().map(|&x| u64::from(x)).sum();
        assert!(sum <= budget_bound(budget, counts.len()), "{budget}: {sum}");
        assert!(t.iter().zip(&counts).all(|(t, c)| t <= c), "{t:?}");
    }
}

/// Teapot at 24 subdivisions (36,672 triangles) and a 256 × 128 sphere (65,024 triangles)
/// under a 3,000-triangle budget: the simplifier reaches every target, so the proxies sum to at
/// most the budget plus the per-mesh minimums (measured: 2,999 of the 3,024 allowed).
#[test]
fn the_budget_is_respected_on_the_teapot_and_a_dense_sphere() {
    let pot = teapot(24, Material::default());
    let ball = sphere([8.0, 1.0, 0.0], 1.5, 256, 128, Material::default());
    let budget = 3000;
    let proxies = blocker_proxies(&[&pot, &ball], budget);
    let (source, kept) = counts(&proxies);
    let full = |m: &Mesh| (m.indices.len() / 3) as u64;
    assert_eq!(source, full(&pot) + full(&ball));
    eprintln!(
        "teapot + sphere: {source} triangles -> {kept} (bound {})",
        budget_bound(budget, 2)
    );
    assert!(
        kept <= budget_bound(budget, 2),
        "{kept} > {}",
        budget_bound(budget, 2)
    );
    assert_eq!(proxies.over_target(), 0, "{:?}", proxies.meshes);
    assert!(proxies.target_triangles() <= budget_bound(budget, 2));
    // Each proxy has a real share of the budget (not collapsed to nothing) and keeps its mesh's
    // shape: its bounds within 3 % of the mesh's diagonal.
    for (m, mesh) in proxies.meshes.iter().zip([&pot, &ball]) {
        assert!(m.triangles * 2 >= m.target, "{m:?}");
        assert!(m.error < 0.05, "{m:?}");
        let mut full = Vec::new();
        push_triangles(&mut full, &mesh.positions, &mesh.indices);
        let (lo, hi) = bounds(&full);
        let start: usize = proxies
            .meshes
            .iter()
            .take_while(|x| !std::ptr::eq(*x, m))
            .map(|x| x.triangles as usize)
            .sum();
        let (plo, phi) = bounds(&proxies.triangles[start..start + m.triangles as usize]);
        let diag = (hi - lo).length();
        assert!(
            (plo - lo).abs().max_element() < 0.03 * diag,
            "{plo} vs {lo}"
        );
        assert!(
            (phi - hi).abs().max_element() < 0.03 * diag,
            "{phi} vs {hi}"
        );
    }
    // One mesh alone, at the default budget.
    let big = teapot(40, Material::default()); // 102,400 triangles
    let p = blocker_proxies(&[&big], DEFAULT_BLOCKER_BUDGET);
    assert!(p.triangle_count() <= budget_bound(DEFAULT_BLOCKER_BUDGET, 1));
    assert!(p.triangle_count() > u64::from(DEFAULT_BLOCKER_BUDGET) / 2);
}

#[test]
fn a_mesh_under_its_share_is_unchanged_bit_for_bit() {
    let bits = |t: &[Triangle]| -> Vec<u32> {
        t.iter()
            .flatten()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect()
    };
    let exact = |m: &Mesh| {
        let mut out = Vec::new();
        push_triangles(&mut out, &m.positions, &m.indices);
        out
    };
    // A scene under the budget: every mesh exact, the whole list bit for bit.
    let small = teapot(4, Material::default());
    let ball = sphere([8.0, 1.0, 0.0], 1.5, 32, 16, Material::default());
    let p = blocker_proxies(&[&small, &ball], DEFAULT_BLOCKER_BUDGET);
    assert!(p.meshes.iter().all(MeshProxy::is_exact));
    let mut both = exact(&small);
    both.extend(exact(&ball));
    assert_eq!(bits(&p.triangles), bits(&both));
    // A 12-triangle cube beside a dense sphere over the budget: the cube is kept as it is, the
    // sphere is simplified.
    let cube = crate::scene::procedural::cube([0.0; 3], 1.0, Material::default());
    let dense = sphere([8.0, 1.0, 0.0], 1.5, 256, 128, Material::default());
    let p = blocker_proxies(&[&dense, &cube], 2000);
    assert!(
        !p.meshes[0].is_exact() && p.meshes[1].is_exact(),
        "{:?}",
        p.meshes
    );
    let start = p.meshes[0].triangles as usize;
    assert_eq!(bits(&p.triangles[start..]), bits(&exact(&cube)));
}

#[test]
fn the_cache_simplifies_only_meshes_whose_triangles_change() {
    let pot = teapot(16, Material::default());
    let ball = sphere([8.0, 1.0, 0.0], 1.5, 128, 64, Material::default());
    let mut cache = ProxyCache::new();
    let first = cache.build(&[&pot, &ball], 2000);
    assert_eq!(cache.simplifications(), 2);
    // The same scene uploaded again (an animated scene's static frame): nothing is simplified.
    for _ in 0..5 {
        assert_eq!(cache.build(&[&pot, &ball], 2000), first);
    }
    assert_eq!(cache.simplifications(), 2);
    // The sphere moves (same triangles, new positions): not simplified again, and its proxy
    // follows it exactly.
    let mut moved = ball.clone();
    for p in &mut moved.positions {
        p[1] += 2.0;
    }
    let second = cache.build(&[&pot, &moved], 2000);
    assert_eq!(cache.simplifications(), 2);
    let pot_tris = first.meshes[0].triangles as usize;
    assert_eq!(second.triangles[..pot_tris], first.triangles[..pot_tris]);
    for (a, b) in first.triangles[pot_tris..]
        .iter()
        .zip(&second.triangles[pot_tris..])
    {
        for k in 0..3 {
            assert_eq!(b[k], a[k] + Vec3::new(0.0, 2.0, 0.0));
        }
    }
    // A new budget or a mesh with new triangles is simplified again, once.
    let finer = sphere([8.0, 1.0, 0.0], 1.5, 160, 64, Material::default());
    cache.build(&[&pot, &finer], 2000);
    assert_eq!(
        cache.simplifications(),
        4,
        "the shares changed with the counts"
    );
    cache.build(&[&pot, &finer], 2000);
    assert_eq!(cache.simplifications(), 4);
    cache.build(&[&pot, &finer], 3000);
    assert_eq!(cache.simplifications(), 6);
}

#[test]
fn out_of_range_triangles_are_dropped_and_hashes_see_every_index() {
    let positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let (kept, err) = simplify_mesh(&positions, &[0, 1, 2, 0, 1, 9], 10);
    assert_eq!((kept, err), (vec![0, 1, 2], 0.0));
    assert_ne!(topology_hash(&[0, 1, 2]), topology_hash(&[0, 2, 1]));
    assert_ne!(topology_hash(&[0, 1, 2]), topology_hash(&[0, 1, 2, 0]));
}

#[test]
fn the_cache_gives_each_simplified_proxy_as_indices_into_its_mesh() {
    let cube = crate::scene::procedural::cube([0.0; 3], 1.0, Material::default());
    let dense = sphere([8.0, 1.0, 0.0], 1.5, 256, 128, Material::default());
    let mut cache = ProxyCache::new();
    let p = cache.build(&[&dense, &cube], 2000);
    assert!(cache.simplified_indices(1).is_none(), "the cube is exact");
    assert!(cache.simplified_indices(2).is_none(), "no third mesh");
    let indices = cache
        .simplified_indices(0)
        .expect("the sphere is simplified");
    assert_eq!(indices.len(), 3 * p.meshes[0].triangles as usize);
    // The proxy's triangles are those indices into the sphere's own vertices.
    let mut again = Vec::new();
    push_triangles(&mut again, &dense.positions, indices);
    assert_eq!(again, p.triangles[..p.meshes[0].triangles as usize]);
}
