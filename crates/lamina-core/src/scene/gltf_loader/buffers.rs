//! Buffers: the file, the GLB `BIN` chunk, `data:` URIs and external files, each checked
//! against its declared size before it is read.

use crate::scene::gltf_loader::uri::{base64_capacity, base64_decode, Uri};
use std::path::Path;

/// Largest glTF/GLB (or external buffer) file accepted.
pub(super) const MAX_FILE_BYTES: u64 = 1 << 31;

/// Reads a whole file, refusing absurdly large ones.
pub(super) fn read_limited(path: &Path) -> std::result::Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "the file is {} bytes; the limit is {MAX_FILE_BYTES}",
            meta.len()
        ));
    }
    std::fs::read(path).map_err(|e| e.to_string())
}

/// Loads every buffer (as `gltf::import_buffers` does), naming the buffer that fails. Each
/// buffer's `byteLength` is checked against its source's size before the source is read.
pub(super) fn load_buffers(
    document: &gltf::Document,
    base: Option<&Path>,
    mut blob: Option<Vec<u8>>,
) -> std::result::Result<Vec<gltf::buffer::Data>, String> {
    let mut out = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let index = buffer.index();
        let declared = buffer.length();
        let (source, data) = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let source = "the GLB BIN chunk".to_owned();
                let data = blob.take().ok_or_else(|| {
                    format!("buffer {index} ({source}): there is no BIN chunk (left) for it")
                })?;
                (source, data)
            }
            gltf::buffer::Source::Uri(uri) => match Uri::parse(uri)? {
                Uri::Data { payload, .. } => {
                    let source = "a data: URI".to_owned();
                    let most = base64_capacity(payload);
                    if most < declared {
                        return Err(format!(
                            "buffer {index} ({source}) declares byteLength {declared} but its \
                             payload holds at most {most} bytes"
                        ));
                    }
                    let data = base64_decode(payload)
                        .map_err(|r| format!("buffer {index} ({source}): {r}"))?;
                    (source, data)
                }
                Uri::File(file) => {
                    let source = format!("'{uri}'");
                    let data = read_external(&file, base, declared)
                        .map_err(|r| format!("buffer {index} ({source}): {r}"))?;
                    (source, data)
                }
            },
        };
        if data.len() < declared {
            return Err(format!(
                "buffer {index} ({source}) has {} bytes but declares byteLength {declared}",
                data.len()
            ));
        }
        out.push(gltf::buffer::Data(data));
    }
    Ok(out)
}

/// Reads an external file a buffer (`need` bytes) or an image (`need` 0) names, resolved against
/// `base`; refused without a base, and when it is not a regular file or has the wrong size.
pub(super) fn read_external(
    file: &Path,
    base: Option<&Path>,
    need: usize,
) -> std::result::Result<Vec<u8>, String> {
    let Some(base) = base else {
        return Err(
            "an external file cannot be read for a glTF loaded from memory \
                    (embed it in the BIN chunk or a data: URI)"
                .into(),
        );
    };
    let full = base.join(file);
    let meta = std::fs::metadata(&full).map_err(|e| format!("{}: {e}", full.display()))?;
    if !meta.is_file() || meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "{} is not a regular file of at most {MAX_FILE_BYTES} bytes",
            full.display()
        ));
    }
    if meta.len() < need as u64 {
        return Err(format!(
            "{} has {} bytes, fewer than the {need} declared",
            full.display(),
            meta.len()
        ));
    }
    std::fs::read(&full).map_err(|e| format!("{}: {e}", full.display()))
}
