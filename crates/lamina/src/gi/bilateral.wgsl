// The joint bilateral weights (Kopf et al. 2007, as in Yang & McKee, SIGGRAPH 2010) that both
// halves of the GI upsample use: the window pass at low resolution (upsample.wgsl) and the
// resolve at full resolution in the composite (upsample_resolve.wgsl). A sample matches a
// reference surface by its normal (cos^16) and by its distance from the reference's tangent
// plane relative to the eye distance.

// The plane tolerance as a fraction of the reference's eye distance.
const PLANE_TOLERANCE: f32 = 0.02;

// A reference surface: a point, its unit normal and its plane tolerance.
struct Surface {
    position: vec3<f32>,
    normal: vec3<f32>,
    tolerance: f32,
}

fn bilateral_surface(position: vec3<f32>, normal: vec3<f32>, eye: vec3<f32>) -> Surface {
    let tolerance = max(PLANE_TOLERANCE * distance(position, eye), 1e-6);
    return Surface(position, normal, tolerance);
}

// How well the G-buffer sample (position q.xyz, q.w = 1 where it saw a surface; normal
// `q_normal`) matches `s`: 0 on the background.
fn bilateral_match(s: Surface, q: vec4<f32>, q_normal: vec3<f32>) -> f32 {
    if q.w < 0.5 {
        return 0.0;
    }
    let c = max(dot(s.normal, q_normal), 0.0);
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let plane = dot(s.normal, q.xyz - s.position) / s.tolerance;
    return c8 * c8 * exp(-plane * plane);
}
