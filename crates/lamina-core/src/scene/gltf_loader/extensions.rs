//! glTF extensions: which ones Lamina reads, an error for a required one it does not, and one
//! warning for each optional one it ignores.

use crate::scene::warnings::Once;

/// The extensions Lamina reads (see the module documentation of `gltf_loader` and
/// `docs/scene-format.md` for what it takes from each).
pub(super) const SUPPORTED: &[&str] = &[
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_texture_transform",
];

/// Refuses a file that requires (`extensionsRequired`) an extension Lamina does not read, naming
/// them and listing the supported ones; warns once for each optional one (`extensionsUsed`) it
/// ignores. `source` names the file in the warnings.
pub(super) fn check(
    json: &gltf::json::Root,
    source: &str,
    warnings: &mut Once,
) -> std::result::Result<(), String> {
    let unsupported = |name: &&String| !SUPPORTED.contains(&name.as_str());
    let mut required: Vec<&str> = Vec::new();
    for name in json.extensions_required.iter().filter(unsupported) {
        if !required.contains(&name.as_str()) {
            required.push(name);
        }
    }
    if !required.is_empty() {
        let (s, them) = if required.len() == 1 {
            ("", "it")
        } else {
            ("s", "them")
        };
        return Err(format!(
            "glTF: the file requires extension{s} {} (extensionsRequired), which Lamina does not \
             support, so it cannot be drawn without {them}; Lamina supports {}",
            required.join(", "),
            SUPPORTED.join(", ")
        ));
    }
    for name in json.extensions_used.iter().filter(unsupported) {
        warnings.warn(format!(
            "{source}: glTF extension {name} is not supported; what it adds is ignored (the file \
             does not require it)"
        ));
    }
    Ok(())
}
