// Low-resolution GI passes (gather, indirect shadow): pixel g of a pass run at the frame size
// divided by `divisor` stands for the full-resolution pixel min(g·divisor + divisor/2, size−1).

fn lowres_pixel(g: vec2<u32>, divisor: u32, frame_size: vec2<u32>) -> vec2<u32> {
    return min(g * divisor + vec2<u32>(divisor / 2u), frame_size - vec2<u32>(1u));
}
