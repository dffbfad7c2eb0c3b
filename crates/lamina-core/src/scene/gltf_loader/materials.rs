//! Materials: a glTF material's base colour, alpha mode, unlit flag and base colour texture.

use crate::scene::gltf_loader::loader::Loader;
use crate::scene::mesh::{AlphaMode, BlendMode, Material};

impl Loader<'_> {
    /// Converts a material; also returns the texture coordinate set its base colour texture uses.
    pub(super) fn material(
        &mut self,
        m: &gltf::Material,
    ) -> std::result::Result<(Material, u32), String> {
        let pbr = m.pbr_metallic_roughness();
        let mut base_color = pbr.base_color_factor();
        if !base_color.iter().all(|c| c.is_finite()) {
            return Err(format!("baseColorFactor {base_color:?} is not finite"));
        }
        let alpha_mode = match m.alpha_mode() {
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
        let mut base_color_texture = None;
        if let Some(info) = pbr.base_color_texture() {
            tex_coord_set = info.tex_coord();
            let image = info.texture().source();
            let index = image.index();
            let what = |r: String| format!("base colour texture (image {index}): {r}");
            if !self.textures.contains_key(&index) {
                let texture = self.image(&image).map_err(what)?;
                self.textures.insert(index, texture);
            }
            if let Some(texture) = self.textures.get(&index) {
                // Each mesh holds its own copy: charge it before cloning.
                self.budget
                    .charge_texture(texture.rgba8.len())
                    .map_err(what)?;
                base_color_texture = Some(texture.clone());
            }
        }
        Ok((
            Material {
                base_color,
                unlit: m.unlit(),
                alpha_mode,
                base_color_texture,
                // Core glTF and its ratified extensions have no blend-mode field (BLEND is
                // "over"; transmission is not a blend mode): every material blends with "over".
                blend: BlendMode::Over,
                // glTF has no stencil state.
                stencil: None,
            },
            tex_coord_set,
        ))
    }
}
