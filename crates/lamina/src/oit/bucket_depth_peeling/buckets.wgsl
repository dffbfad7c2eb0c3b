#program oit.bucket_depth_peeling.buckets
#import shaders/common.wgsl
// Pass 2 of bucket depth peeling: the pixel's depth range is split into `count` uniform buckets,
// one per Rgba32Float render target, and each fragment writes itself into the bucket its depth
// falls in; every other target gets zero. The targets blend rgb with MAX and alpha with ADD:
//   rgb = the fragment's straight colour (the channel-wise max when fragments collide),
//   a   = Σ (1 + alpha / 16) over the bucket's fragments,
// so floor(a) is the number of fragments that fell into the bucket (exact up to 15) and, for a
// bucket with one fragment, 16 · (a − 1) is its alpha.

#import oit/bucket_depth_peeling/params.wgsl

@group(2) @binding(0) var depth_range: texture_2d<f32>;
@group(2) @binding(1) var opaque_depth: texture_2d<f32>;
@group(2) @binding(2) var<uniform> params: BucketParams;

struct Buckets {
    @location(0) b0: vec4<f32>,
    @location(1) b1: vec4<f32>,
    @location(2) b2: vec4<f32>,
    @location(3) b3: vec4<f32>,
    @location(4) b4: vec4<f32>,
    @location(5) b5: vec4<f32>,
    @location(6) b6: vec4<f32>,
    @location(7) b7: vec4<f32>,
}

// The bucket of window depth `z` in [nearest, farthest], split uniformly into `count` buckets.
fn bucket_of(z: f32, nearest: f32, farthest: f32, count: u32) -> u32 {
    let span = farthest - nearest;
    if span <= 0.0 {
        return 0u;
    }
    let t = clamp((z - nearest) / span, 0.0, 1.0);
    return min(u32(t * f32(count)), count - 1u);
}

@fragment
fn fs_buckets(in: VertexOut) -> Buckets {
    let texel = vec2<i32>(in.clip.xy);
    let z = in.clip.z;
    if z >= textureLoad(opaque_depth, texel, 0).r {
        discard;
    }
    let range = textureLoad(depth_range, texel, 0).xy;
    let count = clamp(params.count, 1u, MAX_BUCKETS);
    let bucket = bucket_of(z, -range.x, range.y, count);
    let color = surface_color(in);
    let value = vec4<f32>(max(color.rgb, vec3<f32>(0.0)), 1.0 + clamp(color.a, 0.0, 1.0) * ALPHA_SCALE);
    let zero = vec4<f32>(0.0);
    var out: Buckets;
    out.b0 = select(zero, value, bucket == 0u);
    out.b1 = select(zero, value, bucket == 1u);
    out.b2 = select(zero, value, bucket == 2u);
    out.b3 = select(zero, value, bucket == 3u);
    out.b4 = select(zero, value, bucket == 4u);
    out.b5 = select(zero, value, bucket == 5u);
    out.b6 = select(zero, value, bucket == 6u);
    out.b7 = select(zero, value, bucket == 7u);
    return out;
}
