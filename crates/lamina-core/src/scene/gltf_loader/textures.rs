//! Base colour textures: an image fetched, its size checked, decoded and converted to RGBA8.

use crate::scene::budget::{MAX_IMAGE_BYTES, MAX_IMAGE_SIDE};
use crate::scene::gltf_loader::buffers::read_external;
use crate::scene::gltf_loader::loader::Loader;
use crate::scene::gltf_loader::uri::{base64_decode, truncated, Uri};
use crate::scene::mesh::Texture;
use std::borrow::Cow;

/// Why an image cannot be used.
#[derive(Debug)]
pub(in crate::scene) enum ImageProblem {
    /// The image cannot be had or decoded (not PNG or JPEG, e.g. KTX2; corrupt; a missing
    /// file): the material is drawn without it, with a warning.
    Unusable(String),
    /// The image breaks a size limit or the file's structure: the load is an error.
    Refused(String),
}

impl ImageProblem {
    /// The reason in words.
    pub(in crate::scene) fn reason(&self) -> &str {
        match self {
            ImageProblem::Unusable(r) | ImageProblem::Refused(r) => r,
        }
    }
}

impl Loader<'_> {
    /// Fetches, checks and decodes one image into RGBA8.
    pub(super) fn image(&self, image: &gltf::Image) -> std::result::Result<Texture, ImageProblem> {
        use ImageProblem::{Refused, Unusable};
        // From the JSON, not `Image::source`, which unwraps a missing `uri` or `mimeType`
        // (found by fuzzing).
        let json = self
            .document
            .as_json()
            .images
            .get(image.index())
            .ok_or_else(|| Refused("it does not exist".into()))?;
        let mime_type = json.mime_type.as_ref().map(|m| m.0.as_str());
        let (encoded, mime, name): (Cow<[u8]>, Option<&str>, Option<&str>) =
            match (&json.buffer_view, &json.uri) {
                (Some(index), _) => {
                    let view = self.document.views().nth(index.value()).ok_or_else(|| {
                        Refused(format!("buffer view {} does not exist", index.value()))
                    })?;
                    let data = self.buffers.get(view.buffer().index()).ok_or_else(|| {
                        Refused(format!("buffer {} is missing", view.buffer().index()))
                    })?;
                    let bytes = view
                        .offset()
                        .checked_add(view.length())
                        .and_then(|end| data.0.get(view.offset()..end))
                        .ok_or_else(|| {
                            Refused(format!(
                                "buffer view {} lies outside its buffer",
                                view.index()
                            ))
                        })?;
                    (Cow::Borrowed(bytes), mime_type, None)
                }
                (None, Some(uri)) => match Uri::parse(uri).map_err(Refused)? {
                    Uri::Data { mime, payload } => (
                        Cow::Owned(base64_decode(payload).map_err(Refused)?),
                        mime_type.or(mime),
                        None,
                    ),
                    Uri::File(file) => (
                        Cow::Owned(
                            read_external(&file, self.base, 0)
                                .map_err(|r| Unusable(format!("'{}': {r}", truncated(uri))))?,
                        ),
                        mime_type,
                        Some(uri.as_str()),
                    ),
                },
                (None, None) => {
                    return Err(Refused(
                        "the image has neither a bufferView nor a uri".into(),
                    ))
                }
            };
        decode_texture(&encoded, mime, name)
    }
}

/// Decodes an encoded PNG or JPEG (format from `mime`, else `name`'s extension, else the data's
/// signature) into an RGBA8 texture, its size checked before it is decoded. The image loading
/// every loader shares.
pub(in crate::scene) fn decode_texture(
    encoded: &[u8],
    mime: Option<&str>,
    name: Option<&str>,
) -> std::result::Result<Texture, ImageProblem> {
    let format = image_format(mime, name, encoded).map_err(ImageProblem::Unusable)?;
    let data = decode_image(encoded, format)?;
    to_rgba8(&data).map_err(ImageProblem::Unusable)
}

/// Refuses images larger than [`MAX_IMAGE_SIDE`] per side or [`MAX_IMAGE_BYTES`] as RGBA8.
pub(super) fn check_image_size(width: u32, height: u32) -> std::result::Result<(), String> {
    let bytes = u64::from(width)
        .saturating_mul(u64::from(height))
        .saturating_mul(4);
    if width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE || bytes > MAX_IMAGE_BYTES as u64 {
        return Err(format!(
            "the image is {width}×{height} ({bytes} bytes as RGBA8); the limits are \
             {MAX_IMAGE_SIDE} texels per side and {MAX_IMAGE_BYTES} bytes"
        ));
    }
    Ok(())
}

/// Decodes a PNG or JPEG, reading its size from the header and checking it first.
pub(super) fn decode_image(
    encoded: &[u8],
    format: image::ImageFormat,
) -> std::result::Result<gltf::image::Data, ImageProblem> {
    use gltf::image::Format;
    use image::DynamicImage as Dyn;
    use ImageProblem::{Refused, Unusable};
    let reader = || image::ImageReader::with_format(std::io::Cursor::new(encoded), format);
    let (width, height) = reader()
        .into_dimensions()
        .map_err(|e| Unusable(format!("{format:?} header: {e}")))?;
    check_image_size(width, height).map_err(Refused)?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    // 16-bit images decode to twice the RGBA8 size.
    limits.max_alloc = Some(2 * MAX_IMAGE_BYTES as u64);
    let mut decoder = reader();
    decoder.limits(limits);
    let decoded = decoder
        .decode()
        .map_err(|e| Unusable(format!("{format:?} decoding: {e}")))?;
    let wide = |pixels: Vec<u16>| pixels.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let (format, pixels) = match decoded {
        Dyn::ImageLuma8(i) => (Format::R8, i.into_raw()),
        Dyn::ImageLumaA8(i) => (Format::R8G8, i.into_raw()),
        Dyn::ImageRgb8(i) => (Format::R8G8B8, i.into_raw()),
        Dyn::ImageRgba8(i) => (Format::R8G8B8A8, i.into_raw()),
        Dyn::ImageLuma16(i) => (Format::R16, wide(i.into_raw())),
        Dyn::ImageLumaA16(i) => (Format::R16G16, wide(i.into_raw())),
        Dyn::ImageRgb16(i) => (Format::R16G16B16, wide(i.into_raw())),
        Dyn::ImageRgba16(i) => (Format::R16G16B16A16, wide(i.into_raw())),
        other => (Format::R8G8B8A8, other.to_rgba8().into_raw()),
    };
    Ok(gltf::image::Data {
        pixels,
        format,
        width,
        height,
    })
}

/// The image format from a MIME type, else a file name's extension, else the data's signature;
/// only PNG and JPEG are read.
pub(super) fn image_format(
    mime: Option<&str>,
    name: Option<&str>,
    encoded: &[u8],
) -> std::result::Result<image::ImageFormat, String> {
    use image::ImageFormat::{Jpeg, Png};
    match mime {
        Some("image/png") => return Ok(Png),
        Some("image/jpeg") => return Ok(Jpeg),
        _ => {}
    }
    let extension = name
        .and_then(|n| n.rsplit('.').next())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("png") => return Ok(Png),
        Some("jpg" | "jpeg") => return Ok(Jpeg),
        _ => {}
    }
    match image::guess_format(encoded) {
        Ok(f @ (Png | Jpeg)) => Ok(f),
        _ => Err(format!(
            "the image is neither PNG nor JPEG (MIME type {})",
            mime.unwrap_or("not given")
        )),
    }
}

/// Converts decoded image data of any 8- or 16-bit layout to RGBA8.
pub(super) fn to_rgba8(data: &gltf::image::Data) -> std::result::Result<Texture, String> {
    use gltf::image::Format;
    let (channels, bytes_per_channel) = match data.format {
        Format::R8 => (1, 1),
        Format::R8G8 => (2, 1),
        Format::R8G8B8 => (3, 1),
        Format::R8G8B8A8 => (4, 1),
        Format::R16 => (1, 2),
        Format::R16G16 => (2, 2),
        Format::R16G16B16 => (3, 2),
        Format::R16G16B16A16 => (4, 2),
        other => return Err(format!("pixel format {other:?} is not supported")),
    };
    let texels = (data.width as usize)
        .checked_mul(data.height as usize)
        .ok_or("the image is too large")?;
    let expected = texels
        .checked_mul(channels * bytes_per_channel)
        .ok_or("the image is too large")?;
    if texels == 0 || data.pixels.len() != expected {
        return Err(format!(
            "{}×{} {:?} needs {expected} bytes, found {}",
            data.width,
            data.height,
            data.format,
            data.pixels.len()
        ));
    }
    let mut rgba8 = Vec::with_capacity(texels * 4);
    let texel_bytes = channels * bytes_per_channel;
    for texel in data.pixels.chunks_exact(texel_bytes) {
        // 16-bit channels are native-endian u16; keep the high byte.
        let channel = |c: usize| -> u8 {
            if bytes_per_channel == 1 {
                texel[c]
            } else {
                (u16::from_ne_bytes([texel[2 * c], texel[2 * c + 1]]) >> 8) as u8
            }
        };
        let px = match channels {
            1 => [channel(0), channel(0), channel(0), 255],
            // Two channels are luminance + alpha (how the crate decodes grey-alpha PNGs).
            2 => [channel(0), channel(0), channel(0), channel(1)],
            3 => [channel(0), channel(1), channel(2), 255],
            _ => [channel(0), channel(1), channel(2), channel(3)],
        };
        rgba8.extend_from_slice(&px);
    }
    Ok(Texture {
        width: data.width,
        height: data.height,
        rgba8,
    })
}
