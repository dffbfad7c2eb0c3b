//! The device and the window's surface: opening an adapter that can present to it, its
//! format, size and present mode (vsync).

use super::blit::Blit;
use anyhow::{anyhow, bail, Result};
use std::sync::Arc;
use winit::window::Window;

/// The device, the window's surface and what draws into it.
pub struct Gpu {
    pub ctx: lamina::gpu::Context,
    pub surface: wgpu::Surface<'static>,
    pub config: wgpu::SurfaceConfiguration,
    pub present_modes: Vec<wgpu::PresentMode>,
    pub blit: Blit,
    pub egui: egui_wgpu::Renderer,
}

impl Gpu {
    /// Opens a device that can present to `window`'s surface and configures the surface.
    pub fn new(window: Arc<Window>, adapter: Option<&str>, vsync: bool) -> Result<Self> {
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
        let instance = lamina::gpu::instance_with(backends);
        let size = window.inner_size();
        let surface = instance
            .create_surface(window)
            .map_err(|e| anyhow!("creating a wgpu surface for the window: {e}"))?;
        let adapter = lamina::gpu::choose_adapter(
            &instance,
            adapter,
            &lamina::TechniqueKind::LinkedList.requirements(),
        )?;
        if !adapter.is_surface_supported(&surface) {
            bail!(
                "the adapter '{}' cannot present to this window; pick another with --adapter \
                 (see `lamina info`), or use `lamina render`",
                adapter.get_info().name
            );
        }
        let caps = surface.get_capabilities(&adapter);
        // egui blends in gamma space and wants a linear (non-sRGB) target; the blit encodes
        // sRGB itself there. An sRGB-only surface works too (the blit then stores linear).
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| anyhow!("the window's surface reports no texture format"))?;
        let ctx = lamina::gpu::Context::open(adapter)?;
        let config = wgpu::SurfaceConfiguration {
            // COPY_SRC where offered, for --window-screenshot.
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | (caps.usages & wgpu::TextureUsages::COPY_SRC),
            format,
            color_space: Default::default(),
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: if vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: Vec::new(),
        };
        let mut gpu = Self {
            blit: Blit::new(&ctx, format)?,
            egui: egui_wgpu::Renderer::new(&ctx.device, format, Default::default()),
            present_modes: caps.present_modes,
            surface,
            config,
            ctx,
        };
        gpu.reconfigure();
        Ok(gpu)
    }

    /// The surface's format and present mode, as the panel shows them.
    pub fn describe(&self) -> String {
        format!("{:?}, {:?}", self.config.format, self.config.present_mode)
    }

    /// Configures the surface with the current size and a present mode it supports.
    pub fn reconfigure(&mut self) {
        self.config.present_mode = self.resolved_present_mode(self.config.present_mode);
        self.surface.configure(&self.ctx.device, &self.config);
    }

    /// Configures the surface for a new window size.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.config.width = width;
        self.config.height = height;
        self.reconfigure();
    }

    /// The vsync choice the current present mode stands for.
    pub fn wanted_present_mode(&self) -> wgpu::PresentMode {
        match self.config.present_mode {
            wgpu::PresentMode::Fifo
            | wgpu::PresentMode::FifoRelaxed
            | wgpu::PresentMode::AutoVsync => wgpu::PresentMode::AutoVsync,
            _ => wgpu::PresentMode::AutoNoVsync,
        }
    }

    /// Configures the surface for `mode` (as [`Self::resolved_present_mode`] resolves it).
    pub fn set_present_mode(&mut self, mode: wgpu::PresentMode) {
        self.config.present_mode = mode;
        self.reconfigure();
    }

    /// A present mode the surface reports for `mode` (the `Auto` modes as wgpu resolves them:
    /// vsync falls back to `Fifo`, no-vsync prefers `Immediate`, then `Mailbox`, then `Fifo`).
    fn resolved_present_mode(&self, mode: wgpu::PresentMode) -> wgpu::PresentMode {
        use wgpu::PresentMode as P;
        let has = |m| self.present_modes.contains(&m);
        match mode {
            P::AutoVsync => P::Fifo,
            P::AutoNoVsync => [P::Immediate, P::Mailbox]
                .into_iter()
                .find(|&m| has(m))
                .unwrap_or(P::Fifo),
            m if has(m) => m,
            _ => P::Fifo,
        }
    }
}
