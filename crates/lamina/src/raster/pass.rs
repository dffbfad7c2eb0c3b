//! What a transparency technique's passes read and write.

use crate::gpu::profiler::PassTimer;
use crate::gpu::Context;
use crate::raster::scene::GpuScene;
use crate::raster::scene_pipeline::MeshPipelines;
use crate::raster::targets::Targets;

/// What a technique's passes read and write.
pub struct PassInputs<'a> {
    /// The scene being drawn.
    pub scene: &'a GpuScene,
    /// `@group(0)`: frame uniforms.
    pub frame_bind_group: &'a wgpu::BindGroup,
    /// Render targets (HDR holds the opaque image, depth the opaque depth).
    pub targets: &'a Targets,
    /// Occlusion query set with one query, to wrap the technique's first transparent geometry
    /// pass (the renderer resolves it into [`FrameOutput::occluded_samples_passed`](crate::FrameOutput::occluded_samples_passed)).
    pub occlusion: &'a wgpu::QuerySet,
    /// Timestamp slots: pass `timer.render_pass("label")` as each pass's `timestamp_writes`.
    pub timer: &'a PassTimer,
    /// `[x, y, width, height]`: the pixels transparent fragments can reach this frame (see
    /// [`GpuScene::transparent_rect`]); full-screen passes scissor to it.
    pub transparent_rect: [u32; 4],
}

impl<'a> PassInputs<'a> {
    /// The same inputs with [`Self::transparent_rect`] cut down to `rect` (`[x, y, w, h]`).
    pub fn restricted_to(&self, rect: [u32; 4]) -> PassInputs<'a> {
        let [ax, ay, aw, ah] = self.transparent_rect;
        let [bx, by, bw, bh] = rect;
        let (x0, y0) = (ax.max(bx), ay.max(by));
        let (x1, y1) = ((ax + aw).min(bx + bw), (ay + ah).min(by + bh));
        PassInputs {
            scene: self.scene,
            frame_bind_group: self.frame_bind_group,
            targets: self.targets,
            occlusion: self.occlusion,
            timer: self.timer,
            transparent_rect: [x0, y0, x1.saturating_sub(x0), y1.saturating_sub(y0)],
        }
    }

    /// Restricts `pass` to [`Self::transparent_rect`]; false when the rectangle is empty and the
    /// pass should draw nothing.
    pub fn scissor(&self, pass: &mut wgpu::RenderPass<'_>) -> bool {
        let [x, y, w, h] = self.transparent_rect;
        if w == 0 || h == 0 {
            return false;
        }
        pass.set_scissor_rect(x, y, w, h);
        true
    }
}

/// What a pass over the transparent meshes draws into and with (see
/// [`PassInputs::transparent_pass`]).
pub struct TransparentPass<'p, 'a> {
    /// Debug label and timestamp scope.
    pub label: &'static str,
    /// Colour attachments (may be empty).
    pub color_attachments: &'p [Option<wgpu::RenderPassColorAttachment<'a>>],
    /// Bind groups from group 2 on (0 is the frame's, 1 each mesh's).
    pub groups: &'p [&'p wgpu::BindGroup],
    /// The pipelines the meshes draw with.
    pub pipelines: &'p mut MeshPipelines,
    /// Wrap the pass in the renderer's occlusion query (the technique's first transparent
    /// geometry pass, see [`PassInputs::occlusion`]).
    pub counted: bool,
    /// Draw only inside [`PassInputs::transparent_rect`].
    pub scissored: bool,
}

impl PassInputs<'_> {
    /// Records a pass over the scene's transparent meshes: the frame's depth-stencil buffer
    /// read-only (each mesh's depth and stencil tests, no writes), group 0 the frame uniforms,
    /// then `pass.groups`, each mesh with the pipeline variant its stencil use needs.
    pub fn transparent_pass(
        &self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        pass: TransparentPass<'_, '_>,
    ) {
        let mut render = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(pass.label),
            timestamp_writes: self.timer.render_pass(pass.label),
            color_attachments: pass.color_attachments,
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth_view,
                depth_ops: None,
                stencil_ops: None,
            }),
            occlusion_query_set: pass.counted.then_some(self.occlusion),
            ..Default::default()
        });
        if pass.counted {
            render.begin_occlusion_query(0);
        }
        if !pass.scissored || self.scissor(&mut render) {
            render.set_bind_group(0, self.frame_bind_group, &[]);
            for (i, group) in pass.groups.iter().enumerate() {
                render.set_bind_group(2 + i as u32, *group, &[]);
            }
            pass.pipelines
                .draw(ctx, &mut render, self.scene.transparent());
        }
        if pass.counted {
            render.end_occlusion_query();
        }
    }
}
