//! Declarative adapter requirements: what a technique or pass needs, as data, checked in one
//! place, so a caller can test an adapter before creating anything and every refusal names the
//! missing capability and why it is needed.

/// One capability an adapter may lack.
#[derive(Clone, Copy, Debug)]
pub enum Capability {
    /// An optional wgpu feature (the device must be opened with it).
    Feature(wgpu::Features),
    /// A downlevel capability (missing on some GL and older backends).
    Downlevel(wgpu::DownlevelFlags),
    /// A texture format that allows `usages` on the adapter (GL adapters without
    /// `GL_EXT_color_buffer_float` cannot render to 32-bit float formats).
    Format {
        /// The format.
        format: wgpu::TextureFormat,
        /// The usages it must allow.
        usages: wgpu::TextureUsages,
    },
    /// A construct that the shader translation for `backend` cannot express: adapters on that
    /// backend lack it whatever their driver offers.
    NotOnBackend {
        /// The backend whose shader translation lacks the construct.
        backend: wgpu::Backend,
        /// The construct, e.g. "naga's GLSL output cannot read `@builtin(sample_mask)`".
        construct: &'static str,
    },
    /// A limit of at least `min`.
    Limit {
        /// The `wgpu::Limits` field.
        name: &'static str,
        /// Reads the field.
        get: fn(&wgpu::Limits) -> u64,
        /// The least value that works.
        min: u64,
    },
}

/// Fragment shaders write storage buffers (per-pixel lists, counters).
pub const FRAGMENT_STORAGE: Requirement = Requirement::downlevel(
    wgpu::DownlevelFlags::FRAGMENT_WRITABLE_STORAGE,
    "fragment shaders cannot write storage buffers",
);
/// 32-bit float colour targets blend (the peelers' depth and accumulation targets).
pub const FLOAT32_BLENDING: Requirement = Requirement::feature(
    wgpu::Features::FLOAT32_BLENDABLE,
    "32-bit float targets cannot blend",
);
/// Each colour target of a pass blends in its own way.
pub const INDEPENDENT_BLENDING: Requirement = Requirement::downlevel(
    wgpu::DownlevelFlags::INDEPENDENT_BLEND,
    "targets cannot blend independently",
);

/// Fragment shaders read the input sample mask (`@builtin(sample_mask)`): naga 30's GLSL output
/// assigns `gl_SampleMaskIn`, an `int[1]`, to a `uint`, which the GLSL compiler rejects.
pub const SAMPLE_MASK_INPUT: Requirement = Requirement::not_on_backend(
    wgpu::Backend::Gl,
    "naga's GLSL output cannot read `@builtin(sample_mask)` (it assigns `int[1] gl_SampleMaskIn` to a `uint`)",
    "the store pass cannot learn which MSAA samples a fragment covers",
);

/// A capability and why it is needed.
#[derive(Clone, Copy, Debug)]
pub struct Requirement {
    /// What the adapter must have.
    pub capability: Capability,
    /// What fails without it, in words.
    pub why: &'static str,
}

impl Requirement {
    /// `feature`, needed because `why`.
    pub const fn feature(feature: wgpu::Features, why: &'static str) -> Self {
        Self {
            capability: Capability::Feature(feature),
            why,
        }
    }

    /// The downlevel capability `flag`, needed because `why`.
    pub const fn downlevel(flag: wgpu::DownlevelFlags, why: &'static str) -> Self {
        Self {
            capability: Capability::Downlevel(flag),
            why,
        }
    }

    /// `format` allowing `usages`, needed because `why`.
    pub const fn format(
        format: wgpu::TextureFormat,
        usages: wgpu::TextureUsages,
        why: &'static str,
    ) -> Self {
        Self {
            capability: Capability::Format { format, usages },
            why,
        }
    }

    /// Any backend but `backend`, whose shader translation cannot express `construct`, needed
    /// because `why`.
    pub const fn not_on_backend(
        backend: wgpu::Backend,
        construct: &'static str,
        why: &'static str,
    ) -> Self {
        Self {
            capability: Capability::NotOnBackend { backend, construct },
            why,
        }
    }

    /// The limit `name` (read by `get`) at least `min`, needed because `why`.
    pub const fn limit(
        name: &'static str,
        get: fn(&wgpu::Limits) -> u64,
        min: u64,
        why: &'static str,
    ) -> Self {
        Self {
            capability: Capability::Limit { name, get, min },
            why,
        }
    }

    /// What `adapter` lacks of this requirement, if anything.
    pub fn missing_on(&self, adapter: &wgpu::Adapter) -> Option<Missing> {
        let capability = match self.capability {
            Capability::Feature(f) if !adapter.features().contains(f) => format!("feature {f}"),
            Capability::Downlevel(d) if !adapter.get_downlevel_capabilities().flags.contains(d) => {
                format!("downlevel {}", flag_names(d.iter_names()))
            }
            Capability::Format { format, usages }
                if !adapter
                    .get_texture_format_features(format)
                    .allowed_usages
                    .contains(usages) =>
            {
                format!("{format:?} with usages {}", flag_names(usages.iter_names()))
            }
            Capability::NotOnBackend { backend, construct }
                if adapter.get_info().backend == backend =>
            {
                format!("a backend other than {backend:?}: {construct}")
            }
            Capability::Limit { name, get, min } if get(&adapter.limits()) < min => {
                format!(
                    "{name} ≥ {min} (the adapter has {})",
                    get(&adapter.limits())
                )
            }
            _ => return None,
        };
        Some(Missing {
            capability,
            why: self.why.to_owned(),
        })
    }
}

/// The flag names of a bitflags `iter_names()`, e.g. `INDEPENDENT_BLEND | COMPUTE_SHADERS`.
fn flag_names<'a, F>(names: impl Iterator<Item = (&'a str, F)>) -> String {
    names.map(|(name, _)| name).collect::<Vec<_>>().join(" | ")
}

/// A capability an adapter lacks, and what fails without it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Missing {
    /// The capability, e.g. `feature FLOAT32_BLENDABLE` or `max_color_attachments ≥ 8 (the
    /// adapter has 4)`.
    pub capability: String,
    /// What fails without it.
    pub why: String,
}

impl std::fmt::Display for Missing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.why, self.capability)
    }
}

/// Every requirement of `requirements` that `adapter` does not meet (empty: it meets them all).
pub fn missing(adapter: &wgpu::Adapter, requirements: &[Requirement]) -> Vec<Missing> {
    requirements
        .iter()
        .filter_map(|r| r.missing_on(adapter))
        .collect()
}

/// The features of `requirements` missing from `device_features`, the features a device was
/// opened with (an adapter may have a feature that the device did not enable).
pub fn missing_on_device(
    device_features: wgpu::Features,
    requirements: &[Requirement],
) -> Vec<Missing> {
    requirements
        .iter()
        .filter_map(|r| match r.capability {
            Capability::Feature(f) if !device_features.contains(f) => Some(Missing {
                capability: format!("feature {f} on the device"),
                why: format!("{}; the device was opened without it", r.why),
            }),
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::flag_names;

    #[test]
    fn capabilities_are_named_by_their_flags() {
        assert_eq!(
            format!("{}", wgpu::Features::FLOAT32_BLENDABLE),
            "FLOAT32_BLENDABLE"
        );
        let flags = wgpu::DownlevelFlags::INDEPENDENT_BLEND | wgpu::DownlevelFlags::COMPUTE_SHADERS;
        assert_eq!(
            flag_names(flags.iter_names()),
            "COMPUTE_SHADERS | INDEPENDENT_BLEND"
        );
        assert_eq!(
            flag_names(wgpu::TextureUsages::RENDER_ATTACHMENT.iter_names()),
            "RENDER_ATTACHMENT"
        );
    }
}
