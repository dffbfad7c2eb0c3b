//! MTL texture statements (`map_Kd`, `map_d`): the file name and options of a statement, the
//! image read relative to the MTL's folder and decoded as glTF images are, and a `map_d` turned
//! into the alpha of the base colour texture.

use crate::scene::gltf_loader::{decode_texture, ImageProblem};
use crate::scene::mesh::{AlphaMode, Texture};
use std::path::{Path, PathBuf};

/// A texture statement's value: the options before the file name (as written) and the file.
#[derive(Debug, PartialEq)]
pub(super) struct MapStatement {
    /// `-o 0.5 0.5`, `-clamp on`, ...: read but not applied.
    pub(super) options: Vec<String>,
    /// The file name, relative to the MTL's folder (may contain spaces).
    pub(super) file: String,
}

/// How many arguments each MTL texture option takes (`-o`, `-s`, `-t` take one to three numbers).
fn option_arguments(option: &str) -> Option<(usize, usize)> {
    match option {
        "-blendu" | "-blendv" | "-boost" | "-cc" | "-clamp" | "-texres" | "-bm" | "-imfchan"
        | "-type" => Some((1, 1)),
        "-mm" => Some((2, 2)),
        "-o" | "-s" | "-t" => Some((1, 3)),
        _ => None,
    }
}

/// Splits a texture statement's value (`-s 2 2 wood grain.png`) into its options and its file.
pub(super) fn parse_map(value: &str) -> MapStatement {
    let words: Vec<&str> = value.split_whitespace().collect();
    let mut at = 0;
    let mut options = Vec::new();
    while let Some((least, most)) = words.get(at).and_then(|w| option_arguments(w)) {
        let mut end = at + 1 + least;
        while end < at + 1 + most && words.get(end).is_some_and(|w| w.parse::<f32>().is_ok()) {
            end += 1;
        }
        // Keep at least one word for the file name.
        let end = end.min(words.len().saturating_sub(1)).max(at + 1);
        options.push(words[at..end].join(" "));
        at = end;
    }
    MapStatement {
        options,
        file: words[at.min(words.len())..].join(" "),
    }
}

/// Reads and decodes the texture `file` relative to `folder` (`None`: an OBJ loaded from
/// memory, which has no folder). A `\` in the name (Windows exporters) is read as `/` when the
/// name as written does not exist.
pub(super) fn load_texture(
    folder: Option<&Path>,
    file: &str,
) -> std::result::Result<Texture, ImageProblem> {
    let Some(folder) = folder else {
        return Err(ImageProblem::Unusable(
            "an OBJ loaded from memory has no folder to read textures from".into(),
        ));
    };
    let mut path: PathBuf = folder.join(file);
    if !path.exists() && file.contains('\\') {
        path = folder.join(file.replace('\\', "/"));
    }
    let bytes = super::read_limited(&path).map_err(|e| ImageProblem::Unusable(e.to_string()))?;
    decode_texture(&bytes, None, Some(file))
}

/// Texel alphas of at most this (or at least 255 minus this) count as fully transparent (or
/// opaque) when deciding whether a `map_d` is a cut-out.
const BINARY_SLACK: u8 = 8;

/// The opacity a `map_d` texture gives each texel: its alpha channel when it has one that is not
/// all 255, else its luminance (Rec. 709 weights on the stored values).
pub(super) fn opacity_of(map: &Texture) -> Vec<u8> {
    let texels = map.rgba8.chunks_exact(4);
    if map.rgba8.chunks_exact(4).any(|t| t[3] != 255) {
        texels.map(|t| t[3]).collect()
    } else {
        texels
            .map(|t| {
                let y =
                    0.2126 * f32::from(t[0]) + 0.7152 * f32::from(t[1]) + 0.0722 * f32::from(t[2]);
                y.round().clamp(0.0, 255.0) as u8
            })
            .collect()
    }
}

/// The alpha mode a `map_d` of these opacities gives: a cut-out ([`AlphaMode::Mask`], cutoff
/// 0.5) when every texel is (within [`BINARY_SLACK`]) fully transparent or fully opaque, else
/// [`AlphaMode::Blend`].
pub(super) fn mode_of(opacity: &[u8]) -> AlphaMode {
    let binary = opacity
        .iter()
        .all(|&a| a <= BINARY_SLACK || a >= 255 - BINARY_SLACK);
    if binary {
        AlphaMode::Mask { cutoff: 0.5 }
    } else {
        AlphaMode::Blend
    }
}

/// Puts the `map_d` opacities (of a `width × height` map) into the alpha of `base` (the
/// `map_Kd` texture, resampled nearest when the sizes differ), or into a white texture of the
/// map's size when there is no `map_Kd`.
pub(super) fn with_alpha(
    base: Option<Texture>,
    opacity: &[u8],
    width: u32,
    height: u32,
) -> Texture {
    let mut base = base.unwrap_or_else(|| Texture {
        width,
        height,
        rgba8: vec![255; opacity.len() * 4],
    });
    let (bw, bh) = (base.width as usize, base.height as usize);
    let (w, h) = (width as usize, height as usize);
    for y in 0..bh {
        let sy = (y * h / bh).min(h - 1);
        for x in 0..bw {
            let sx = (x * w / bw).min(w - 1);
            base.rgba8[(y * bw + x) * 4 + 3] = opacity[sy * w + sx];
        }
    }
    base
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_statements_split_options_from_file_names() {
        assert_eq!(
            parse_map("wood.png"),
            MapStatement {
                options: vec![],
                file: "wood.png".into()
            }
        );
        assert_eq!(
            parse_map("-s 2 2 1 -clamp on my wood.png"),
            MapStatement {
                options: vec!["-s 2 2 1".into(), "-clamp on".into()],
                file: "my wood.png".into()
            }
        );
        assert_eq!(
            parse_map("-o 0.5 tex.jpg"),
            MapStatement {
                options: vec!["-o 0.5".into()],
                file: "tex.jpg".into()
            }
        );
    }

    #[test]
    fn opacity_comes_from_alpha_else_luminance_and_binary_maps_cut_out() {
        let grey = Texture {
            width: 2,
            height: 1,
            rgba8: vec![0, 0, 0, 255, 200, 200, 200, 255],
        };
        assert_eq!(opacity_of(&grey), vec![0, 200]);
        assert_eq!(mode_of(&opacity_of(&grey)), AlphaMode::Blend);
        let alpha = Texture {
            width: 2,
            height: 1,
            rgba8: vec![9, 9, 9, 0, 9, 9, 9, 250],
        };
        assert_eq!(opacity_of(&alpha), vec![0, 250]);
        assert_eq!(
            mode_of(&opacity_of(&alpha)),
            AlphaMode::Mask { cutoff: 0.5 }
        );
        // Resampled onto a 4×1 base: texels 0, 1 from the first map texel, 2, 3 from the second.
        let base = Texture {
            width: 4,
            height: 1,
            rgba8: vec![1; 16],
        };
        let out = with_alpha(Some(base), &[10, 20], 2, 1);
        assert_eq!(
            out.rgba8.chunks(4).map(|t| t[3]).collect::<Vec<_>>(),
            vec![10, 10, 20, 20]
        );
        assert_eq!(out.rgba8[0..3], [1, 1, 1]);
        let white = with_alpha(None, &[10, 20], 2, 1);
        assert_eq!(white.rgba8, vec![255, 255, 255, 10, 255, 255, 255, 20]);
    }
}
