//! Materials: a glTF material's base colour (from `pbrMetallicRoughness` or
//! `KHR_materials_pbrSpecularGlossiness`), alpha mode, unlit flag, base colour texture (with its
//! `KHR_texture_transform`), and `KHR_materials_transmission` (with `KHR_materials_volume`) as a
//! multiply filter.

use crate::scene::gltf_loader::loader::Loader;
use crate::scene::gltf_loader::textures::ImageProblem;
use crate::scene::mesh::{AlphaMode, BlendMode, Material};

/// A `KHR_texture_transform`, baked into the texture coordinates at load:
/// `uv' = offset + R(rotation) · (scale ⊙ uv)`, with the extension's rotation matrix
/// (`u' = cos·u − sin·v`, `v' = sin·u + cos·v`, before the offset).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct UvTransform {
    pub(super) offset: [f32; 2],
    pub(super) rotation: f32,
    pub(super) scale: [f32; 2],
}

impl UvTransform {
    /// The transformed coordinate.
    pub(super) fn apply(&self, uv: [f32; 2]) -> [f32; 2] {
        let (s, c) = self.rotation.sin_cos();
        let (u, v) = (uv[0] * self.scale[0], uv[1] * self.scale[1]);
        [
            self.offset[0] + c * u - s * v,
            self.offset[1] + s * u + c * v,
        ]
    }
}

/// A converted material, with how the primitive's texture coordinates are read for it.
pub(super) struct Converted {
    pub(super) material: Material,
    /// The `TEXCOORD_n` set the base colour texture uses.
    pub(super) tex_coord_set: u32,
    /// The base colour texture's transform, to bake into the texture coordinates.
    pub(super) uv_transform: Option<UvTransform>,
}

/// How messages name a material.
fn label(m: &gltf::Material) -> String {
    match (m.name(), m.index()) {
        (Some(name), _) => format!("material '{name}'"),
        (None, Some(index)) => format!("material {index}"),
        (None, None) => "the default material".to_owned(),
    }
}

impl Loader<'_> {
    /// Converts a material; warns about what of it is not drawn.
    pub(super) fn material(
        &mut self,
        m: &gltf::Material,
    ) -> std::result::Result<Converted, String> {
        let name = label(m);
        let source = self.source();
        let pbr = m.pbr_metallic_roughness();
        // KHR_materials_pbrSpecularGlossiness: its diffuse is the base colour.
        let specular_glossiness = m.pbr_specular_glossiness();
        let (mut base_color, texture_info, factor_name) = match &specular_glossiness {
            Some(sg) => (sg.diffuse_factor(), sg.diffuse_texture(), "diffuseFactor"),
            None => (
                pbr.base_color_factor(),
                pbr.base_color_texture(),
                "baseColorFactor",
            ),
        };
        if !base_color.iter().all(|c| c.is_finite()) {
            return Err(format!("{factor_name} {base_color:?} is not finite"));
        }
        let mut alpha_mode = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => {
                base_color[3] = 1.0;
                AlphaMode::Opaque
            }
            gltf::material::AlphaMode::Mask => AlphaMode::Mask {
                cutoff: m.alpha_cutoff().unwrap_or(0.5),
            },
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let mut tex_coord_set = 0;
        let mut uv_transform = None;
        let mut base_color_texture = None;
        if let Some(info) = texture_info {
            let transform = info.texture_transform();
            tex_coord_set = transform
                .as_ref()
                .and_then(|t| t.tex_coord())
                .unwrap_or(info.tex_coord());
            let image = info.texture().source();
            let index = image.index();
            let what = |r: &str| format!("base colour texture (image {index}): {r}");
            if !self.textures.contains_key(&index) {
                let texture = match self.image(&image) {
                    Ok(texture) => Some(texture),
                    Err(ImageProblem::Refused(r)) => return Err(what(&r)),
                    Err(problem @ ImageProblem::Unusable(_)) => {
                        let r = problem.reason();
                        self.warnings.warn(format!(
                            "{source}: {name}: {}; drawn with the {factor_name} only",
                            what(r)
                        ));
                        None
                    }
                };
                self.textures.insert(index, texture);
            }
            if let Some(Some(texture)) = self.textures.get(&index) {
                // Each mesh holds its own copy: charge it before cloning.
                self.budget
                    .charge_texture(texture.rgba8.len())
                    .map_err(|r| what(&r))?;
                base_color_texture = Some(texture.clone());
                uv_transform = transform.map(|t| UvTransform {
                    offset: t.offset(),
                    rotation: t.rotation(),
                    scale: t.scale(),
                });
                if let Some(t) = &uv_transform {
                    let finite = t.offset.iter().chain(&t.scale).all(|x| x.is_finite());
                    if !finite || !t.rotation.is_finite() {
                        return Err(format!(
                            "KHR_texture_transform of the base colour texture is not finite: \
                             {t:?}"
                        ));
                    }
                }
            }
        }

        // KHR_materials_transmission: the light let through is a filter over what lies
        // behind: multiply with the (attenuated) base colour, strength = transmission.
        let mut blend = BlendMode::Over;
        if let Some(transmission) = m.transmission() {
            let factor = transmission.transmission_factor();
            if !(0.0..=1.0).contains(&factor) {
                return Err(format!(
                    "KHR_materials_transmission: transmissionFactor {factor} is outside [0, 1]"
                ));
            }
            if transmission.transmission_texture().is_some() {
                self.warnings.warn(format!(
                    "{source}: {name}: KHR_materials_transmission transmissionTexture is not \
                     supported; transmissionFactor {factor} is used everywhere"
                ));
            }
            if factor > 0.0 {
                let tint = self.volume_tint(m, &source, &name)?;
                for (c, t) in base_color.iter_mut().zip(tint) {
                    *c *= t;
                }
                base_color[3] *= factor;
                if let AlphaMode::Mask { cutoff } = alpha_mode {
                    self.warnings.warn(format!(
                        "{source}: {name}: alphaMode MASK (cutoff {cutoff}) with \
                         KHR_materials_transmission: drawn as a blended filter, without the \
                         cut-out"
                    ));
                }
                alpha_mode = AlphaMode::Blend;
                blend = BlendMode::Multiply;
                if factor < 1.0 {
                    self.warnings.warn(format!(
                        "{source}: {name}: KHR_materials_transmission factor {factor}: the \
                         transmitted light is drawn as a multiply filter of strength {factor}; \
                         the light the surface itself reflects is not drawn"
                    ));
                }
            }
        }

        // Emission: emissiveFactor × KHR_materials_emissive_strength (glTF 2.0 §3.9.5). An
        // emissiveTexture is not sampled; since the factor alone would light the whole surface
        // where the texture may light only part of it, a textured emission is left out.
        let strength = m.emissive_strength().unwrap_or(1.0);
        let factor = m.emissive_factor().map(|e| e * strength);
        let emissive = if m.emissive_texture().is_some() {
            if factor.iter().any(|&e| e != 0.0) {
                self.warnings.warn(format!(
                    "{source}: {name}: emissiveTexture is not supported; the surface emits no \
                     light (its emissiveFactor {factor:?} alone would light all of it)"
                ));
            }
            [0.0; 3]
        } else if factor.iter().all(|e| e.is_finite() && *e >= 0.0) {
            factor
        } else {
            return Err(format!(
                "{name}: emissive {factor:?} is not finite and non-negative"
            ));
        };

        Ok(Converted {
            material: Material {
                emissive,
                base_color,
                unlit: m.unlit(),
                alpha_mode,
                base_color_texture,
                blend,
                // glTF has no stencil state.
                stencil: None,
                double_sided: m.double_sided(),
            },
            tex_coord_set,
            uv_transform,
        })
    }

    /// The colour `KHR_materials_volume` lets through its thickness: Beer–Lambert,
    /// `attenuationColor^(thicknessFactor / attenuationDistance)` per channel; white without
    /// the extension, for a thin wall (thickness 0) or an infinite attenuation distance.
    fn volume_tint(
        &mut self,
        m: &gltf::Material,
        source: &str,
        name: &str,
    ) -> std::result::Result<[f32; 4], String> {
        let Some(volume) = m.volume() else {
            return Ok([1.0; 4]);
        };
        let color = volume.attenuation_color();
        let distance = volume.attenuation_distance();
        let thickness = volume.thickness_factor();
        if !color.iter().all(|c| (0.0..=1.0).contains(c)) || distance.is_nan() || distance <= 0.0 {
            return Err(format!(
                "KHR_materials_volume: attenuationColor {color:?} must lie in [0, 1] and \
                 attenuationDistance {distance} be positive"
            ));
        }
        if !thickness.is_finite() || thickness < 0.0 {
            return Err(format!(
                "KHR_materials_volume: thicknessFactor {thickness} must be finite and ≥ 0"
            ));
        }
        if volume.thickness_texture().is_some() {
            self.warnings.warn(format!(
                "{source}: {name}: KHR_materials_volume thicknessTexture is not supported; \
                 thicknessFactor {thickness} is used everywhere"
            ));
        }
        if thickness == 0.0 || distance.is_infinite() {
            return Ok([1.0; 4]);
        }
        let k = thickness / distance;
        Ok([color[0].powf(k), color[1].powf(k), color[2].powf(k), 1.0])
    }
}
