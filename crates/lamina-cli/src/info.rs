//! `lamina info`.

use anyhow::Result;

/// Prints every adapter with the features and limits Lamina uses, the techniques it supports and
/// whether it runs GI, then which adapter `lamina render` would choose.
pub fn run(adapter: Option<&str>) -> Result<()> {
    let instance = lamina::gpu::instance();
    let adapters = lamina::gpu::enumerate(&instance);
    if adapters.is_empty() {
        anyhow::bail!(lamina::gpu::INSTALL_HINT);
    }
    for (i, a) in adapters.iter().enumerate() {
        let r = lamina::gpu::adapter_report(a);
        println!(
            "adapter {i}: {} ({:?}, {:?}), driver: {} {}",
            r.info.name, r.info.backend, r.info.device_type, r.info.driver, r.info.driver_info
        );
        println!("  features:");
        for (name, present) in &r.features {
            println!("    {name:<40} {}", if *present { "yes" } else { "no" });
        }
        println!("  limits:");
        for (name, value) in &r.limits {
            println!("    {name:<40} {value}");
        }
        println!("  techniques:");
        for &technique in lamina::TechniqueKind::ALL {
            let missing = technique.missing_on(a);
            if missing.is_empty() {
                println!("    {:<40} supported", technique.name());
            } else {
                println!(
                    "    {:<40} unsupported: {}",
                    technique.name(),
                    crate::errors::missing_text(&missing)
                );
            }
        }
        let gi = lamina::gi::support::missing_on(a);
        if gi.is_empty() {
            println!("  GI: supported");
        } else {
            println!("  GI: unsupported: {}", crate::errors::missing_text(&gi));
        }
    }
    let chosen = lamina::gpu::choose_adapter(
        &instance,
        adapter,
        &lamina::TechniqueKind::LinkedList.requirements(),
    )?;
    let info = chosen.get_info();
    println!("chosen: {} ({:?})", info.name, info.backend);
    Ok(())
}
