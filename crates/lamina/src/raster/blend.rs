//! Fixed-function blend states the techniques share, each written once.

use wgpu::{BlendComponent, BlendFactor as F, BlendOperation as Op, BlendState};

const fn component(src_factor: F, dst_factor: F, operation: Op) -> BlendComponent {
    BlendComponent {
        src_factor,
        dst_factor,
        operation,
    }
}

/// `dst.rgb = src.rgb + src.a · dst.rgb`: a front-to-back accumulation `(C, T)` (premultiplied
/// colour, transmittance) put over the opaque image. The peeling techniques end with it;
/// linked-list and precalc, whose transmittance is per channel (blend modes), composite over a
/// copy of the opaque image instead.
pub const OVER_OPAQUE: BlendState = BlendState {
    color: component(F::One, F::SrcAlpha, Op::Add),
    alpha: component(F::Zero, F::One, Op::Add),
};

/// `(C, T)` over `(C, T)`: `C = src.rgb + src.a · C` and `T *= src.a`, both accumulations
/// (premultiplied colour, transmittance), the source in front.
pub const OVER_ACCUMULATION: BlendState = BlendState {
    color: component(F::One, F::SrcAlpha, Op::Add),
    alpha: component(F::Zero, F::SrcAlpha, Op::Add),
};

/// Front-to-back "under" into an accumulation `(C, T)` that starts at `(0, 0, 0, 1)`: a source
/// `(α·c, α)` gives `C += T·α·c` and `T *= 1 − α`.
pub const UNDER: BlendState = BlendState {
    color: component(F::DstAlpha, F::One, Op::Add),
    alpha: component(F::Zero, F::OneMinusSrcAlpha, Op::Add),
};

/// `max(src, dst)` on every channel (dual depth peeling's min/max depths, bucket colours).
pub const MAX: BlendComponent = component(F::One, F::One, Op::Max);

/// `src + dst`.
pub const ADD: BlendComponent = component(F::One, F::One, Op::Add);

/// `dst · src`: a product of factors, exact in any order (the GI transmittance map).
pub const MULTIPLY: BlendComponent = component(F::Zero, F::Src, Op::Add);

/// `dst · (1 − src)`: weighted blended OIT's revealage product.
pub const REVEAL: BlendComponent = component(F::Zero, F::OneMinusSrc, Op::Add);

/// The two targets of a weighted blended accumulation (McGuire & Bavoil 2013): the weighted
/// premultiplied colour and weight summed into `accum`, the revealage `∏(1 − α)` into
/// `revealage`. Weighted blended OIT draws into them, and linked-list OIT blends the fragments
/// its pool cannot hold into them.
pub fn weighted_accumulation_targets(
    accum: wgpu::TextureFormat,
    revealage: wgpu::TextureFormat,
) -> [Option<wgpu::ColorTargetState>; 2] {
    let target = |format, component| {
        Some(wgpu::ColorTargetState {
            format,
            blend: Some(BlendState {
                color: component,
                alpha: component,
            }),
            write_mask: wgpu::ColorWrites::ALL,
        })
    };
    [target(accum, ADD), target(revealage, REVEAL)]
}
