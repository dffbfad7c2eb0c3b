//! The one mechanism that composes Lamina's WGSL, and the WGSL that every layer shares.
//!
//! Each program's entry file declares what it is made of: `#import` lines pull in shared parts
//! in place (`shaders/common.wgsl` for camera and lighting, `ppll/ppll.wgsl` for the list
//! layout, …), `#variant` lines say which variants exist (node layout, sort, allocation) and
//! `#requires` lines which optional device capabilities a part needs. The crate's build script
//! (`build.rs`) carries the directives out for every variant and embeds the results, so a
//! technique asks for a composed [`Program`] by name and variant ([`program`]); [`all`] lists
//! every program, and one unit test validates each with naga without a GPU. Rust reads the
//! programs' `const NAME: u32` values (workgroup and block sizes) through
//! [`Program::constant`] instead of repeating them.

use crate::gpu::Context;
use crate::{Error, Result};

/// Frame and draw uniforms, the scene vertex shader and lighting: the part every scene shader
/// imports (for apps that compose their own WGSL with Lamina's; Lamina's programs import it
/// with `#import shaders/common.wgsl`).
pub const COMMON: &str = include_str!("common.wgsl");
/// A vertex shader (`vs_fullscreen`) covering the target with one triangle.
pub const FULLSCREEN: &str = include_str!("fullscreen.wgsl");

/// Optional device capabilities a program needs (all others are baseline for Lamina).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Requires {
    /// `@early_depth_test(force)`: the `SHADER_EARLY_DEPTH_TEST` feature.
    pub early_depth_test: bool,
    /// `@builtin(sample_index)`: the `MULTISAMPLED_SHADING` downlevel capability.
    pub sample_rate_shading: bool,
    /// Subgroup operations in fragment shaders: the `SUBGROUP` feature (naga's `SUBGROUP`
    /// capability).
    pub subgroups: bool,
    /// `@builtin(primitive_index)`: the `PRIMITIVE_INDEX` feature (naga's `PRIMITIVE_INDEX`
    /// capability).
    pub primitive_index: bool,
}

/// One composed WGSL program: an entry file with its imports carried out for one variant.
#[derive(Clone, Copy, Debug)]
pub struct Program {
    /// The `#program` name of the entry file, e.g. `oit.linked_list.resolve`.
    pub name: &'static str,
    /// Unique label: the name plus `.value` for each variant not at its default (the shader
    /// module's label and cache key).
    pub label: &'static str,
    /// The entry file, relative to the crate's `src/`.
    pub entry: &'static str,
    /// The variant: `(VAR, value)` for each of the entry's `#variant` axes, sorted by name.
    pub defines: &'static [(&'static str, &'static str)],
    /// The program's module-scope `const NAME: u32` values.
    pub constants: &'static [(&'static str, u32)],
    /// Capabilities beyond the baseline, from the `#requires` lines of every part.
    pub requires: Requires,
    /// For a library that an app's shader includes (`#library CONST`): the `u32` constant the
    /// app's module must define. Libraries have no entry point. `None` for Lamina's programs.
    pub library: Option<&'static str>,
    /// The composed source.
    pub source: &'static str,
}

/// Every program, each variant once (composed by `build.rs`).
static PROGRAMS: &[Program] = include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// Every composed program, in entry-file order.
pub fn all() -> &'static [Program] {
    PROGRAMS
}

/// The program `name` in the variant `defines` (every `#variant` axis of its entry file, in any
/// order).
pub fn program(name: &str, defines: &[(&str, &str)]) -> Result<&'static Program> {
    PROGRAMS
        .iter()
        .find(|p| {
            p.name == name
                && p.defines.len() == defines.len()
                && defines.iter().all(|d| p.defines.contains(d))
        })
        .ok_or_else(|| Error::UnknownProgram {
            name: name.to_owned(),
            defines: defines.iter().map(|(k, v)| format!("{k}={v}")).collect(),
        })
}

impl Program {
    /// The value of the program's `const name: u32`.
    pub fn constant(&self, name: &str) -> Result<u32> {
        self.constants
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, v)| v)
            .ok_or_else(|| Error::UnknownProgram {
                name: format!("{} (const {name})", self.label),
                defines: Vec::new(),
            })
    }

    /// Compiles the program on `ctx`'s device, catching shader errors as [`crate::Error::Gpu`].
    /// A module that compiled cleanly is kept, so later calls on the same device reuse it.
    pub fn module(&self, ctx: &Context) -> Result<wgpu::ShaderModule> {
        compile(ctx, self.label, self.source)
    }
}

/// Compiles `source` under `label` (the cache key: one label, one source), catching shader
/// errors as [`crate::Error::Gpu`]; a module that compiled cleanly is reused by later calls.
pub fn compile(ctx: &Context, label: &str, source: &str) -> Result<wgpu::ShaderModule> {
    if let Some(module) = ctx.cached_shader_module(label) {
        return Ok(module);
    }
    let module = ctx.scoped(&format!("compiling shader {label}"), || {
        ctx.device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
    })?;
    ctx.keep_shader_module(label, &module);
    Ok(module)
}

#[cfg(test)]
mod tests;
