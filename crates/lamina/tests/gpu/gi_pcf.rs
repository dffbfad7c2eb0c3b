//! Filtered direct shadows (percentage-closer filtering, Reeves, Salesin & Cook, "Rendering
//! Antialiased Shadows with Depth Maps", SIGGRAPH 1987: `GiSettings::shadow_filter` k, k × k
//! bilinear taps one shadow-map texel apart, each texel lit or not by the surface the RSM saw
//! there, `gi/shadow_filter.wgsl`) against closed forms, not against images the code wrote.
//!
//! Scene: a floor at y = 0 and, 0.8 above it, a plate whose one edge in view is the straight
//! line x = 0 (the plate runs to x = 3 and past the floor in z), lit by a directional, a spot
//! or a point light that lies in the plane z = 0. Each light's map then sees the edge along one
//! of its axes (the directional and spot maps' u axis is world −z, so the edge is a line of
//! constant v; the point light's −Y cube face has u = −x, so the edge is a line of constant u).
//! For a receiver whose offset point (1.5 texels along the normal, as `composite.wgsl` takes it)
//! lies `s` texels across that axis, the bilinear compare of one tap is the linear
//! interpolation between the texel centres on either side of the map's edge `E` (the boundary
//! between the last texel whose centre sees the plate and the first that sees the floor), and
//! the mean of k taps one texel apart is the ramp
//!
//! ```text
//! V(s) = clamp(1/2 + σ (s − E) / k, 0, 1)
//! ```
//!
//! with `σ` = ±1 the lit side. So the penumbra is linear, k texels wide, and crosses 1/2 at `E`,
//! which lies within half a texel of the geometric edge's projection. On the floor a directional
//! light's texel of height `h` covers `h / cos θ` along x (θ the light's angle from the
//! vertical), so the penumbra is `k h / cos θ` wide there.
//!
//! Each case renders the filter-k image and the filter-1 (hard) image: away from the penumbra
//! they must be byte-identical. Two more tests light a bare floor at grazing angles, where
//! taps compared against the receiver's depth would shadow it, and a floor behind a wall that
//! stands on its edge, where a filter that looks past the wall's foot would light it.

use crate::common;

use common::{context, linear, output_dir, settings};
use glam::{Mat4, Vec3};
use lamina_core::gi::{
    cube_face, light_radiance_at, light_views, GiMode, GiSettings, LightProjection, ProjectionKind,
    CUBE_FACES,
};
use lamina_core::reference::indirect::cpu_receivers;
use lamina_core::scene::procedural::{parallelogram, quad};
use lamina_core::scene::{Camera, Light, Material, Scene};

const SIZE: u32 = 96;
/// A small map, so that a penumbra of k texels covers many pixels.
const RSM: u32 = 48;
/// The plate's height and its edge's x.
const PLATE_Y: f32 = 0.8;
const EDGE_X: f32 = 0.0;
/// Light from the light's side of the plate: the directional light's slope along −x.
const SLOPE: f32 = 0.6;

fn scene(light: Light) -> Scene {
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8, 0.7, 0.6], 1.0));
    floor.transform_by(&Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    let plate = parallelogram(
        "plate",
        [EDGE_X, PLATE_Y, -3.0],
        [0.0, 0.0, 6.0],
        [3.0, 0.0, 0.0],
        Material::with_alpha([0.3, 0.6, 0.9], 1.0),
    );
    Scene {
        // Below the plate, so that the floor's shadow under it is in view.
        camera: Camera {
            eye: [-0.5, 0.55, 3.0],
            target: [-0.5, 0.2, -0.5],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 70.0,
            near: 0.1,
            far: 30.0,
        },
        meshes: vec![floor, plate],
        lights: vec![light],
        background: [0.0; 3],
        gi: None,
    }
}

fn directional() -> Light {
    Light::Directional {
        direction: [-SLOPE, -1.0, 0.0],
        color: [1.0; 3],
        intensity: 0.9,
    }
}

fn spot() -> Light {
    Light::Spot {
        position: [0.9, 2.2, 0.0],
        direction: [-0.5, -1.0, 0.0],
        color: [1.0; 3],
        intensity: 6.0,
        cone_degrees: 55.0,
    }
}

fn point() -> Light {
    Light::Point {
        position: [0.6, 2.0, 0.0],
        color: [1.0; 3],
        intensity: 5.0,
    }
}

/// The `direct` view of `scene` with filter `k`, as sRGB8 RGBA.
fn render(ctx: &lamina::gpu::Context, scene: &Scene, k: u32) -> Vec<u8> {
    let gi = GiSettings {
        mode: GiMode::Indirect,
        rsm_size: RSM,
        kernel: 8,
        grid: 8,
        shadow_filter: k,
        ..GiSettings::default()
    };
    let s = settings(SIZE, SIZE);
    let (out, _) = common::gi_view(
        ctx,
        scene,
        gi,
        lamina_core::gi::OutputView::Direct,
        (s.width, s.height),
    );
    out.rgba8
}

/// Where the plate's edge lies in the light's map: the map (a point light's −Y face), the map
/// axis across the edge, the lit side `σ`, and the edge's projection `s_e` in texels.
struct Edge {
    projection: LightProjection,
    /// Every view of the light (six cube faces for a point light).
    views: Vec<Option<LightProjection>>,
    /// Some(face) for a point light: only receivers in that face are measured.
    face: Option<usize>,
    axis: usize,
    sigma: f32,
    s_edge: f32,
}

impl Edge {
    fn new(scene: &Scene) -> Self {
        let points = scene.meshes.iter().flat_map(|m| m.positions.iter());
        let (min, max) = lamina_core::scene::bounds(points).expect("bounds");
        let light = &scene.lights[0];
        let views = light_views(light, min, max);
        let face = matches!(light, Light::Point { .. }).then_some(3);
        if let Some(f) = face {
            assert_eq!(CUBE_FACES[f].0, [0.0, -1.0, 0.0], "face 3 looks down");
        }
        let projection = views[face.unwrap_or(0)].expect("the light sees the scene");
        let views = views.clone();
        let uv = |p: Vec3| {
            projection
                .rsm_uv(p.into())
                .unwrap_or_else(|| panic!("{p} outside the map"))
        };
        let (a, b) = (
            uv(Vec3::new(EDGE_X, PLATE_Y, -0.5)),
            uv(Vec3::new(EDGE_X, PLATE_Y, 0.5)),
        );
        // The axis across the edge: the one along which its two points agree.
        let axis = usize::from((a[0] - b[0]).abs() > (a[1] - b[1]).abs());
        assert!(
            (a[axis] - b[axis]).abs() * RSM as f32 <= 1e-3,
            "the edge is not along a map axis: {a:?} {b:?}"
        );
        let s_edge = a[axis] * RSM as f32;
        let inside = uv(Vec3::new(EDGE_X + 0.3, PLATE_Y, 0.0))[axis] * RSM as f32;
        let sigma = if inside < s_edge { 1.0 } else { -1.0 };
        Self {
            projection,
            views,
            face,
            axis,
            sigma,
            s_edge,
        }
    }

    /// `E`: the boundary between the texels whose centres see the plate and those that see
    /// the floor, in the lit side's direction.
    fn map_edge(&self) -> f32 {
        (self.sigma * self.s_edge + 0.5).floor()
    }

    /// How far `p`'s offset point (`p` of normal `n`) lies from the plate edge's projection in
    /// the map that its shadow test reads (a point light's face by `cube_face`), in texels of
    /// that map; `None` where that map does not see the edge or the point.
    fn texels_from_edge(&self, light: &Light, p: Vec3, n: Vec3) -> Option<f32> {
        let offset = offset_point(light, &self.projection, p, n);
        let layer = match light {
            Light::Point { position, .. } => cube_face(offset - Vec3::from(*position)),
            _ => 0,
        };
        let view = self.views[layer]?;
        let texels = |q: Vec3| {
            let c = view.view_proj * q.extend(1.0);
            (c.w > 1e-3).then(|| glam::Vec2::new(c.x, -c.y) / c.w * (0.5 * RSM as f32))
        };
        // Two points of the edge's line in front of the light give its projection.
        let on_edge: Vec<glam::Vec2> = [-3.0, -1.5, -0.5, 0.5, 1.5, 3.0]
            .into_iter()
            .filter_map(|z| texels(Vec3::new(EDGE_X, PLATE_Y, z)))
            .collect();
        let (&a, &b) = (on_edge.first()?, on_edge.last()?);
        let d = (b - a).normalize_or_zero();
        let q = texels(offset)? - a;
        Some((q - d * q.dot(d)).length())
    }

    /// The lit-side coordinate `σ s` of `p`'s offset point in texels (`p` of normal `n`),
    /// where it lies in the map (and in the face), and whether the whole footprint of `k`
    /// taps lies in the map and on the floor. (Past the floor's front and back edges the map
    /// sees nothing, which counts as shadow for a point in shadow, `composite.rs`; the ramp
    /// `V(s)` is that of a floor that goes on under the footprint.)
    fn coordinate(&self, light: &Light, p: Vec3, n: Vec3, k: u32) -> Option<(f32, bool)> {
        let offset = offset_point(light, &self.projection, p, n);
        if let (Some(f), Light::Point { position, .. }) = (self.face, light) {
            if cube_face(offset - Vec3::from(*position)) != f {
                return None;
            }
        }
        let uv = self.projection.rsm_uv(offset.into())?;
        let reach = k as f32 * 0.5 + 1.0;
        let margin = reach / RSM as f32;
        let in_map = uv.iter().all(|&u| u >= margin && u <= 1.0 - margin);
        let along = 1 - self.axis;
        let on_floor = [-2.0, 2.0].into_iter().all(|z| {
            self.projection
                .rsm_uv([p.x, 0.0, z])
                .is_none_or(|e| (e[along] - uv[along]).abs() * RSM as f32 >= reach + 0.5)
        });
        Some((self.sigma * uv[self.axis] * RSM as f32, in_map && on_floor))
    }
}

/// The shadow test's point: `p` moved 1.5 texels along `n`, a texel's world size taken at
/// `p`'s distance for perspective maps (`GiShade::shadow.x`, `rsm::rsm_views`).
fn offset_point(light: &Light, projection: &LightProjection, p: Vec3, n: Vec3) -> Vec3 {
    let texel = match (projection.kind, light) {
        (ProjectionKind::Orthographic { width, height }, _) => width.max(height) / RSM as f32,
        (ProjectionKind::Perspective { fov }, Light::Spot { position, .. })
        | (ProjectionKind::Perspective { fov }, Light::Point { position, .. }) => {
            2.0 * (fov * 0.5).tan() / RSM as f32 * p.distance(Vec3::from(*position))
        }
        (ProjectionKind::Perspective { .. }, Light::Directional { .. }) => unreachable!(),
    };
    p + n * (1.5 * texel)
}

/// One floor pixel of the ramp measurement.
struct Sample {
    /// The lit-side map coordinate of its offset point, texels.
    s: f32,
    /// World x of the receiver.
    x: f32,
    /// Visibility read from the image: GPU light over the unshadowed closed form.
    v: f32,
}

/// What one light and filter measured.
struct Ramp {
    samples: Vec<Sample>,
    /// Largest |V − V(s)| over every measured floor pixel.
    max_error: f32,
    /// Pixels compared between filter k and filter 1 away from the penumbra, and how many
    /// differ in any byte; of the compared, how many are lit and how many shadowed.
    far_compared: usize,
    far_differ: usize,
    far_lit: usize,
    far_dark: usize,
}

/// Renders `scene` with filters 1 and `k` and measures the penumbra of its one light.
fn measure(name: &str, scene: &Scene, k: u32) -> Ramp {
    let light = &scene.lights[0];
    let edge = Edge::new(scene);
    let map_edge = edge.map_edge();
    let ctx = context();
    let hard = render(&ctx, scene, 1);
    let soft = render(&ctx, scene, k);
    for (suffix, data) in [("hard", &hard), ("soft", &soft)] {
        let path = output_dir().join(format!("{name}.{suffix}.png"));
        lamina::image::write_png(&path, SIZE, SIZE, data).expect("write test image");
    }
    let gpu = linear(&soft);
    let receivers = cpu_receivers(scene, &scene.camera, SIZE, SIZE);
    let mut ramp = Ramp {
        samples: Vec::new(),
        max_error: 0.0,
        far_compared: 0,
        far_differ: 0,
        far_lit: 0,
        far_dark: 0,
    };
    for (i, r) in receivers.iter().enumerate() {
        let Some(r) = r else { continue };
        let coordinate = edge.coordinate(light, r.position, r.normal, k);
        let on_floor = r.position.y.abs() < 1e-4;
        // Away from the edge's projection by more than the footprint's half diagonal, a texel
        // of bilinear reach and one more (the map's stair step), or where the map read does
        // not see the edge (the scene has no other shadow edge in view), the filtered image
        // equals the hard one.
        let reach = 0.5 * std::f32::consts::SQRT_2 * k as f32 + 2.0;
        let far = edge
            .texels_from_edge(light, r.position, r.normal)
            .is_none_or(|d| d > reach);
        if far {
            ramp.far_compared += 1;
            let bytes = |img: &[u8]| img[4 * i..4 * i + 4].to_vec();
            ramp.far_differ += usize::from(bytes(&hard) != bytes(&soft));
            let lum: u32 = hard[4 * i..4 * i + 3].iter().map(|&b| u32::from(b)).sum();
            if lum > 30 {
                ramp.far_lit += 1;
            } else if lum == 0 && on_floor {
                ramp.far_dark += 1;
            }
        }
        // The ramp: floor pixels whose footprint lies in the map.
        let Some((s, true)) = coordinate.filter(|_| on_floor) else {
            continue;
        };
        let to_light = match *light {
            Light::Directional { direction, .. } => -Vec3::from(direction).normalize(),
            Light::Point { position, .. } | Light::Spot { position, .. } => {
                (Vec3::from(position) - r.position).normalize()
            }
        };
        let radiance = Vec3::from(light_radiance_at(light, r.position.into()));
        let unshadowed = r.albedo * radiance * r.normal.dot(to_light).max(0.0);
        let sum = |c: Vec3| c.x + c.y + c.z;
        if sum(unshadowed) < 0.3 || unshadowed.max_element() > 0.95 {
            continue;
        }
        let v = sum(Vec3::from(gpu[i])) / sum(unshadowed);
        let expected = (0.5 + (s - map_edge) / k as f32).clamp(0.0, 1.0);
        ramp.max_error = ramp.max_error.max((v - expected).abs());
        ramp.samples.push(Sample {
            s,
            x: r.position.x,
            v,
        });
    }
    ramp
}

/// The least-squares line `v = a + b t` through the ramp's inner part (expected 0.1 < V <
/// 0.9) with `t` the sample's `key`: `(a, b)`.
fn fit(samples: &[Sample], map_edge: f32, k: u32, key: impl Fn(&Sample) -> f32) -> (f64, f64) {
    let inner: Vec<(f64, f64)> = samples
        .iter()
        .filter(|p| ((p.s - map_edge) / k as f32).abs() < 0.4)
        .map(|p| (f64::from(key(p)), f64::from(p.v)))
        .collect();
    let n = inner.len() as f64;
    assert!(n >= 20.0, "only {n} pixels in the penumbra");
    let (mt, mv) = (
        inner.iter().map(|p| p.0).sum::<f64>() / n,
        inner.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let stt: f64 = inner.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let stv: f64 = inner.iter().map(|p| (p.0 - mt) * (p.1 - mv)).sum();
    let b = stv / stt;
    (mv - b * mt, b)
}

/// The checks shared by every light: the filter-1 image is untouched away from the penumbra,
/// every floor pixel follows `V(s)`, the ramp is monotonic, k texels wide, and crosses 1/2 at
/// the map's edge. Returns the measured width in texels.
fn check(name: &str, scene: &Scene, k: u32) -> (Ramp, f64) {
    let m = measure(name, scene, k);
    let edge = Edge::new(scene);
    let map_edge = edge.map_edge();
    let where_ = output_dir().join(format!("{name}.soft.png"));
    let (a, b) = fit(&m.samples, map_edge, k, |p| p.s);
    let width = 1.0 / b;
    let half = (0.5 - a) / b;
    let mut sorted: Vec<&Sample> = m.samples.iter().collect();
    sorted.sort_by(|p, q| p.s.total_cmp(&q.s));
    let drop = sorted
        .windows(2)
        .map(|w| w[0].v - w[1].v)
        .fold(0.0f32, f32::max);
    let penumbra = m
        .samples
        .iter()
        .filter(|p| p.v > 0.02 && p.v < 0.98)
        .count();
    eprintln!(
        "{name} k {k}: {} floor pixels, {penumbra} in the penumbra; max |V − V(s)| {:.4}; \
         width {width:.3} texels; V = 1/2 at {:+.3} texels from E (E − s_e {:+.3}); largest \
         drop {drop:.4}; far from it {} pixels compared ({} lit, {} dark), {} differ",
        m.samples.len(),
        m.max_error,
        half - f64::from(map_edge),
        map_edge - edge.sigma * edge.s_edge,
        m.far_compared,
        m.far_lit,
        m.far_dark,
        m.far_differ
    );
    assert!(
        m.far_lit >= 200 && m.far_dark >= 150,
        "{name}: the scene lacks lit ({}) or shadowed ({}) floor away from the edge",
        m.far_lit,
        m.far_dark
    );
    assert_eq!(
        m.far_differ,
        0,
        "{name}: filter {k} changed pixels away from the penumbra (see {})",
        where_.display()
    );
    // Bounds: 1.5× the worst measured over the three lights and two hosts (max |V − V(s)|
    // 0.0086, drop 0.0092, width 0.3 % off, V = 1/2 within 0.003 texels of the map's edge).
    assert!(
        m.max_error <= 0.013,
        "{name}: V off the closed-form ramp by {} (see {})",
        m.max_error,
        where_.display()
    );
    assert!(
        drop <= 0.014,
        "{name}: the penumbra is not monotonic (drop {drop})"
    );
    assert!(
        (width - f64::from(k)).abs() <= 0.005 * f64::from(k),
        "{name}: penumbra {width:.3} texels wide, not {k}"
    );
    assert!(
        (half - f64::from(map_edge)).abs() <= 0.005,
        "{name}: V = 1/2 at {half:.3}, not at the map's edge {map_edge}"
    );
    assert!(
        (half - f64::from(edge.sigma * edge.s_edge)).abs() <= 0.6,
        "{name}: V = 1/2 at {half:.3}, more than half a texel from the edge's projection"
    );
    (m, width)
}

/// A directional light at θ = atan 0.6 from the vertical. Measured on lavapipe (96², RSM 48²),
/// k = 3 / 5: max |V − V(s)| 0.0063 / 0.0054 over 2540 / 2532 floor pixels (365 / 608 in the
/// penumbra); width 3.007 / 5.013 texels, on the floor 0.3434 / 0.5724 against the closed form
/// 0.3426 / 0.5709; V = 1/2 at E + 0.002 / 0.003 texels (E − s_e = −0.481); no drop in s order;
/// away from the penumbra 1702 / 1295 pixels compared, none changed. Bounds: none changed;
/// every floor pixel within 0.03 of `V(s)`; no drop above 0.015; width k ± 5 % in texels and,
/// along the floor, `k h √(1 + 0.6²)` ± 5 % (`h` the map's window height over 48); V = 1/2
/// within 0.1 texel of E and 0.6 of the edge's projection.
#[test]
fn a_directional_penumbra_is_k_texels_wide_on_the_floor() {
    let scene = scene(directional());
    let edge = Edge::new(&scene);
    let ProjectionKind::Orthographic { height, .. } = edge.projection.kind else {
        panic!("a directional map is orthographic");
    };
    assert_eq!(edge.axis, 1, "the edge is a line of constant v");
    for k in [3, 5] {
        let name = format!("gi_pcf_directional_k{k}");
        let (m, _) = check(&name, &scene, k);
        let (_, b) = fit(&m.samples, edge.map_edge(), k, |p| p.x);
        let on_floor = 1.0 / b.abs();
        let expected =
            f64::from(k) * f64::from(height / RSM as f32) * f64::from(1.0 + SLOPE * SLOPE).sqrt();
        eprintln!("{name}: {on_floor:.4} world units along the floor, closed form {expected:.4}");
        assert!(
            // Measured 0.23 % and 0.26 % off; bound 1.5× that.
            (on_floor / expected - 1.0).abs() <= 0.004,
            "{name}: the penumbra is {on_floor:.4} wide on the floor, not {expected:.4}"
        );
    }
}

/// A spot light (perspective map). Measured, k = 3 / 5: max |V − V(s)| 0.0086 / 0.0086; width
/// 3.006 / 5.012 texels; V = 1/2 at E + 0.001 / 0.001 (E − s_e = +0.183); largest drop in s
/// order 0.011 (sRGB rounding); 1290 / 786 pixels away from the penumbra, none changed. Bounds
/// as for the directional light, in map texels.
#[test]
fn a_spot_penumbra_is_k_texels_wide() {
    let scene = scene(spot());
    for k in [3, 5] {
        check(&format!("gi_pcf_spot_k{k}"), &scene, k);
    }
}

/// A point light: the floor under it is in the cube's −Y face, the floor beyond x = −1.4 in
/// the −X face. The ramp is measured in the −Y face; the identity away from the penumbra is
/// checked over the whole frame, the seam between the faces included (each face's taps are
/// clamped to it). Measured, k = 3 / 5: max |V − V(s)| 0.0078 / 0.0075; width 3.009 / 5.010
/// texels; V = 1/2 at E + 0.002 / 0.003; largest drop 0.0077; 2079 / 1796 pixels away from the
/// penumbra (the face seam among them), none changed. Bounds as for the directional light, in
/// the face's texels.
#[test]
fn a_point_penumbra_is_k_texels_wide_in_its_cube_face() {
    let scene = scene(point());
    for k in [3, 5] {
        check(&format!("gi_pcf_point_k{k}"), &scene, k);
    }
}

/// No self-shadowing however wide the filter: a bare floor lit at grazing angles (a
/// directional light 75° and 82° from the vertical, a spot light 0.8 above the floor's edge,
/// 51°–81° across it) renders byte-identical with filter 7 and filter 1. A 7 × 7 bilinear
/// footprint reaches 4 texels from the point, where a floor at 75° lies `4 tan 75°` = 15
/// texels of depth nearer the light than the point; the 1.5-texel normal offset alone covers
/// about `1.5 / cos 75°` = 5.8 of them, and each tap's receiver-plane depth covers the rest.
/// Measured on lavapipe: identical in every case; with every texel compared against the
/// receiver's plane (the own-surface and lit-side rules of `texel_light` off), 6163 of the 75°
/// floor's pixels darken. The spot's cone is 45°: with a 70° cone a 48² map's texel is so wide
/// (0.53 m at 4.7 m) that its far floor is a texel's reach from the map's edge.
#[test]
fn a_steep_receiver_is_not_shadowed_by_a_wide_filter() {
    let ctx = context();
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8, 0.7, 0.6], 1.0));
    floor.transform_by(&Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    // A wall beyond the floor, edge-on to the lights (it neither shadows nor is lit), so that
    // the directional map's window is as tall as it is wide, not squeezed onto the floor.
    let backdrop = parallelogram(
        "backdrop",
        [-2.0, 0.0, -3.0],
        [4.0, 0.0, 0.0],
        [0.0, 4.0, 0.0],
        Material::with_alpha([0.5; 3], 1.0),
    );
    let grazing = |degrees: f32| Light::Directional {
        direction: [-degrees.to_radians().tan(), -1.0, 0.0],
        color: [1.0; 3],
        intensity: 0.6 / degrees.to_radians().cos(),
    };
    let lights = [
        ("directional 75°", grazing(75.0)),
        ("directional 82°", grazing(82.0)),
        (
            "spot",
            Light::Spot {
                position: [3.0, 0.8, 0.0],
                direction: [-1.0, -0.3, 0.0],
                color: [1.0; 3],
                intensity: 2.5,
                cone_degrees: 45.0,
            },
        ),
    ];
    for (name, light) in lights {
        let scene = Scene {
            camera: Camera {
                eye: [0.0, 4.0, 2.0],
                target: [0.0, 0.0, 0.0],
                up: [0.0, 1.0, 0.0],
                fov_y_degrees: 55.0,
                near: 0.5,
                far: 30.0,
            },
            // The spot would light the backdrop too, which meets the floor in a concave
            // corner (where the filter darkens a line: `composite.rs`); it lights the floor
            // alone.
            meshes: if matches!(light, Light::Spot { .. }) {
                vec![floor.clone()]
            } else {
                vec![floor.clone(), backdrop.clone()]
            },
            lights: vec![light],
            background: [0.0; 3],
            gi: None,
        };
        let hard = render(&ctx, &scene, 1);
        let soft = render(&ctx, &scene, 7);
        let lit = hard.chunks_exact(4).filter(|p| p[0] > 10).count();
        let differ = hard
            .chunks_exact(4)
            .zip(soft.chunks_exact(4))
            .filter(|(a, b)| a != b)
            .count();
        eprintln!("{name}: {lit} lit pixels, {differ} differ between filters 1 and 7");
        let stem = format!("gi_pcf_steep_{}", name.replace([' ', '°'], ""));
        for (suffix, data) in [("hard", &hard), ("soft", &soft)] {
            let path = output_dir().join(format!("{stem}.{suffix}.png"));
            lamina::image::write_png(&path, SIZE, SIZE, data).expect("write test image");
        }
        let path = output_dir().join(format!("{stem}.soft.png"));
        assert!(lit >= 3000, "{name}: only {lit} lit pixels");
        assert_eq!(
            differ,
            0,
            "{name}: filter 7 darkens the bare floor (see {})",
            path.display()
        );
    }
}

/// A wall standing on the edge of its floor, lit from behind and above (a directional light
/// travelling (1, −0.8, 0), the floor ending at the wall, so the map sees nothing past the
/// wall's foot): the floor in the wall's shadow, from the wall to 0.65 short of the shadow's
/// edge (a 7 × 7 footprint reaches about 0.5 across the floor), is black with every filter,
/// as with the hard tap. Measured on lavapipe: 0 of those 1461 pixels lit with filters 1, 3,
/// 5 and 7; this filter's first form (hardware bilinear taps against a one-sided plane through
/// the offset point) lit 280, 549 and 816 of them with filters 3, 5 and 7, as it lit a
/// dotted line along the foot of `glass`'s window wall.
#[test]
fn the_floor_behind_a_wall_on_its_edge_takes_no_light() {
    let ctx = context();
    let mut floor = quad([0.0; 3], 2.0, Material::with_alpha([0.8, 0.7, 0.6], 1.0));
    floor.transform_by(&Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2));
    let wall = parallelogram(
        "wall",
        [-2.0, 0.0, -2.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 4.0],
        Material::with_alpha([0.6; 3], 1.0),
    );
    let scene = Scene {
        camera: Camera {
            eye: [-1.0, 3.5, 1.5],
            target: [-1.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_degrees: 50.0,
            near: 0.5,
            far: 30.0,
        },
        meshes: vec![floor, wall],
        lights: vec![Light::Directional {
            direction: [1.0, -0.8, 0.0],
            color: [1.0; 3],
            intensity: 1.0,
        }],
        background: [0.0; 3],
        gi: None,
    };
    // The wall's shadow reaches x = −2 + 1 / 0.8 = −0.75.
    let receivers = cpu_receivers(&scene, &scene.camera, SIZE, SIZE);
    let strip: Vec<usize> = (0..receivers.len())
        .filter(|&i| {
            receivers[i].as_ref().is_some_and(|r| {
                // Off the wall's foot by a millimetre: a point on the wall's plane is on
                // its lit face.
                r.position.y.abs() < 1e-4 && (-1.999..-1.4).contains(&r.position.x)
            })
        })
        .collect();
    assert!(
        strip.len() > 1000,
        "only {} floor pixels in the shadow",
        strip.len()
    );
    for k in [1, 3, 5, 7] {
        let image = render(&ctx, &scene, k);
        let lit = strip
            .iter()
            .filter(|&&i| image[4 * i..4 * i + 3].iter().any(|&b| b > 0))
            .count();
        eprintln!(
            "filter {k}: {lit} of {} shadowed floor pixels lit",
            strip.len()
        );
        let path = output_dir().join(format!("gi_pcf_contact_k{k}.png"));
        lamina::image::write_png(&path, SIZE, SIZE, &image).expect("write test image");
        assert_eq!(
            lit,
            0,
            "filter {k} lights the wall's shadow (see {})",
            path.display()
        );
    }
}
