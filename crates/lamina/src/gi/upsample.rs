//! The joint bilateral upsample (Kopf, Cohen, Lischinski & Uyttendaele, "Joint Bilateral
//! Upsampling", SIGGRAPH 2007, as used by Yang & McKee, SIGGRAPH 2010) of a low-resolution GI
//! image (the gather, or the indirect shadow's blocked and unshadowed ray sums) to the full
//! frame size, in two halves: a window pass here, at low resolution, and a resolve at each
//! fragment in the composite ([`super::composite`]).
//!
//! # Implementation details
//!
//! The window pass (`upsample.wgsl`) averages all four channels of the `N × N`
//! low-resolution pixels around each one (`N` the dither) with the same weights, so every
//! dither subset of the gather enters exactly once and the subsets average back to the whole
//! kernel on smooth surfaces; the indirect shadow's rgb (blocked light) and a (unshadowed
//! luminance), sums over the same rays, stay sums over the same rays, which the composite
//! divides. Its rays spread over their strata from pixel to pixel
//! ([`super::trace::stratum_step`]) and its ray classes over the window
//! ([`super::trace`]), so `N × N` pixels already sample every stratum: on the thin wall at 9
//! rays a 2N × 2N neighbourhood measured worse (leak behind the plate 5.5 % against 2.4 %,
//! RMSE against R1 exact 8.9 against 7.8 sRGB steps), blurring the shadow's edge.
//!
//! The resolve (`upsample_resolve.wgsl`, in the composite's fragment shader) takes the
//! fragment's own low-resolution pixel's window average where that pixel's receiver matches
//! the fragment's surface (weight at least ½), else the 3 × 3 window averages around it
//! weighted by their match, else its own. A sample's match is
//! `max(n·n', 0)¹⁶ × exp(−(δ/τ)²)` against the reference surface (`bilateral.wgsl`: the
//! low-resolution pixel's receiver in the window pass, the fragment's own surface in the
//! resolve), with `δ` its distance from the reference's tangent plane and `τ` 2 % of the
//! reference's eye distance; there is no spatial fall-off inside the window, which keeps the
//! subsets equally weighted.
//!
//! History, measured on lavapipe at 1280×800: until December 2026 one full-resolution pass
//! averaged the `N × N` window for every pixel (16 taps of four texture reads each), about
//! 225 ms of the wall clock on the thin wall (its timestamps showed 0.1 ms). Splitting it into
//! a window pass and a full-resolution pass of 4 taps left that second pass at 150–300 ms of
//! wall clock on `cornell`, most of it writing and reading two full-size `Rgba16Float`
//! images; the composite, which reads the G-buffer at its pixel anyway, now does that pass's
//! work per fragment, and the full-size images are gone.
//!
//! The weights depend only on the G-buffer, so where the gather and the indirect shadow run
//! at one divisor a single window pass averages both (the `two` variant) and the composite
//! computes one set of taps for both.

use crate::gi::compute::{compute_layout_entry, compute_pipeline, dispatch_pixels, light_texture};
use crate::gi::resources::{GiResources, LIGHT_FORMAT};
use crate::gpu::{binding, Context};
use crate::Result;

/// `UpsampleParams` in `upsample.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct UpsampleParams {
    shape: [u32; 4],
    eye: [f32; 4],
}

/// One output of an [`Upsample`]'s window pass.
pub struct WindowAverages {
    /// The window averages (`Rgba16Float`, at the input's size).
    pub texture: wgpu::Texture,
    /// View of `texture`.
    pub view: wgpu::TextureView,
}

/// The window pass of one upsample: one or two low-resolution inputs at `frame / divisor` (the
/// `two` variant: the same weights for both, the G-buffer read once) averaged over their
/// windows into as many textures of their size, which the composite brings to the frame.
pub struct Upsample {
    labels: &'static [&'static str],
    divisor: u32,
    dither: u32,
    frame_size: (u32, u32),
    params: wgpu::Buffer,
    layout: wgpu::BindGroupLayout,
    pipeline: wgpu::ComputePipeline,
    /// Invocations per workgroup side (`WORKGROUP` in the WGSL).
    workgroup: u32,
    /// The window averages, one per input in the order of `labels`, at the inputs' size.
    pub windows: Vec<WindowAverages>,
}

impl Upsample {
    /// An upsample of one input per label (one or two) at `width / divisor × height /
    /// divisor` over the `dither × dither` neighbourhood; each label names its output
    /// (`gi.upsample.<label>`).
    pub fn new(
        ctx: &Context,
        labels: &'static [&'static str],
        width: u32,
        height: u32,
        divisor: u32,
        dither: u32,
    ) -> Result<Self> {
        let inputs = match labels.len() {
            1 => "one",
            2 => "two",
            n => {
                return Err(crate::Error::invalid(
                    crate::error::Setting::Gi,
                    format!("an upsample takes one or two inputs, not {n}"),
                ))
            }
        };
        let program = crate::shaders::program("gi.upsample", &[("INPUTS", inputs)])?;
        let device = &ctx.device;
        use wgpu::TextureViewDimension as D;
        let mut entries = vec![
            compute_layout_entry::params(0),
            compute_layout_entry::texture(1, D::D2),
            compute_layout_entry::texture(2, D::D2),
        ];
        for i in 0..labels.len() as u32 {
            entries.push(compute_layout_entry::texture(3 + 2 * i, D::D2));
            entries.push(compute_layout_entry::storage_texture(
                4 + 2 * i,
                LIGHT_FORMAT,
            ));
        }
        let layout = binding::layout(device, "gi.upsample.layout", &entries);
        let pipeline = compute_pipeline(ctx, program, "cs_window", &[Some(&layout)])?;
        let workgroup = program.constant("WORKGROUP")?;
        let params = crate::gi::compute::params_buffer(
            device,
            "gi.upsample.params",
            std::mem::size_of::<UpsampleParams>(),
        );
        let low_size = crate::gi::resources::lowres_size(width, height, divisor);
        let windows = labels
            .iter()
            .map(|label| {
                let (texture, view) =
                    light_texture(device, &format!("gi.upsample.window.{label}"), low_size);
                WindowAverages { texture, view }
            })
            .collect();
        Ok(Self {
            labels,
            divisor,
            dither,
            frame_size: (width, height),
            params,
            layout,
            pipeline,
            workgroup,
            windows,
        })
    }

    /// Records the window pass over `low`, one view per input and of the size the pass was
    /// made for (timestamp scope `gi.upsample`), for a camera at `eye`.
    pub fn encode(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        res: &GiResources,
        low: &[&wgpu::TextureView],
        eye: [f32; 3],
    ) {
        debug_assert_eq!(low.len(), self.windows.len());
        let params = UpsampleParams {
            shape: [
                self.divisor,
                self.dither,
                self.frame_size.0,
                self.frame_size.1,
            ],
            eye: [eye[0], eye[1], eye[2], 0.0],
        };
        ctx.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let group = self.group(ctx, res, low);
        let low_size = self.windows[0].texture.size();
        dispatch_pixels(
            encoder,
            res.timer,
            "gi.upsample",
            &self.pipeline,
            &[(0, &group)],
            (low_size.width, low_size.height),
            self.workgroup,
        );
    }

    /// The divisor of the inputs (their size relative to the frame).
    pub fn divisor(&self) -> u32 {
        self.divisor
    }

    /// The bind group of the pass: `inputs` read, the windows written.
    fn group(
        &self,
        ctx: &Context,
        res: &GiResources,
        inputs: &[&wgpu::TextureView],
    ) -> wgpu::BindGroup {
        use wgpu::BindingResource as R;
        let mut entries = vec![
            (0, self.params.as_entire_binding()),
            (1, R::TextureView(res.gbuffer_position)),
            (2, R::TextureView(res.gbuffer_normal)),
        ];
        for (i, (input, output)) in inputs.iter().zip(&self.windows).enumerate() {
            let i = i as u32;
            entries.push((3 + 2 * i, R::TextureView(input)));
            entries.push((4 + 2 * i, R::TextureView(&output.view)));
        }
        binding::group(
            &ctx.device,
            &format!("gi.upsample.{}.bind_group", self.labels.join("+")),
            &self.layout,
            &entries,
        )
    }
}
