//! The joint bilateral upsample (Kopf, Cohen, Lischinski & Uyttendaele, "Joint Bilateral
//! Upsampling", SIGGRAPH 2007, as used by Yang & McKee, SIGGRAPH 2010) of a low-resolution GI
//! image (the gather, or the indirect shadow's blocked and unshadowed ray sums) to the full
//! frame size.
//!
//! # Implementation details
//!
//! Each full-resolution pixel averages all four channels of the `N × N` low-resolution pixels
//! around its own (`N` the dither) with the same weights, so every dither subset of the gather
//! enters exactly once and the subsets average back to the whole kernel on smooth surfaces;
//! the indirect shadow's rgb (blocked light) and a (unshadowed luminance), sums over the same
//! rays, stay sums over the same rays, which the composite divides. Its rays spread over their
//! strata from pixel to pixel ([`super::trace::stratum_step`]), so `N × N` pixels already
//! sample every part of each stratum: on the thin wall at 9 rays a 2N × 2N neighbourhood
//! measured worse (leak behind the plate 5.5 % against 2.4 %, RMSE against R1 exact 8.9
//! against 7.8 sRGB steps), blurring the shadow's edge. A sample's weight is
//! `max(n·n', 0)¹⁶ × exp(−(δ/τ)²)`, with `δ` its distance from the pixel's tangent plane and `τ` 2 % of the pixel's eye distance;
//! there is no spatial fall-off inside the neighbourhood, which keeps the subsets equally
//! weighted. A pixel with no matching sample takes its own low-resolution pixel.

use crate::gi::compute::{compute_layout_entry, compute_pipeline, dispatch_pixels, light_texture};
use crate::gi::resources::{GiResources, LIGHT_FORMAT};
use crate::gpu::{binding, Context};
use crate::Result;

/// The plane tolerance `τ` as a fraction of the eye distance.
pub const PLANE_TOLERANCE: f32 = 0.02;

/// `UpsampleParams` in `upsample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct UpsampleParams {
    shape: [u32; 4],
    eye: [f32; 4],
}

/// One upsample: a low-resolution input at `frame / divisor` to a full-size output.
pub struct Upsample {
    label: &'static str,
    divisor: u32,
    dither: u32,
    frame_size: (u32, u32),
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in the WGSL).
    workgroup: u32,
    /// The upsampled light (`Rgba16Float`, full frame size).
    pub texture: wgpu::Texture,
    /// View of `texture`.
    pub view: wgpu::TextureView,
}

impl Upsample {
    /// An upsample of an input at `width / divisor × height / divisor` over the `dither ×
    /// dither` neighbourhood; `label` names its output (`gi.upsample.<label>`).
    pub fn new(
        ctx: &Context,
        label: &'static str,
        width: u32,
        height: u32,
        divisor: u32,
        dither: u32,
    ) -> Result<Self> {
        let program = crate::shaders::program("gi.upsample", &[])?;
        let device = &ctx.device;
        use wgpu::TextureViewDimension as D;
        let layout = binding::layout(
            device,
            "gi.upsample.layout",
            &[
                compute_layout_entry::params(0),
                compute_layout_entry::texture(1, D::D2),
                compute_layout_entry::texture(2, D::D2),
                compute_layout_entry::texture(3, D::D2),
                compute_layout_entry::storage_texture(4, LIGHT_FORMAT),
            ],
        );
        let pipeline = compute_pipeline(ctx, program, "cs_upsample", &[Some(&layout)])?;
        let workgroup = program.constant("WORKGROUP")?;
        let params = crate::gi::compute::params_buffer(
            device,
            "gi.upsample.params",
            std::mem::size_of::<UpsampleParams>(),
        );
        let (texture, view) =
            light_texture(device, &format!("gi.upsample.{label}"), (width, height));
        Ok(Self {
            label,
            divisor,
            dither,
            frame_size: (width, height),
            params,
            layout,
            pipeline,
            workgroup,
            texture,
            view,
        })
    }

    /// Records the upsample of `low` (timestamp scope `gi.upsample`) for a camera at `eye`.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        low: &wgpu::TextureView,
        eye: [f32; 3],
    ) {
        let params = UpsampleParams {
            shape: [
                self.divisor,
                self.dither,
                self.frame_size.0,
                self.frame_size.1,
            ],
            eye: [eye[0], eye[1], eye[2], PLANE_TOLERANCE],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        use wgpu::BindingResource as R;
        let group = binding::group(
            &ctx.device,
            &format!("gi.upsample.{}.bind_group", self.label),
            &self.layout,
            &[
                (0, self.params.as_entire_binding()),
                (1, R::TextureView(res.gbuffer_position)),
                (2, R::TextureView(res.gbuffer_normal)),
                (3, R::TextureView(low)),
                (4, R::TextureView(&self.view)),
            ],
        );
        dispatch_pixels(
            encoder,
            res.timer,
            "gi.upsample",
            &self.pipeline,
            &[(0, &group)],
            self.frame_size,
            self.workgroup,
        );
    }
}
