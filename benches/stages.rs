//! criterion benchmarks of whole frames: the compute path, the CPU reference and the device's
//! own graphics pipeline (native) on the default scene.  Per-stage GPU times come from the
//! timestamp queries every compute frame returns (`fiatlux bench` reports them); criterion's
//! figures are wall times of whole `render` calls, read-back included.
//! See benches/README.md for how figures are taken.

use criterion::{criterion_group, criterion_main, Criterion};
use fiatlux::gpu::native::NativeRenderer;
use fiatlux::gpu::{Context, GpuRenderer};
use fiatlux::scene::Scene;
use std::sync::Arc;

fn frames(c: &mut Criterion) {
    let scene = Scene::default_scene();
    let (w, h) = (640, 360);
    // One device for both GPU-side renderers, as in `fiatlux bench`.
    let ctx = Arc::new(Context::new().expect("Vulkan device (run scripts/setup.sh)"));
    let mut gpu = GpuRenderer::with_context(ctx.clone()).expect("compute renderer");
    gpu.warm_up().expect("warm-up");
    let mut native = NativeRenderer::with_context(ctx).expect("native renderer");
    native.warm_up().expect("native warm-up");
    let mut group = c.benchmark_group("default_scene_640x360");
    group.sample_size(20);
    group.bench_function("gpu", |b| b.iter(|| gpu.render(&scene, w, h).unwrap()));
    group.bench_function("native", |b| {
        b.iter(|| native.render(&scene, w, h).unwrap())
    });
    group.bench_function("cpu", |b| {
        b.iter(|| fiatlux::render(&scene, w, h, fiatlux::Backend::Cpu).unwrap())
    });
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
