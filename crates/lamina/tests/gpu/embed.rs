//! Lamina on an app's own device ([`Context::from_device`]) and the embeddable components'
//! refusals. The components' images are checked against the exact composite by
//! `examples/oit_in_your_pass.rs`, which `cargo test` runs.

use lamina::gpu::Context;
use lamina::oit::embed::{EmbedDescriptor, ExactOit, WeightedOit};
use lamina::Error;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// A device the app opens itself with `features`, and a count of the errors its own handler saw.
fn app_device(features: wgpu::Features) -> (Context, Arc<AtomicUsize>) {
    let lamina_ctx = super::common::context();
    let adapter = lamina_ctx.adapter.clone();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("app.device"),
        required_features: adapter.features() & features,
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .expect("the app's device");
    let seen = Arc::new(AtomicUsize::new(0));
    let counter = Arc::clone(&seen);
    device.on_uncaptured_error(Arc::new(move |_: wgpu::Error| {
        counter.fetch_add(1, Ordering::SeqCst);
    }));
    (Context::from_device(&adapter, &device, &queue), seen)
}

#[test]
fn lamina_keeps_the_apps_error_handler_and_scopes_its_own_errors() {
    let (ctx, seen) = app_device(wgpu::Features::SHADER_EARLY_DEPTH_TEST);
    assert!(!ctx.owns_device());
    // A buffer over the device's limit is a validation error inside Lamina's scope.
    let too_big = ctx.limits().max_buffer_size.saturating_add(1);
    let result = ctx.scoped("an oversized buffer", || {
        ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("too big"),
            size: too_big,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    });
    assert!(
        matches!(
            result,
            Err(Error::Gpu { .. }) | Err(Error::OutOfMemory { .. })
        ),
        "Lamina's scope caught it"
    );
    // An error of the app's own reaches the app's handler, which Lamina did not replace.
    let _mistake = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("the app's own mistake"),
        size: too_big,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("poll");
    assert_eq!(
        seen.load(Ordering::SeqCst),
        1,
        "the app's handler saw its own error only"
    );
}

#[test]
fn a_device_without_early_depth_is_refused_by_name() {
    let (ctx, _) = app_device(wgpu::Features::empty());
    let desc = EmbedDescriptor::new(32, 32, wgpu::TextureFormat::Rgba8Unorm);
    match ExactOit::new(&ctx, &desc) {
        Err(Error::Unsupported { missing, .. }) => assert!(
            missing
                .iter()
                .any(|m| m.capability.contains("SHADER_EARLY_DEPTH_TEST")),
            "{missing:?}"
        ),
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("created without the feature its store needs"),
    }
    assert!(!ExactOit::missing(&ctx).is_empty());
}

#[test]
fn bad_descriptors_and_targets_get_clear_errors() {
    let (ctx, _) = app_device(wgpu::Features::SHADER_EARLY_DEPTH_TEST);
    if !ExactOit::missing(&ctx).is_empty() {
        println!("skipped: this adapter lacks {:?}", ExactOit::missing(&ctx));
        return;
    }
    let desc = EmbedDescriptor::new(32, 32, wgpu::TextureFormat::Rgba8Unorm);
    let zero = EmbedDescriptor {
        width: 0,
        ..desc.clone()
    };
    assert!(matches!(
        ExactOit::new(&ctx, &zero),
        Err(Error::InvalidSize { .. })
    ));
    let three = EmbedDescriptor {
        samples: 3,
        ..desc.clone()
    };
    assert!(matches!(
        ExactOit::new(&ctx, &three),
        Err(Error::InvalidSetting { .. })
    ));
    let empty_pool = EmbedDescriptor {
        pool_fragments: Some(0),
        ..desc.clone()
    };
    assert!(matches!(
        ExactOit::new(&ctx, &empty_pool),
        Err(Error::InvalidSetting { .. })
    ));
    let msaa = EmbedDescriptor {
        samples: 4,
        ..desc.clone()
    };
    assert!(
        matches!(
            WeightedOit::new(&ctx, &msaa),
            Err(Error::InvalidSetting { .. })
        ),
        "weighted blended composites single-sample targets only"
    );
    // A resolve onto a target of another size is refused before anything is recorded.
    let mut oit = ExactOit::new(&ctx, &desc).expect("component");
    let other = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("app.other"),
        size: wgpu::Extent3d {
            width: 16,
            height: 32,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let mut encoder = ctx.device.create_command_encoder(&Default::default());
    match oit.resolve(&ctx, &mut encoder, &other, None) {
        Err(Error::InvalidSetting { reason, .. }) => assert!(reason.contains("16x32"), "{reason}"),
        other => panic!("expected a clear refusal, got {:?}", other.err()),
    }
    assert_eq!(oit.frames(), 0);
    // Tiles out of range, and a per-pixel MSAA resolve without its resolve target, are refused
    // before any strip is recorded (the draw callback never runs).
    let target = |samples| {
        ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("app.color"),
            size: wgpu::Extent3d {
                width: 32,
                height: 32,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: samples,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
    };
    let color = target(1);
    for tiles in [0, 33] {
        let drawn = oit.render_tiled(&ctx, &mut encoder, &color, None, tiles, |_, _| {
            panic!("a strip was drawn with {tiles} tiles")
        });
        assert!(
            matches!(drawn, Err(Error::InvalidSetting { .. })),
            "{tiles} tiles: {:?}",
            drawn.err()
        );
    }
    let per_pixel = EmbedDescriptor {
        samples: 4,
        msaa_resolve: lamina::MsaaResolve::PerPixel,
        ..desc.clone()
    };
    let mut oit = ExactOit::new(&ctx, &per_pixel).expect("component");
    let drawn = oit.render_tiled(&ctx, &mut encoder, &target(4), None, 2, |_, _| {
        panic!("a strip was drawn without the resolve target")
    });
    match drawn {
        Err(Error::InvalidSetting { reason, .. }) => {
            assert!(reason.contains("resolve target"), "{reason}")
        }
        other => panic!("expected a clear refusal, got {:?}", other.err()),
    }
}
