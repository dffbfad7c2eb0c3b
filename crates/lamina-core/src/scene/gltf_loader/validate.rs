//! The checks that run before the `gltf` crate reads anything: the GLB header, `POSITION`
//! indices, buffer views and accessors, so that a hostile file gives an error, not a panic.

use gltf::accessor::{DataType, Dimensions};

/// Every primitive's `POSITION` must name an existing accessor: `gltf-json`'s validation
/// indexes the accessor list with it unchecked, and would panic.
pub(super) fn check_position_indices(json: &gltf::json::Root) -> std::result::Result<(), String> {
    use gltf::json::{mesh::Semantic, validation::Checked};
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions));
            if let Some(index) = position {
                if index.value() >= json.accessors.len() {
                    return Err(format!(
                        "glTF: mesh {m}, primitive {p}: POSITION names accessor {}, but there \
                         are {} accessors",
                        index.value(),
                        json.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Checks the 12-byte GLB header (when the file has one) so the crate's parser can trust it.
pub(super) fn check_glb_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err("the file is empty".into());
    }
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let word = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err("GLB: the file ends inside the 12-byte header".into());
    };
    if version != 2 {
        return Err(format!("GLB: version {version} is not supported (only 2)"));
    }
    if length < 20 {
        return Err(format!(
            "GLB: the header declares a total length of {length} bytes, too short for a JSON chunk"
        ));
    }
    if length as usize > bytes.len() {
        return Err(format!(
            "GLB: the header declares {length} bytes but the file has only {} (truncated?)",
            bytes.len()
        ));
    }
    Ok(())
}

/// Every buffer view must lie inside its buffer's declared length.
pub(super) fn check_views(document: &gltf::Document) -> std::result::Result<(), String> {
    for view in document.views() {
        let end = view.offset().checked_add(view.length());
        let limit = view.buffer().length();
        if end.is_none_or(|end| end > limit) {
            return Err(format!(
                "buffer view {} (offset {}, length {}) runs past the end of buffer {} ({limit} bytes)",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index()
            ));
        }
    }
    Ok(())
}

/// Checks that an accessor can be read as `what` without the crate tripping over it.
pub(super) fn check_accessor(
    accessor: &gltf::Accessor,
    what: &str,
    dimensions: Dimensions,
    types: &[DataType],
) -> std::result::Result<(), String> {
    let name = format!("{what} (accessor {})", accessor.index());
    if accessor.sparse().is_some() {
        return Err(format!("{name}: sparse accessors are not supported"));
    }
    let Some(view) = accessor.view() else {
        return Err(format!("{name}: it has no buffer view"));
    };
    if accessor.dimensions() != dimensions || !types.contains(&accessor.data_type()) {
        return Err(format!(
            "{name}: expected {dimensions:?} of {types:?}, found {:?} of {:?}",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("{name}: it has no elements"));
    }
    let size = accessor.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "{name}: byte stride {stride} is smaller than the element ({size} bytes)"
        ));
    }
    let needed = (count - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(size))
        .and_then(|n| n.checked_add(accessor.offset()));
    if needed.is_none_or(|n| n > view.length()) {
        return Err(format!(
            "{name}: {count} elements at offset {} do not fit in buffer view {} ({} bytes)",
            accessor.offset(),
            view.index(),
            view.length()
        ));
    }
    Ok(())
}
