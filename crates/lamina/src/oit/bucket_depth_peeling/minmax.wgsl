#program oit.bucket_depth_peeling.minmax
#import shaders/common.wgsl
// Pass 1 of bucket depth peeling (Liu et al. 2009): the nearest and farthest visible transparent
// depth of every pixel, as (−nearest, farthest) in an RG32Float target with MAX blending. There is
// no depth attachment, so hidden fragments compare with the opaque depth and discard themselves.

@group(2) @binding(0) var opaque_depth: texture_2d<f32>;

@fragment
fn fs_minmax(in: VertexOut) -> @location(0) vec2<f32> {
    if in.clip.z >= textureLoad(opaque_depth, vec2<i32>(in.clip.xy), 0).r {
        discard;
    }
    return vec2<f32>(-in.clip.z, in.clip.z);
}
