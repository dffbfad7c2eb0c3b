//! wgpu errors come back as `lamina::Error` values; none reaches wgpu's panicking default handler.

use crate::common;

#[test]
fn a_shader_error_is_a_result() {
    let ctx = common::context();
    match lamina::shaders::compile(&ctx, "test.broken", "fn broken( {") {
        Err(lamina::Error::Gpu { what, message }) => {
            assert!(what.contains("test.broken"), "{what}");
            assert!(!message.is_empty());
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("a broken shader compiled"),
    }
    // The device is still usable afterwards.
    assert!(ctx.check_faults().is_ok());
}

#[test]
fn a_validation_error_is_a_result() {
    let ctx = common::context();
    let result = ctx.scoped("creating an invalid buffer", || {
        // Mapped at creation requires a size that is a multiple of 4.
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("test.invalid"),
            size: 3,
            usage: wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: true,
        })
    });
    match result {
        Err(lamina::Error::Gpu { what, .. }) => assert_eq!(what, "creating an invalid buffer"),
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("an invalid buffer was accepted"),
    }
}
