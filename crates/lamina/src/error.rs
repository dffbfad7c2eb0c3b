//! The error type of the `lamina` renderer.

use crate::gpu::requirements::Missing;

/// Everything the renderer can fail with. No wgpu error reaches wgpu's default panicking
/// handler: validation, out-of-memory and internal errors are caught by error scopes or the
/// uncaptured-error handler and come back as one of these.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// No GPU adapter (or none matching the requested name) could be found.
    #[error("{0}")]
    NoAdapter(String),
    /// The adapter lacks a feature, downlevel capability or limit that a technique needs.
    #[error("adapter '{adapter}' cannot run {technique}: {}", join(missing))]
    Unsupported {
        /// The adapter's name.
        adapter: String,
        /// The technique (or technique and setting) that was asked for.
        technique: String,
        /// Each missing capability and why it is needed.
        missing: Vec<Missing>,
    },
    /// A requested size is zero or beyond what the adapter allows.
    #[error("invalid size {width}×{height}: {reason}")]
    InvalidSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Which limit it breaks.
        reason: String,
    },
    /// The requested node pool does not fit the adapter's buffer limits.
    #[error("a node pool of {needed} bytes exceeds the adapter's limit of {limit} bytes")]
    PoolTooLarge {
        /// Bytes asked for.
        needed: u64,
        /// `min(max_storage_buffer_binding_size, max_buffer_size)`.
        limit: u64,
    },
    /// A settings value is out of range or does not fit the others.
    #[error("invalid {setting}: {reason}")]
    InvalidSetting {
        /// The setting at fault (the CLI names its flag).
        setting: Setting,
        /// Why, in words.
        reason: String,
    },
    /// A program was asked for in a variant its entry file does not declare (a bug in Lamina).
    #[error("no shader program {name} in the variant [{}]", defines.join(", "))]
    UnknownProgram {
        /// The program's name.
        name: String,
        /// The variant asked for, as `VAR=value`.
        defines: Vec<String>,
    },
    /// wgpu reported an error (validation, out of memory, internal) while doing `what`.
    #[error("GPU error while {what}: {message}")]
    Gpu {
        /// The operation that failed.
        what: String,
        /// wgpu's message.
        message: String,
    },
    /// The device could not allocate memory for `what`.
    #[error("out of GPU memory while {what}: {message}; try a smaller size or node pool")]
    OutOfMemory {
        /// The operation that failed.
        what: String,
        /// wgpu's message.
        message: String,
    },
    /// The device was lost (driver reset, `Device::destroy`, ...).
    #[error("the GPU device was lost: {0}")]
    DeviceLost(String),
    /// Waiting for the GPU or mapping a buffer failed or timed out.
    #[error("GPU readback failed: {0}")]
    Readback(String),
    /// Loading or validating a scene failed.
    #[error(transparent)]
    Scene(#[from] lamina_core::Error),
}

impl Error {
    /// [`Error::InvalidSetting`] for `setting`.
    pub fn invalid(setting: Setting, reason: impl Into<String>) -> Self {
        Error::InvalidSetting {
            setting,
            reason: reason.into(),
        }
    }

    /// [`Error::Unsupported`] with one missing capability.
    pub fn unsupported(
        adapter: impl Into<String>,
        technique: impl Into<String>,
        capability: impl Into<String>,
        why: impl Into<String>,
    ) -> Self {
        Error::Unsupported {
            adapter: adapter.into(),
            technique: technique.into(),
            missing: vec![Missing {
                capability: capability.into(),
                why: why.into(),
            }],
        }
    }
}

fn join(missing: &[Missing]) -> String {
    let parts: Vec<String> = missing.iter().map(Missing::to_string).collect();
    parts.join("; ")
}

/// Which setting an [`Error::InvalidSetting`] is about: a field of [`crate::Settings`] (or of
/// the GI settings), or the argument of a lower-level API.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Setting {
    /// [`crate::Settings::technique`].
    Technique,
    /// [`crate::Settings::pool_fragments`].
    PoolFragments,
    /// [`crate::Settings::tiles`].
    Tiles,
    /// [`crate::Settings::depth_test`].
    DepthTest,
    /// [`crate::Settings::capture_lists`].
    CaptureLists,
    /// [`crate::Settings::max_layers`].
    MaxLayers,
    /// [`crate::Settings::msaa`].
    Msaa,
    /// [`crate::Settings::alloc`].
    Alloc,
    /// [`crate::Settings::node_layout`].
    NodeLayout,
    /// [`crate::Settings::gi`]: one of the GI settings (the reason names which).
    Gi,
    /// The GI settings' RSM size.
    RsmSize,
    /// The scene's lights, where what they need (RSM layers: six per point light) does not fit
    /// the adapter.
    Lights,
    /// [`crate::Settings::output`].
    OutputView,
    /// A scene uploaded for other settings than the renderer's.
    SceneUpload,
    /// The arguments of [`crate::ppll::lists::Lists`].
    Lists,
    /// The plan of a [`crate::soak`] run.
    Soak,
    /// The target an embedded OIT component ([`crate::oit::embed`]) resolves onto.
    EmbedTarget,
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Setting::Technique => "technique",
            Setting::PoolFragments => "node pool size",
            Setting::Tiles => "tile count",
            Setting::DepthTest => "depth test",
            Setting::CaptureLists => "list capture",
            Setting::MaxLayers => "peeling layer limit",
            Setting::Msaa => "MSAA sample count",
            Setting::Alloc => "node allocation",
            Setting::NodeLayout => "node layout",
            Setting::Gi => "GI setting",
            Setting::RsmSize => "RSM size",
            Setting::Lights => "light count",
            Setting::OutputView => "output view",
            Setting::SceneUpload => "scene upload",
            Setting::Lists => "list arguments",
            Setting::Soak => "soak plan",
            Setting::EmbedTarget => "embedded OIT target",
        })
    }
}

/// `Result` with [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
