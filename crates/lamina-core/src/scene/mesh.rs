//! Triangle meshes and their materials.

use crate::{Error, Result};

/// How a material's alpha is used (the glTF 2.0 `alphaMode` values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored; the surface is opaque.
    Opaque,
    /// Opaque where alpha ≥ `cutoff`, absent elsewhere.
    Mask {
        /// The alpha threshold (glTF's `alphaCutoff`, default 0.5).
        cutoff: f32,
    },
    /// Alpha-blended: drawn through order-independent transparency.
    Blend,
}

/// How a transparent fragment combines with what lies behind it, back to front (see
/// `docs/linked-list-oit.md`, "Programmable blending"). `c` is the fragment's linear colour, `α`
/// its straight alpha, `C_behind` the composite of everything behind it, per channel.
///
/// Exact techniques (linked-list, precalc) apply the mode in sorted order; the peers treat every
/// mode as [`BlendMode::Over`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BlendMode {
    /// `C = α·c + (1 − α)·C_behind`: ordinary transparency.
    #[default]
    Over,
    /// `C = C_behind + α·c`: light added on top (glows, fire); hides nothing behind it.
    Additive,
    /// `C = C_behind · (1 − α + α·c)`: a filter tinting what is behind (stained glass); adds no light.
    Multiply,
}

impl BlendMode {
    /// Every mode, in the order of their [`BlendMode::bits`].
    pub const ALL: [BlendMode; 3] = [BlendMode::Over, BlendMode::Additive, BlendMode::Multiply];

    /// The 2-bit code the GPU carries in a node (`0` over, `1` additive, `2` multiply).
    pub fn bits(self) -> u32 {
        match self {
            BlendMode::Over => 0,
            BlendMode::Additive => 1,
            BlendMode::Multiply => 2,
        }
    }

    /// The mode of a 2-bit code; the unused code 3 reads as [`BlendMode::Over`].
    pub fn from_bits(bits: u32) -> Self {
        match bits & 3 {
            1 => BlendMode::Additive,
            2 => BlendMode::Multiply,
            _ => BlendMode::Over,
        }
    }

    /// The name used in scene files: `"over"`, `"additive"` or `"multiply"`.
    pub fn name(self) -> &'static str {
        match self {
            BlendMode::Over => "over",
            BlendMode::Additive => "additive",
            BlendMode::Multiply => "multiply",
        }
    }

    /// The mode named `name` (as in scene files), or a message listing the valid names.
    pub fn from_name(name: &str) -> std::result::Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                format!(
                    "unknown blend mode {name:?}; expected \"over\", \"additive\" or \"multiply\""
                )
            })
    }

    /// Blends one straight-alpha fragment `[r, g, b, α]` over `behind` with this mode.
    pub fn blend(self, fragment: [f32; 4], behind: [f32; 3]) -> [f32; 3] {
        let a = fragment[3];
        [0, 1, 2].map(|k| match self {
            BlendMode::Over => a * fragment[k] + (1.0 - a) * behind[k],
            BlendMode::Additive => behind[k] + a * fragment[k],
            BlendMode::Multiply => behind[k] * (1.0 - a + a * fragment[k]),
        })
    }

    /// The fraction of the light behind a straight-alpha fragment `[r, g, b, α]` that passes
    /// it, per channel: the slope `b` of [`Self::blend`]'s affine map `C = a + b·C_behind`
    /// (`docs/linked-list-oit.md`, "Programmable blending"). Over passes `1 − α`, multiply
    /// `1 − α + α·c`, additive all of it. What the camera sees through a layer is what light
    /// crossing it keeps, so the GI passes filter light by it (`docs/indirect-illumination.md`,
    /// "Light through transparent surfaces"). Alpha is clamped to `[0, 1]` and colours to
    /// `≥ 0`, as the GPU clamps what it stores.
    pub fn transmittance(self, fragment: [f32; 4]) -> [f32; 3] {
        let a = fragment[3].clamp(0.0, 1.0);
        [0, 1, 2].map(|k| match self {
            BlendMode::Over => 1.0 - a,
            BlendMode::Additive => 1.0,
            BlendMode::Multiply => 1.0 - a + a * fragment[k].max(0.0),
        })
    }
}

impl std::fmt::Display for BlendMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An RGBA8 image, row-major, top row first. RGB is sRGB-encoded, alpha is linear (as in glTF).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// `width × height × 4` bytes.
    pub rgba8: Vec<u8>,
}

/// Surface appearance.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Linear RGB base colour and straight alpha (opacity).
    pub base_color: [f32; 4],
    /// Show the base colour as is, with no lighting.
    pub unlit: bool,
    /// How alpha is used.
    pub alpha_mode: AlphaMode,
    /// Optional base colour texture, multiplied with `base_color` (glTF semantics).
    pub base_color_texture: Option<Texture>,
    /// How the surface blends when it is transparent ([`AlphaMode::Blend`]).
    pub blend: BlendMode,
    /// How the mesh uses the stencil buffer: `None` ignores it (see [`Stencil`]).
    pub stencil: Option<Stencil>,
    /// Both faces are drawn (the default, and glTF's `doubleSided: true`); false culls the back
    /// faces (glTF's `doubleSided: false`: counter-clockwise triangles face the viewer), for
    /// opaque and transparent meshes alike, in every technique.
    pub double_sided: bool,
    /// Linear RGB radiance the surface emits towards the camera (glTF `emissiveFactor` ×
    /// `KHR_materials_emissive_strength`, MTL `Ke`), added to its shaded colour. It lights
    /// nothing else: emissive surfaces are not light sources for direct or indirect light.
    pub emissive: [f32; 3],
}

impl Default for Material {
    fn default() -> Self {
        Self {
            base_color: [0.8, 0.8, 0.8, 1.0],
            unlit: false,
            alpha_mode: AlphaMode::Opaque,
            base_color_texture: None,
            blend: BlendMode::Over,
            stencil: None,
            double_sided: true,
            emissive: [0.0; 3],
        }
    }
}

impl Material {
    /// A material of the given linear colour and opacity; below 1 it is transparent ([`AlphaMode::Blend`]).
    pub fn with_alpha(color: [f32; 3], alpha: f32) -> Self {
        Self {
            base_color: [color[0], color[1], color[2], alpha],
            alpha_mode: if alpha < 1.0 {
                AlphaMode::Blend
            } else {
                AlphaMode::Opaque
            },
            ..Self::default()
        }
    }
}

/// An indexed triangle mesh in world space. `normals` and `uvs` are per vertex, like `positions`.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Name, for messages and labels.
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, one per position (zeros when the source has none).
    pub uvs: Vec<[f32; 2]>,
    /// Three indices per triangle, counter-clockwise front faces.
    pub indices: Vec<u32>,
    /// Appearance.
    pub material: Material,
    /// Linear RGBA vertex colours (glTF `COLOR_0`), one per position, multiplying the base
    /// colour; empty when the source has none (white).
    pub colors: Vec<[f32; 4]>,
}

impl Mesh {
    /// Builds a mesh from positions and triangles, computing smooth area-weighted normals and zero UVs.
    pub fn from_triangles(
        name: &str,
        positions: Vec<[f32; 3]>,
        indices: Vec<u32>,
        material: Material,
    ) -> Self {
        let normals = smooth_normals(&positions, &indices);
        let uvs = vec![[0.0, 0.0]; positions.len()];
        Self {
            name: name.to_owned(),
            positions,
            normals,
            uvs,
            indices,
            material,
            colors: Vec::new(),
        }
    }

    /// True when the mesh goes through order-independent transparency.
    ///
    /// A stencil writer never is: it is drawn in the opaque pass (see [`Stencil::Write`]).
    pub fn is_transparent(&self) -> bool {
        self.material.alpha_mode == AlphaMode::Blend && !self.is_stencil_writer()
    }

    /// The fraction of light, per channel, that one layer of this mesh passes when it is a
    /// transparent mesh that filters light ([`Self::is_transparent`], and
    /// [`BlendMode::transmittance`] of its base colour below 1 in some channel); `None` for
    /// opaque meshes and for transparent ones that pass all light (additive, or α = 0).
    /// Textures and vertex colours are not read. The GI references and the indirect
    /// shadow's blocker triangles filter light through these (`docs/indirect-illumination.md`,
    /// "Light through transparent surfaces").
    pub fn filter_transmittance(&self) -> Option<[f32; 3]> {
        if !self.is_transparent() {
            return None;
        }
        let m = &self.material;
        let t = m.blend.transmittance(m.base_color);
        (t != [1.0; 3]).then_some(t)
    }

    /// True when the mesh writes the stencil buffer ([`Stencil::Write`]).
    pub fn is_stencil_writer(&self) -> bool {
        matches!(self.material.stencil, Some(Stencil::Write { .. }))
    }

    /// Checks that the mesh is drawable: non-empty, whole triangles, indices in range, every
    /// attribute finite and of matching length.
    pub fn validate(&self) -> Result<()> {
        let fail = |reason: String| Error::InvalidMesh {
            name: self.name.clone(),
            reason,
        };
        if self.positions.is_empty() || self.indices.is_empty() {
            return Err(fail("it has no triangles".into()));
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(fail(format!(
                "{} indices is not a whole number of triangles",
                self.indices.len()
            )));
        }
        if self.normals.len() != self.positions.len() || self.uvs.len() != self.positions.len() {
            return Err(fail("normals or uvs do not match the vertex count".into()));
        }
        if !self.colors.is_empty() && self.colors.len() != self.positions.len() {
            return Err(fail(format!(
                "{} vertex colours for {} vertices",
                self.colors.len(),
                self.positions.len()
            )));
        }
        if let Some(i) = self
            .indices
            .iter()
            .find(|&&i| i as usize >= self.positions.len())
        {
            return Err(fail(format!(
                "index {i} is out of range for {} vertices",
                self.positions.len()
            )));
        }
        let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
        if let Some(i) = self.positions.iter().position(|p| !finite(p)) {
            return Err(fail(format!(
                "vertex {i} has a non-finite position {:?}",
                self.positions[i]
            )));
        }
        if !self.normals.iter().all(|n| finite(n)) || !self.uvs.iter().all(|t| finite(t)) {
            return Err(fail("a normal or texture coordinate is not finite".into()));
        }
        if !self.colors.iter().all(|c| finite(c)) {
            return Err(fail("a vertex colour is not finite".into()));
        }
        if !finite(&self.material.base_color) {
            return Err(fail("the base colour is not finite".into()));
        }
        if !finite(&self.material.emissive) || self.material.emissive.iter().any(|&e| e < 0.0) {
            return Err(fail(format!(
                "the emissive colour {:?} is not finite and non-negative",
                self.material.emissive
            )));
        }
        if let Some(Stencil::Write {
            invisible: false, ..
        }) = self.material.stencil
        {
            if self.material.alpha_mode == AlphaMode::Blend {
                return Err(fail(
                    "a visible stencil writer must be opaque (the stencil is written in the opaque pass); make it invisible or opaque".into(),
                ));
            }
        }
        Ok(())
    }

    /// Applies `p ↦ p·scale`, then a rotation about +Y, then a translation, to positions and normals.
    pub fn transform(&mut self, translate: [f32; 3], scale: [f32; 3], rotate_y_degrees: f32) {
        let m = glam::Mat4::from_scale_rotation_translation(
            glam::Vec3::from(scale),
            glam::Quat::from_rotation_y(rotate_y_degrees.to_radians()),
            glam::Vec3::from(translate),
        );
        self.transform_by(&m);
    }

    /// Applies an affine matrix to positions and (through its inverse transpose) normals.
    /// A mirroring matrix also flips the winding so front faces stay counter-clockwise.
    pub fn transform_by(&mut self, m: &glam::Mat4) {
        let normal_matrix = glam::Mat3::from_mat4(*m).inverse().transpose();
        for p in &mut self.positions {
            *p = m.transform_point3(glam::Vec3::from(*p)).into();
        }
        for n in &mut self.normals {
            *n = (normal_matrix * glam::Vec3::from(*n))
                .normalize_or_zero()
                .into();
        }
        if glam::Mat3::from_mat4(*m).determinant() < 0.0 {
            for tri in self.indices.chunks_exact_mut(3) {
                tri.swap(1, 2);
            }
        }
    }

    /// Reorders the triangles: triangle `i` of the result is triangle `order[i]` of `self`.
    /// `order` must be a permutation of `0..triangle count`.
    pub fn reorder_triangles(&mut self, order: &[usize]) {
        let old = std::mem::take(&mut self.indices);
        self.indices = order
            .iter()
            .flat_map(|&t| old[3 * t..3 * t + 3].iter().copied())
            .collect();
    }
}

/// How a mesh uses the stencil buffer (8 bits per sample, cleared to 0 each frame).
///
/// Writers are drawn in the opaque pass, before every other opaque mesh; the stencil buffer is
/// read-only afterwards, so every transparent pass of every technique sees the same mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stencil {
    /// Where the mesh's fragments pass the depth test, the stencil becomes `reference`. Such a
    /// mesh is never transparent: it is drawn in the opaque pass before the other opaque meshes.
    Write {
        /// The value written.
        reference: u8,
        /// Write the stencil only: no colour, no depth (a mask, not a surface).
        invisible: bool,
    },
    /// The mesh's fragments are drawn only where the stencil compares `test` to `reference`;
    /// the stencil itself is left unchanged. Opaque and transparent meshes can both test.
    Test {
        /// The comparison.
        test: StencilTest,
        /// The value compared against.
        reference: u8,
    },
}

/// How a [`Stencil::Test`] mesh compares the stencil with its reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StencilTest {
    /// Drawn where the stencil equals the reference.
    Equal,
    /// Drawn where the stencil differs from the reference.
    NotEqual,
}

impl StencilTest {
    /// Every test, as named in scene files.
    pub const ALL: [StencilTest; 2] = [StencilTest::Equal, StencilTest::NotEqual];

    /// The name used in scene files: `"equal"` or `"not-equal"`.
    pub fn name(self) -> &'static str {
        match self {
            StencilTest::Equal => "equal",
            StencilTest::NotEqual => "not-equal",
        }
    }

    /// The test named `name` (as in scene files), or a message listing the valid names.
    pub fn from_name(name: &str) -> std::result::Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == name)
            .ok_or_else(|| {
                format!("unknown stencil test {name:?}; expected \"equal\" or \"not-equal\"")
            })
    }
}

impl std::fmt::Display for StencilTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Area-weighted vertex normals; vertices on no (non-degenerate) triangle get +Y.
pub fn smooth_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![glam::Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| positions.get(i as usize).copied());
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            continue;
        };
        let (a, b, c) = (
            glam::Vec3::from(a),
            glam::Vec3::from(b),
            glam::Vec3::from(c),
        );
        let n = (b - a).cross(c - a);
        if !n.is_finite() {
            continue;
        }
        for &i in tri {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(glam::Vec3::Y).into())
        .collect()
}

/// Bounds `(min, max)` of a set of points, or `None` when there are none.
pub fn bounds<'a>(points: impl Iterator<Item = &'a [f32; 3]>) -> Option<([f32; 3], [f32; 3])> {
    let mut it = points
        .filter(|p| p.iter().all(|x| x.is_finite()))
        .peekable();
    let first = **it.peek()?;
    let (mut min, mut max) = (first, first);
    for p in it {
        for k in 0..3 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    Some((min, max))
}
