// What both bucket depth peeling passes share: the bucket limit, the alpha encoding and the
// bucket count (`BucketParams` in mod.rs).

const MAX_BUCKETS: u32 = 8u;
const ALPHA_SCALE: f32 = 0.0625;

struct BucketParams {
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}
