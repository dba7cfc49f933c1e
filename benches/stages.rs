//! criterion benchmarks of whole frames on both backends (per-stage GPU times come from the
//! timestamp queries that every GPU frame returns; `fiatlux render --frames N` prints them).
//! See benches/README.md for how figures are taken.

use criterion::{criterion_group, criterion_main, Criterion};
use fiatlux::gpu::GpuRenderer;
use fiatlux::scene::Scene;

fn frames(c: &mut Criterion) {
    let scene = Scene::default_scene();
    let (w, h) = (640, 360);
    let mut gpu = GpuRenderer::new().expect("Vulkan device (run scripts/setup.sh)");
    gpu.warm_up().expect("warm-up");
    let mut group = c.benchmark_group("default_scene_640x360");
    group.sample_size(20);
    group.bench_function("gpu", |b| b.iter(|| gpu.render(&scene, w, h).unwrap()));
    group.bench_function("cpu", |b| {
        b.iter(|| fiatlux::render(&scene, w, h, fiatlux::Backend::Cpu).unwrap())
    });
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
