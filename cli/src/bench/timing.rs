//! The renderers of a benchmark run and the timed frames of one scene: gpu and native
//! interleaved frame by frame, the CPU reference after them, and one [`Record`] per backend.

use super::records::{stage_medians, ErrorFigures, Record, UnitCosts};
use super::{BenchBackend, BenchOptions, Summary};
use fiatlux::compare;
use fiatlux::gpu::native::NativeRenderer;
use fiatlux::gpu::{Context, GpuRenderer};
use fiatlux::reference::Reference;
use fiatlux::scene::Scene;
use fiatlux::{Frame, Outputs, Result, StageTimes};
use indicatif::ProgressBar;
use std::sync::Arc;
use std::time::Instant;

/// The shading model of every material, or "mixed".
fn shading_name(scene: &Scene) -> String {
    let mut names = scene.materials.iter().map(|m| m.shading.name());
    match names.next() {
        None => "phong".into(),
        Some(first) if names.all(|n| n == first) => first.into(),
        Some(_) => "mixed".into(),
    }
}

/// The renderers that could be created, with their compile times.
pub(super) struct Renderers {
    pub(super) gpu: Option<(GpuRenderer, f64)>,
    pub(super) native: Option<(NativeRenderer, f64)>,
    pub(super) device: String,
}

impl Renderers {
    pub(super) fn new(wanted: &[BenchBackend], bar: &ProgressBar) -> Renderers {
        let mut r = Renderers {
            gpu: None,
            native: None,
            device: "none".into(),
        };
        let want_gpu = wanted.contains(&BenchBackend::Gpu);
        let want_native = wanted.contains(&BenchBackend::Native);
        if !(want_gpu || want_native) {
            return r;
        }
        let ctx = match Context::new() {
            Ok(c) => Arc::new(c),
            Err(e) => {
                bar.suspend(|| eprintln!("warning: no Vulkan device, gpu and native skipped: {e}"));
                return r;
            }
        };
        r.device = format!("{} ({})", ctx.info.name, ctx.info.device_type);
        if want_gpu {
            let t = Instant::now();
            match GpuRenderer::with_context(ctx.clone()).and_then(|mut g| {
                g.warm_up()?;
                Ok(g)
            }) {
                Ok(g) => r.gpu = Some((g, ms_since(t))),
                Err(e) => bar.suspend(|| eprintln!("warning: gpu backend skipped: {e}")),
            }
        }
        if want_native {
            let t = Instant::now();
            match NativeRenderer::with_context(ctx).and_then(|mut n| {
                n.warm_up()?;
                Ok(n)
            }) {
                Ok(n) => r.native = Some((n, ms_since(t))),
                Err(e) => bar.suspend(|| eprintln!("warning: native backend skipped: {e}")),
            }
        }
        r
    }
}

/// The compute path's error for a scene it refuses at its sample count (before it renders
/// several samples a pixel), from a tiny frame; `None` when it renders it or is absent.
pub(super) fn gpu_refuses(r: &mut Renderers, scene: &Scene) -> Option<fiatlux::Error> {
    match r.gpu.as_mut() {
        Some((g, _)) if scene.antialias.samples > 1 => {
            g.render_with(scene, 16, 16, Outputs::COLOR).err()
        }
        _ => None,
    }
}

/// Milliseconds since `t`.
pub(super) fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Per scene, the milliseconds of each of its timed frames.
pub(super) type PerScene = Vec<Vec<f64>>;

/// Times `scenes` on `gpu` at `w` x `h` round by round: `rounds` rounds of one frame of each
/// scene in order, so that a drift of the machine's speed reaches every scene alike.  Per
/// scene, its frames' GPU times (the sum of the stage timestamps, or the wall time where the
/// device has no timestamps) and their `stage` times.
pub(super) fn interleaved_rounds(
    gpu: &mut GpuRenderer,
    scenes: &[&Scene],
    (w, h): (u32, u32),
    rounds: usize,
    stage: fiatlux::Stage,
) -> Result<(PerScene, PerScene)> {
    let mut totals = vec![Vec::new(); scenes.len()];
    let mut stages = vec![Vec::new(); scenes.len()];
    for _ in 0..rounds {
        for (k, scene) in scenes.iter().enumerate() {
            let t = Instant::now();
            let frame = gpu.render(scene, w, h)?;
            let wall = ms_since(t);
            match &frame.stats.stage_ms {
                Some(st) => {
                    totals[k].push(st.total());
                    stages[k].push(st[stage]);
                }
                None => totals[k].push(wall),
            }
        }
    }
    Ok((totals, stages))
}

/// Timings of one backend on one scene, and its last frame.
pub(super) struct Timed {
    pub(super) frame: Frame,
    pub(super) ms: Vec<f64>,
    pub(super) wall: Vec<f64>,
    pub(super) stages: Vec<StageTimes>,
}

impl Timed {
    fn new(frame: Frame) -> Self {
        Timed {
            frame,
            ms: Vec::new(),
            wall: Vec::new(),
            stages: Vec::new(),
        }
    }
}

/// Keeps `frame` as the latest of `slot` and returns the slot's timings.
fn keep(slot: &mut Option<Timed>, frame: Frame) -> &mut Timed {
    match slot {
        Some(t) => {
            t.frame = frame;
            t
        }
        None => slot.insert(Timed::new(frame)),
    }
}

/// Renders `scene` `warmup + frames` times with gpu and native, interleaved frame by frame so
/// that both see the same machine load; returns their timings.  The timed frames ask for the
/// colour only ([`Outputs::COLOR`]), as a user who wants the image would: native then runs
/// its plain pass (colour and depth), the compute path reads back no depth or ids.  The frame
/// kept for the comparisons is one more, untimed, with every output (native's: at one sample
/// per pixel; its multi-sampled frames give the colour only, and the last one is kept).
pub(super) fn time_gpu_native(
    r: &mut Renderers,
    scene: &Scene,
    (w, h): (u32, u32),
    frames: u32,
    warmup: u32,
    bar: &ProgressBar,
) -> Result<(Option<Timed>, Option<Timed>)> {
    let (mut gpu_t, mut native_t): (Option<Timed>, Option<Timed>) = (None, None);
    for i in 0..warmup + frames.max(1) {
        let timed = i >= warmup;
        if let Some((g, _)) = r.gpu.as_mut() {
            let t = Instant::now();
            let frame = g.render_with(scene, w, h, Outputs::COLOR)?;
            let wall = ms_since(t);
            let (gpu_ms, stages) = (frame.stats.gpu_ms, frame.stats.stage_ms.clone());
            let entry = keep(&mut gpu_t, frame);
            if timed {
                entry.wall.push(wall);
                entry.ms.push(gpu_ms.unwrap_or(wall));
                entry.stages.extend(stages);
            }
        }
        // The baseline draws no wireframe: such scenes are timed on the compute path only.
        if let Some((n, _)) = r.native.as_mut().filter(|_| scene.wireframe.is_none()) {
            let t = Instant::now();
            let frame = n.render_with(scene, w, h, Outputs::COLOR)?;
            let wall = ms_since(t);
            let gpu_ms = frame.stats.gpu_ms;
            let entry = keep(&mut native_t, frame);
            if timed {
                entry.wall.push(wall);
                entry.ms.push(gpu_ms.unwrap_or(wall));
            }
        }
        bar.tick();
    }
    // The frames the comparisons need: ids and depth too (native's ids pass), untimed.
    if let (Some((g, _)), Some(t)) = (r.gpu.as_mut(), gpu_t.as_mut()) {
        t.frame = g.render(scene, w, h)?;
    }
    if let (Some((n, _)), Some(t)) = (r.native.as_mut(), native_t.as_mut()) {
        if scene.antialias.samples == 1 {
            t.frame = n.render(scene, w, h)?;
        }
    }
    Ok((gpu_t, native_t))
}

/// Benchmarks one scene with every wanted backend.
pub(super) fn bench_scene(
    r: &mut Renderers,
    name: &str,
    scene: &Scene,
    size: (u32, u32),
    options: &BenchOptions,
    wanted: &[BenchBackend],
    bar: &ProgressBar,
) -> Result<Vec<Record>> {
    let (w, h) = size;
    bar.set_message(format!("{name} {w}x{h}"));
    let samples = scene.antialias.samples;
    // Native at the same count where its device renders it, skipped with a note otherwise.
    let mut native = None;
    if let Some((n, _)) = r
        .native
        .as_ref()
        .filter(|(n, _)| !n.sample_counts().contains(&samples))
    {
        bar.suspend(|| {
            eprintln!(
                "note: {name}: native skipped, its device renders {:?} samples per pixel, not {samples}",
                n.sample_counts()
            )
        });
        std::mem::swap(&mut native, &mut r.native);
    }
    let mut gpu = None;
    if let Some(e) = gpu_refuses(r, scene) {
        bar.suspend(|| eprintln!("note: {name}: gpu skipped at {samples} samples: {e}"));
        std::mem::swap(&mut gpu, &mut r.gpu);
    }
    let timed = time_gpu_native(r, scene, size, options.frames, options.warmup, bar);
    if native.is_some() {
        std::mem::swap(&mut native, &mut r.native);
    }
    if gpu.is_some() {
        std::mem::swap(&mut gpu, &mut r.gpu);
    }
    let (gpu_t, native_t) = timed?;

    // The reference: timed when cpu is wanted, computed once otherwise (errors need it).
    let cpu_wanted = wanted.contains(&BenchBackend::Cpu);
    let cpu_frames = if cpu_wanted { options.frames.max(1) } else { 1 };
    let mut cpu_ms = Vec::new();
    let mut reference = None;
    for _ in 0..cpu_frames {
        let t = Instant::now();
        let prepared = Reference::new(scene, w, h)?;
        let frame = prepared.render();
        cpu_ms.push(ms_since(t));
        reference = Some((prepared, frame));
        bar.tick();
    }
    let (reference, want) = reference.expect("at least one reference frame");

    let base = Record {
        scene: name.into(),
        width: w,
        height: h,
        samples,
        shading: shading_name(scene),
        lights: scene.lights.len() as u32,
        triangles: scene.triangle_count() as u64,
        frames: options.frames.max(1),
        ..Default::default()
    };
    let mut records = Vec::new();
    let summary = |v: &[f64]| {
        Summary::of(v).unwrap_or(Summary {
            median: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
        })
    };
    // What every backend's record has: the backend's name and its frame times.
    let timed = |backend: &str, ms: &[f64], wall_ms_median: f64| {
        let s = summary(ms);
        Record {
            backend: backend.into(),
            frame_ms: ms.to_vec(),
            ms_median: s.median,
            ms_min: s.min,
            ms_max: s.max,
            wall_ms_median,
            ..base.clone()
        }
    };
    // The comparison judges each pixel's samples; a frame without ids per sample (native's
    // multi-sampled frames) is timed only.
    let agreement = |frame: &Frame| -> Result<Option<ErrorFigures>> {
        if frame.triangle.is_empty() || frame.samples != want.samples {
            return Ok(None);
        }
        Ok(Some(ErrorFigures::from(&compare::compare(
            &reference, &want, frame,
        )?)))
    };
    let one_sample = |f: &dyn Fn() -> u64| (samples == 1).then(f);
    if let Some(t) = &gpu_t {
        records.push(Record {
            triangles_drawn: Some(t.frame.stats.triangles_drawn),
            compile_ms: r.gpu.as_ref().map(|g| g.1),
            stage_ms: stage_medians(&t.stages),
            error: agreement(&t.frame)?,
            counters: Some(t.frame.stats.clone()),
            unit_ns: stage_medians(&t.stages)
                .map(|st| UnitCosts::of(&st, &t.frame.stats, scene.lights.len() as u32)),
            ..timed("gpu", &t.ms, summary(&t.wall).median)
        });
    }
    if let Some(t) = &native_t {
        records.push(Record {
            shading: "phong".into(),
            compile_ms: r.native.as_ref().map(|n| n.1),
            error: agreement(&t.frame)?,
            native_coverage_diff_px: gpu_t
                .as_ref()
                .and_then(|g| one_sample(&|| t.frame.coverage_differences(&g.frame) as u64)),
            native_triangle_diff_px: gpu_t
                .as_ref()
                .and_then(|g| one_sample(&|| t.frame.differing_ids(&g.frame) as u64)),
            ..timed("native", &t.ms, summary(&t.wall).median)
        });
    }
    if cpu_wanted {
        records.push(Record {
            triangles_drawn: Some(want.stats.triangles_drawn),
            counters: Some(want.stats.clone()),
            ..timed("cpu", &cpu_ms, summary(&cpu_ms).median)
        });
    }
    Ok(records)
}
