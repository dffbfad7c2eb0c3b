#program oit.bucket_depth_peeling.resolve
#import shaders/fullscreen.wgsl
// Resolve of bucket depth peeling: composite the pixel's buckets front to back and output
// (premultiplied colour, transmittance) for the blend `dst = src.rgb + src.a · dst` over the
// opaque image. A bucket that caught n ≥ 2 fragments (a collision) kept only their channel-wise
// max colour and the sum of their alphas; it is composited as n layers of that colour with their
// mean alpha, and counted in the statistics.

#import oit/bucket_depth_peeling/params.wgsl

// Mirrors the host's BucketStats.
struct BucketStats {
    // Fragments that reached a bucket.
    fragments: atomic<u32>,
    // Occupied buckets: each keeps one fragment (a merged one where fragments collided).
    stored: atomic<u32>,
    // Fragments lost to collisions: n − 1 for each bucket holding n ≥ 2.
    dropped: atomic<u32>,
    // Pixels with at least one collision.
    pixels_with_collisions: atomic<u32>,
    // The most fragments any pixel had.
    max_fragments: atomic<u32>,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

// One layer per bucket (a layer past the bucket count is never read).
@group(0) @binding(0) var buckets: texture_2d_array<f32>;
@group(0) @binding(1) var<uniform> params: BucketParams;
@group(0) @binding(2) var<storage, read_write> stats: BucketStats;

fn load_bucket(i: u32, texel: vec2<i32>) -> vec4<f32> {
    return textureLoad(buckets, texel, i32(i), 0);
}

@fragment
fn fs_resolve(@builtin(position) frag_coord: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = vec2<i32>(frag_coord.xy);
    let count = clamp(params.count, 1u, MAX_BUCKETS);
    var color = vec3<f32>(0.0);
    var transmittance = 1.0;
    var fragments = 0u;
    var stored = 0u;
    var dropped = 0u;
    for (var i = 0u; i < count; i++) {
        let b = load_bucket(i, texel);
        let n = u32(floor(b.a));
        if n == 0u {
            continue;
        }
        fragments += n;
        var alpha = clamp((b.a - f32(n)) / (ALPHA_SCALE * f32(n)), 0.0, 1.0);
        stored += 1u;
        if n > 1u {
            dropped += n - 1u;
            alpha = 1.0 - pow(1.0 - alpha, f32(n));
        }
        color += transmittance * alpha * b.rgb;
        transmittance *= 1.0 - alpha;
    }
    if fragments == 0u {
        discard;
    }
    atomicAdd(&stats.fragments, fragments);
    atomicAdd(&stats.stored, stored);
    atomicMax(&stats.max_fragments, fragments);
    if dropped > 0u {
        atomicAdd(&stats.dropped, dropped);
        atomicAdd(&stats.pixels_with_collisions, 1u);
    }
    return vec4<f32>(color, transmittance);
}
