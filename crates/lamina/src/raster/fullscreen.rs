//! Full-screen passes and pipelines (one triangle, `vs_fullscreen`).

use crate::gpu::Context;
use crate::raster::pass::PassInputs;

/// Records a full-screen pass with one bind group into the scene colour target (loaded, and
/// under MSAA resolved into `hdr` at the end), scissored to the transparent geometry.
pub fn fullscreen_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: &'static str,
    inputs: &PassInputs<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let attachment = inputs.targets.scene_color_attachment();
    fullscreen_pass_into(encoder, label, inputs, attachment, pipeline, bind_group);
}

/// [`fullscreen_pass`] into an explicit colour attachment.
pub fn fullscreen_pass_into(
    encoder: &mut wgpu::CommandEncoder,
    label: &'static str,
    inputs: &PassInputs<'_>,
    attachment: wgpu::RenderPassColorAttachment<'_>,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        timestamp_writes: inputs.timer.render_pass(label),
        color_attachments: &[Some(attachment)],
        ..Default::default()
    });
    if inputs.scissor(&mut pass) {
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// Records a full-screen pass that clears `view` to black and draws `pipeline` with
/// `bind_group` at group 0 over all of it (the renderer's encode pass, an app's blit).
pub fn fullscreen_draw(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
    view: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        timestamp_writes,
        color_attachments: &[Some(crate::gpu::binding::color_attachment(
            view,
            wgpu::LoadOp::Clear(wgpu::Color::BLACK),
        ))],
        ..Default::default()
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.draw(0..3, 0..1);
}

/// A full-screen pipeline for a target of `samples` samples: `vs_fullscreen` plus
/// `fragment_entry`, with the given layout, from `ctx`'s pipeline cache when built before under
/// the same label.
pub fn fullscreen_pipeline(
    ctx: &Context,
    module: &wgpu::ShaderModule,
    fragment_entry: &str,
    bind_group_layouts: &[Option<&wgpu::BindGroupLayout>],
    target: wgpu::ColorTargetState,
    label: &str,
    samples: u32,
) -> wgpu::RenderPipeline {
    let key = format!(
        "fullscreen|{label}|{fragment_entry}|{samples}|{target:?}|{}",
        bind_group_layouts.len()
    );
    ctx.render_pipeline(key, || {
        let device = &ctx.device;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts,
            immediate_size: 0,
        });
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_fullscreen"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fragment_entry),
                compilation_options: Default::default(),
                targets: &[Some(target)],
            }),
            multiview_mask: None,
            cache: None,
        })
    })
}
