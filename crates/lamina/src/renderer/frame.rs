//! One frame: record the passes, submit, and read back at once or frames later.

use super::output::{decode_rgba16f, FrameOutput, FrameReport, ListCapture, PendingFrame};
use super::passes::frame_uniforms;
use crate::gpu::readback::TextureCopy;
use crate::gpu::Context;
use crate::oit::TechniqueKind;
use crate::raster::pass::PassInputs;
use crate::raster::scene::GpuScene;
use crate::raster::scene_pipeline::draw_opaque_meshes;
use crate::{Error, Result};
use lamina_core::gi::OutputView;
use lamina_core::scene::Camera;

use super::setup::Renderer;

impl Renderer {
    /// Renders one frame and reads back the image and statistics (waiting for the GPU).
    pub fn render(
        &mut self,
        ctx: &Context,
        scene: &GpuScene,
        camera: &Camera,
    ) -> Result<FrameOutput> {
        let transparent_rect = self.prepare(ctx, scene, camera)?;
        let (width, height) = self.targets.size();
        let capture_lists = self.settings.capture_lists;
        let (image_copy, opaque_copy, occlusion_copy, stats_copy, timestamps) =
            ctx.scoped("recording the frame", || {
                let device = &ctx.device;
                let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("frame"),
                });
                let opaque_copy =
                    self.encode_scene(ctx, &mut encoder, scene, transparent_rect, capture_lists)?;
                encoder.resolve_query_set(&self.occlusion, 0..1, &self.occlusion_resolve, 0);
                let occlusion_copy =
                    crate::gpu::readback::staging_buffer(device, "frame.occlusion.readback", 8);
                encoder.copy_buffer_to_buffer(&self.occlusion_resolve, 0, &occlusion_copy, 0, 8);
                let stats_copy = self.technique.stats_buffer().map(|counters| {
                    let staging = crate::gpu::readback::staging_buffer(
                        device,
                        "frame.stats.readback",
                        counters.size(),
                    );
                    encoder.copy_buffer_to_buffer(counters, 0, &staging, 0, counters.size());
                    staging
                });
                self.encode_output(&mut encoder);
                let image_copy = TextureCopy::record(device, &mut encoder, &self.targets.output, 4);
                let timestamps = self.timer.resolve(device, &mut encoder);
                ctx.queue.submit([encoder.finish()]);
                Ok::<_, Error>((
                    image_copy,
                    opaque_copy,
                    occlusion_copy,
                    stats_copy,
                    timestamps,
                ))
            })??;
        let rgba8 = image_copy.read(ctx)?;
        let pass_ms = match &timestamps {
            Some(staging) => self.timer.read(ctx, staging)?,
            None => Vec::new(),
        };
        let occlusion_bytes = crate::gpu::readback::read_buffer(ctx, &occlusion_copy)?;
        let occluded_samples_passed =
            u64::from_le_bytes(occlusion_bytes[..8].try_into().unwrap_or([0; 8]));
        let counters = match &stats_copy {
            Some(staging) => crate::gpu::readback::read_buffer(ctx, staging)?,
            None => Vec::new(),
        };
        let stats = self.technique.decode_stats(&counters)?;
        // The lists are read before the pool grows: growing rebuilds the technique's buffers.
        let capture = match opaque_copy {
            Some(copy) => {
                let opaque = decode_rgba16f(&copy.read(ctx)?);
                let (heads, nodes) = self.technique.read_lists(ctx)?.ok_or_else(|| {
                    Error::invalid(
                        crate::error::Setting::CaptureLists,
                        format!(
                            "{} keeps no per-pixel lists to capture",
                            self.settings.technique
                        ),
                    )
                })?;
                Some(ListCapture {
                    heads,
                    nodes,
                    opaque,
                    samples: self.settings.msaa,
                })
            }
            None => None,
        };
        let (pool_grown_to, tiles_grown_to) = self.grow_pool(ctx, &stats)?;
        let gi_grid_grown_to = match &mut self.gi {
            Some(gi) => gi.grow_grid(ctx)?,
            None => None,
        };
        Ok(FrameOutput {
            width,
            height,
            rgba8,
            stats,
            occluded_samples_passed,
            capture,
            pass_ms,
            pool_grown_to,
            tiles_grown_to,
            gi_grid_grown_to,
        })
    }

    /// Records and submits one frame without reading anything back and, unless the technique
    /// [waits mid-frame](Self::waits_mid_frame) (the depth peelers), without waiting for the
    /// GPU: the image stays in [`Self::output_texture`]; the frame's statistics are copied into
    /// a [`ReadbackRing`](crate::gpu::readback_ring::ReadbackRing) and reach [`Self::poll_stats`] a few frames later (when
    /// [`STATS_FRAMES_IN_FLIGHT`](crate::STATS_FRAMES_IN_FLIGHT) frames are already in flight, this one's are skipped). Returns
    /// the frame's number. Pool growth happens when the statistics arrive, so an overflowing
    /// frame is followed, a few frames later, by exact ones.
    pub fn submit(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<u64> {
        let transparent_rect = self.prepare(ctx, scene, camera)?;
        let frame = self.frames_submitted;
        ctx.scoped("recording the frame", || {
            let device = &ctx.device;
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
            self.encode_scene(ctx, &mut encoder, scene, transparent_rect, false)?;
            self.encode_output(&mut encoder);
            let counters = self.technique.stats_buffer().map(|b| (b, b.size()));
            let grid_counter = self
                .gi
                .as_ref()
                .and_then(|gi| gi.grid.as_ref())
                .map(|g| (g.counter_buffer(), g.counter_buffer().size()));
            let timestamps = self.timer.resolve_source(&mut encoder);
            let sources: Vec<(&wgpu::Buffer, u64)> = counters
                .into_iter()
                .chain(grid_counter)
                .chain(timestamps.as_ref().map(|&(b, bytes, _)| (b, bytes)))
                .collect();
            let pending = PendingFrame {
                frame,
                technique_generation: self.technique_generation,
                has_counters: counters.is_some(),
                has_grid_counter: grid_counter.is_some(),
                pass_labels: timestamps.map(|(_, _, labels)| labels).unwrap_or_default(),
            };
            self.readbacks
                .record(device, &mut encoder, &sources, pending);
            ctx.queue.submit([encoder.finish()]);
            self.readbacks.start_maps();
            Ok::<_, Error>(())
        })??;
        self.frames_submitted += 1;
        ctx.check_faults()?;
        Ok(frame)
    }

    /// The statistics of the newest submitted frame whose readback has arrived since the last
    /// call, without blocking (`None` when none has). Frames recorded by a technique since
    /// rebuilt (the pool grew) are dropped: their numbers describe a pool that is gone.
    pub fn poll_stats(&mut self, ctx: &Context) -> Result<Option<FrameReport>> {
        let mut newest = None;
        let mut grid_grown_to = None;
        for (pending, buffers) in self.readbacks.take_ready(&ctx.device)? {
            if pending.technique_generation != self.technique_generation {
                continue;
            }
            let mut buffers = buffers.into_iter();
            let counters = if pending.has_counters {
                buffers.next().unwrap_or_default()
            } else {
                Vec::new()
            };
            let stats = self.technique.decode_stats(&counters)?;
            let grid_counter = if pending.has_grid_counter {
                buffers.next()
            } else {
                None
            };
            let pass_ms = buffers
                .next()
                .map(|bytes| self.timer.decode(&bytes, &pending.pass_labels))
                .unwrap_or_default();
            let (pool_grown_to, tiles_grown_to) = self.grow_pool(ctx, &stats)?;
            if let (Some(gi), Some(bytes)) = (&mut self.gi, grid_counter) {
                grid_grown_to = gi.grow_grid_from(ctx, &bytes)?.or(grid_grown_to);
            }
            newest = Some(FrameReport {
                frame: pending.frame,
                latency_frames: self.frames_submitted - 1 - pending.frame,
                stats,
                pass_ms,
                pool_grown_to,
                tiles_grown_to,
                gi_grid_grown_to: grid_grown_to,
            });
        }
        Ok(newest)
    }

    /// Checks the scene against the settings, writes the frame uniforms and starts the pass
    /// timer; returns the screen rectangle the transparent meshes cover.
    fn prepare(&mut self, ctx: &Context, scene: &GpuScene, camera: &Camera) -> Result<[u32; 4]> {
        camera.validate()?;
        let technique = self.settings.technique;
        if scene.has_transparent_stencil_test() && !technique.honours_stencil() {
            return Err(Error::unsupported(
                &ctx.info.name,
                format!("{technique} with stencil-tested transparent meshes"),
                "stencil test in the transparent passes",
                "linked-list, precalc, weighted-blended and unsorted test the stencil there; \
                 see docs/peers.md",
            ));
        }
        if self.settings.node_layout == crate::ppll::NodeLayout::Compact12
            && technique == TechniqueKind::LinkedList
            && scene.has_non_over_blend()
        {
            return Err(Error::invalid(
                crate::error::Setting::NodeLayout,
                "the compact node layout has no room for a blend mode and supports only `over`; \
                 this scene has additive or multiply transparent materials: use the full layout",
            ));
        }
        let (width, height) = self.targets.size();
        let uniforms = frame_uniforms(camera, scene, width, height, self.technique_capacity());
        ctx.queue
            .write_buffer(&self.frame_uniforms, 0, bytemuck::bytes_of(&uniforms));
        if let Some(gi) = &mut self.gi {
            gi.prepare(ctx, scene, camera)?;
        }
        self.timer.begin_frame();
        let view_proj = camera.view_projection(width as f32 / height as f32);
        Ok(scene.transparent_rect(&view_proj, width, height))
    }

    /// Records the passes that draw the scene into the HDR target: opaque, then transparency.
    /// With `capture_opaque`, also a copy of the opaque image (for [`ListCapture`]).
    fn encode_scene(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
        transparent_rect: [u32; 4],
        capture_opaque: bool,
    ) -> Result<Option<TextureCopy>> {
        if let Some(gi) = &mut self.gi {
            gi.encode(ctx, encoder, scene, &self.frame_bind_group, &self.timer)?;
        }
        self.encode_opaque(ctx, encoder, scene);
        let opaque_copy = capture_opaque.then(|| {
            self.targets.resolve_samples(encoder);
            TextureCopy::record(&ctx.device, encoder, &self.targets.hdr, 8)
        });
        let inputs = PassInputs {
            scene,
            frame_bind_group: &self.frame_bind_group,
            targets: &self.targets,
            occlusion: &self.occlusion,
            timer: &self.timer,
            transparent_rect,
        };
        // The GI debug views show opaque geometry only (the grid view the heat map alone);
        // under MSAA they resolve here, as the technique would have.
        if self.settings.output == OutputView::Final {
            self.technique.encode(ctx, encoder, &inputs);
        } else if !self.gi.as_ref().is_some_and(|gi| {
            gi.encode_overlay(encoder, self.targets.scene_color_attachment(), &self.timer)
        }) {
            self.targets.resolve_samples(encoder);
        }
        Ok(opaque_copy)
    }

    /// The opaque pass: clears colour, depth and stencil, draws the stencil writers (so every
    /// stencil test sees the finished mask), then the other opaque meshes.
    fn encode_opaque(
        &mut self,
        ctx: &Context,
        encoder: &mut wgpu::CommandEncoder,
        scene: &GpuScene,
    ) {
        // The GI debug views show their light on black.
        let background = match self.settings.output {
            OutputView::Final => scene.background,
            _ => [0.0; 3],
        };
        let [r, g, b] = background.map(f64::from);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("frame.opaque"),
            timestamp_writes: self.timer.render_pass("frame.opaque"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: self.targets.scene_color_view(),
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Store,
                }),
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        let visible = match &mut self.gi {
            Some(gi) => {
                if let Some(group) = gi.opaque_bind_group() {
                    pass.set_bind_group(2, group, &[]);
                }
                &mut gi.composite.pipelines
            }
            None => &mut self.opaque_pipelines,
        };
        draw_opaque_meshes(
            ctx,
            &mut pass,
            scene,
            visible,
            &mut self.stencil_mask_pipelines,
        );
    }

    fn encode_output(&self, encoder: &mut wgpu::CommandEncoder) {
        crate::raster::fullscreen::fullscreen_draw(
            encoder,
            "frame.encode",
            self.timer.render_pass("frame.encode"),
            &self.targets.output_view,
            &self.encode_pipeline,
            &self.encode_bind_group,
        );
    }
}
