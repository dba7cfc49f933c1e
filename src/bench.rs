//! The headless benchmark: run time against error, side by side with the device's own
//! rasterizer.
//!
//! [`run`] renders each scene with the chosen backends — the compute path
//! ([`crate::gpu::GpuRenderer`]), the CPU reference ([`crate::reference`]) and the device's own
//! graphics pipeline ([`crate::gpu::native::NativeRenderer`]) — and reports per run: the
//! median, minimum and maximum frame time over the timed frames (after warm-up frames), the
//! shader compile time on its own, the per-stage GPU times, the triangles in and drawn, the
//! error against the CPU reference ([`crate::compare::compare`]) and, for native, how many
//! pixels its coverage differs from the compute path's.
//!
//! Frame times (`ms_*`) are GPU timestamps where there are any: for the compute path the span
//! of its five stages (the buffer clears before the first stage are not in it), for native the
//! render pass including its clears; read-back is in neither.  The CPU reference's are wall
//! times of a whole render.  `wall_ms_median` is the wall time of the whole `render` call for
//! every backend (upload, submission, wait, read-back).
//!
//! The **sweep** renders icospheres of increasing subdivision level against the analytic
//! sphere they approximate: silhouette error is the number of pixels whose coverage differs
//! from the exact disc (a ray-sphere intersection per pixel centre, in f64), shading error the
//! colour difference from the true sphere shaded in f64 with its exact normal, over the pixels
//! both cover.  The compute path runs every level with each shading model (flat, Gouraud,
//! Phong); native runs Phong, the only model its fragment shader evaluates.  [`BenchOptions`]'s
//! `plot` draws time against error as a PNG.
//!
//! The **ablation** ([`run_ablation`], `fiatlux bench --ablation`) measures what each skip of
//! the compute path ([`Skips`]) saves: for the Stanford bunny and [`away_scene`] (objects
//! mostly beside and behind the camera, for the culling skips), one renderer renders with every
//! skip on, then with each skip of [`Skips::each_off`] off in turn, then with every skip off,
//! each after its own untimed warm-up frame (a configuration's shader variants compile at first
//! use).  Per configuration it reports the median wall time of a render call, the median GPU
//! time (the sum of the stage timestamps), the stages, the ratio to every skip on, the frame's
//! counters, and whether every frame's colour and triangle ids are byte-identical to those with
//! every skip on (a skip must not change a pixel).
//!
//! ```no_run
//! let records = fiatlux::bench::run(&fiatlux::bench::BenchOptions {
//!     frames: 3,
//!     json: Some("bench.json".into()),
//!     ..Default::default()
//! })?;
//! # Ok::<(), fiatlux::Error>(())
//! ```

use crate::abi::NO_TRIANGLE;
use crate::compare;
use crate::gpu::native::NativeRenderer;
use crate::gpu::{Context, GpuRenderer, Skips};
use crate::reference::Reference;
use crate::scene::presets::{
    away_scene, default_set, load, ring_lights, sweep_scene, SceneSpec, SHARED_MESHES, SWEEP_RADIUS,
};
use crate::scene::{procedural, Scene, Shading};
use crate::{raster, Error, Frame, FrameStats, Result, StageTimes};
use glam::{DMat4, DVec3, DVec4};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// A renderer the benchmark can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BenchBackend {
    /// The Vulkan compute rasterizer.
    Gpu,
    /// The CPU reference.
    Cpu,
    /// The device's own graphics pipeline.
    Native,
}

impl BenchBackend {
    /// Every backend, in the order runs are made and reported.
    pub const ALL: [BenchBackend; 3] = [BenchBackend::Gpu, BenchBackend::Native, BenchBackend::Cpu];

    /// Lower-case name, as the command line and the JSON spell it.
    pub fn name(self) -> &'static str {
        match self {
            BenchBackend::Gpu => "gpu",
            BenchBackend::Cpu => "cpu",
            BenchBackend::Native => "native",
        }
    }
}

impl std::fmt::Display for BenchBackend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for BenchBackend {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        BenchBackend::ALL
            .into_iter()
            .find(|b| b.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown backend {s:?}: expected gpu, cpu or native"))
    }
}

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// OBJ files (or scene files, `.json`); empty: the default set ([`default_set`]).
    pub meshes: Vec<PathBuf>,
    /// Image width; `None`: each scene's own (1920 for the bunny, 1280 otherwise).
    pub width: Option<u32>,
    /// Image height; `None`: each scene's own (1080 for the bunny, 720 otherwise).
    pub height: Option<u32>,
    /// Replace every scene's lights with this many point lights around its bounding sphere
    /// ([`ring_lights`]).
    pub lights: Option<u32>,
    /// Timed frames per scene and backend.
    pub frames: u32,
    /// Untimed frames before them, per scene and backend (lavapipe compiles shader variants
    /// when first used; buffers are sized in the first frame).
    pub warmup: u32,
    /// Backends to run; empty: all.
    pub backends: Vec<BenchBackend>,
    /// Write the records (with the device and environment) to this JSON file.
    pub json: Option<PathBuf>,
    /// Draw the sweep, time against error, to this PNG file (needs `sweep`).
    pub plot: Option<PathBuf>,
    /// Run the icosphere sweep.
    pub sweep: bool,
    /// Highest icosphere subdivision level of the sweep (20 * 4^level triangles).
    pub sweep_max_level: u32,
    /// Image size of the sweep; `None`: `width` x `height`, or 960x540.
    pub sweep_size: Option<(u32, u32)>,
    /// Show a progress bar on stderr (only drawn when stderr is a terminal).
    pub progress: bool,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            meshes: Vec::new(),
            width: None,
            height: None,
            lights: None,
            frames: 5,
            warmup: 1,
            backends: Vec::new(),
            json: None,
            plot: None,
            sweep: true,
            sweep_max_level: 7,
            sweep_size: None,
            progress: true,
        }
    }
}

/// Error against the CPU reference (see [`compare::Agreement`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ErrorFigures {
    /// Pixels covered by one frame and not the other.
    pub coverage_px: u64,
    /// Pixels whose visible triangle differs beyond a depth tie.
    pub visibility_px: u64,
    /// Pixels whose visible triangle differs within a depth tie.
    pub tie_px: u64,
    /// Largest colour difference (1/255 steps) where the triangle agrees.
    pub max_abs: u8,
    /// RMS colour difference (1/255 steps) where the triangle agrees.
    pub rmse: f64,
    /// PSNR in dB; `None` when the colours are identical (infinite).
    pub psnr: Option<f64>,
}

impl From<&compare::Agreement> for ErrorFigures {
    fn from(a: &compare::Agreement) -> Self {
        ErrorFigures {
            coverage_px: a.coverage_px,
            visibility_px: a.visibility_px,
            tie_px: a.tie_px,
            max_abs: a.max_abs,
            rmse: a.rmse,
            psnr: a.psnr.is_finite().then_some(a.psnr),
        }
    }
}

/// Error of one sweep level against the analytic sphere.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SweepFigures {
    /// Icosphere subdivision level.
    pub level: u32,
    /// Pixels whose coverage differs from the exact disc of the true sphere.
    pub silhouette_px: u64,
    /// Pixels the true sphere covers.
    pub disc_px: u64,
    /// Largest colour difference (1/255 steps) from the true sphere shaded in f64, over the
    /// pixels both cover.
    pub shading_max_abs: u8,
    /// RMS colour difference (1/255 steps) over the same pixels and the three channels.
    pub shading_rmse: f64,
}

/// One benchmark run: a scene with one backend.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Record {
    /// Scene name.
    pub scene: String,
    /// "gpu", "cpu" or "native".
    pub backend: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Shading model of the scene's materials ("phong", ..., "mixed").
    pub shading: String,
    /// Number of lights.
    pub lights: u32,
    /// Triangles in the scene.
    pub triangles: u64,
    /// Triangles that reached the rasterizer (compute path and reference; `None` for native,
    /// which does not count them).
    pub triangles_drawn: Option<u64>,
    /// Timed frames.
    pub frames: u32,
    /// Median frame time in ms (GPU timestamps for gpu and native, wall time for cpu).
    pub ms_median: f64,
    /// Fastest frame.
    pub ms_min: f64,
    /// Slowest frame.
    pub ms_max: f64,
    /// Median wall time of the whole render call, in ms.
    pub wall_ms_median: f64,
    /// Every timed frame's time, in order (gpu and native frames alternate, so their ratio
    /// can be taken pair by pair).
    pub frame_ms: Vec<f64>,
    /// Pipeline creation plus the warm-up render that compiles the shaders, in ms, once per
    /// backend and process (`None` for cpu).
    pub compile_ms: Option<f64>,
    /// Median per-stage GPU times (compute path only).
    pub stage_ms: Option<StageTimes>,
    /// Error against the CPU reference (`None` for the reference itself and in the sweep).
    pub error: Option<ErrorFigures>,
    /// Native only: pixels whose coverage differs from the compute path's.
    pub native_coverage_diff_px: Option<u64>,
    /// Native only: pixels whose visible triangle differs from the compute path's (coverage
    /// differences, and depth near-ties resolved the other way, and what a coverage difference
    /// uncovers behind it).
    pub native_triangle_diff_px: Option<u64>,
    /// Sweep runs only: error against the analytic sphere.
    pub sweep: Option<SweepFigures>,
    /// The frame's counters (compute path and reference).
    pub counters: Option<FrameStats>,
}

pub use crate::stats::{median, Summary};

/// "LP_NUM_THREADS=N; " when it is set, for the header lines of the tables.
fn threads_label() -> String {
    std::env::var("LP_NUM_THREADS")
        .map(|t| format!("LP_NUM_THREADS={t}; "))
        .unwrap_or_default()
}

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
struct Renderers {
    gpu: Option<(GpuRenderer, f64)>,
    native: Option<(NativeRenderer, f64)>,
    device: String,
}

impl Renderers {
    fn new(wanted: &[BenchBackend], bar: &ProgressBar) -> Renderers {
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

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Timings of one backend on one scene, and its last frame.
struct Timed {
    frame: Frame,
    ms: Vec<f64>,
    wall: Vec<f64>,
    stages: Vec<crate::StageTimes>,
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

fn stage_medians(stages: &[crate::StageTimes]) -> Option<StageTimes> {
    let m = |f: &dyn Fn(&crate::StageTimes) -> f64| {
        median(&stages.iter().map(f).collect::<Vec<_>>()).unwrap_or(0.0)
    };
    (!stages.is_empty()).then(|| StageTimes::from_fn(|stage| m(&|s| s[stage])))
}

/// Renders `scene` `warmup + frames` times with gpu and native, interleaved frame by frame so
/// that both see the same machine load; returns their timings.
fn time_gpu_native(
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
            let frame = g.render(scene, w, h)?;
            let wall = ms_since(t);
            let stages = frame.stats.stage_ms.clone();
            let entry = keep(&mut gpu_t, frame);
            if timed {
                entry.wall.push(wall);
                match stages {
                    Some(s) => {
                        entry.ms.push(s.total());
                        entry.stages.push(s);
                    }
                    None => entry.ms.push(wall),
                }
            }
        }
        // The baseline draws no wireframe: such scenes are timed on the compute path only.
        if let Some((n, _)) = r.native.as_mut().filter(|_| scene.wireframe.is_none()) {
            let t = Instant::now();
            let frame = n.render(scene, w, h)?;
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
    Ok((gpu_t, native_t))
}

/// Pixels covered in one frame and not in the other.
fn coverage_diff(a: &Frame, b: &Frame) -> u64 {
    a.triangle
        .iter()
        .zip(&b.triangle)
        .filter(|(x, y)| (**x == NO_TRIANGLE) != (**y == NO_TRIANGLE))
        .count() as u64
}

/// Pixels whose visible triangle differs.
fn triangle_diff(a: &Frame, b: &Frame) -> u64 {
    a.triangle
        .iter()
        .zip(&b.triangle)
        .filter(|(x, y)| x != y)
        .count() as u64
}

/// Benchmarks one scene with every wanted backend.
fn bench_scene(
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
    let (gpu_t, native_t) = time_gpu_native(r, scene, size, options.frames, options.warmup, bar)?;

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
    if let Some(t) = &gpu_t {
        let s = summary(&t.ms);
        let a = compare::compare(&reference, &want, &t.frame)?;
        records.push(Record {
            backend: "gpu".into(),
            triangles_drawn: Some(t.frame.stats.triangles_drawn),
            frame_ms: t.ms.clone(),
            ms_median: s.median,
            ms_min: s.min,
            ms_max: s.max,
            wall_ms_median: summary(&t.wall).median,
            compile_ms: r.gpu.as_ref().map(|g| g.1),
            stage_ms: stage_medians(&t.stages),
            error: Some(ErrorFigures::from(&a)),
            counters: Some(t.frame.stats.clone()),
            ..base.clone()
        });
    }
    if let Some(t) = &native_t {
        let s = summary(&t.ms);
        let a = compare::compare(&reference, &want, &t.frame)?;
        records.push(Record {
            backend: "native".into(),
            shading: "phong".into(),
            frame_ms: t.ms.clone(),
            ms_median: s.median,
            ms_min: s.min,
            ms_max: s.max,
            wall_ms_median: summary(&t.wall).median,
            compile_ms: r.native.as_ref().map(|n| n.1),
            error: Some(ErrorFigures::from(&a)),
            native_coverage_diff_px: gpu_t.as_ref().map(|g| coverage_diff(&t.frame, &g.frame)),
            native_triangle_diff_px: gpu_t.as_ref().map(|g| triangle_diff(&t.frame, &g.frame)),
            ..base.clone()
        });
    }
    if cpu_wanted {
        let s = summary(&cpu_ms);
        records.push(Record {
            backend: "cpu".into(),
            triangles_drawn: Some(want.stats.triangles_drawn),
            frame_ms: cpu_ms.clone(),
            ms_median: s.median,
            ms_min: s.min,
            ms_max: s.max,
            wall_ms_median: s.median,
            counters: Some(want.stats.clone()),
            ..base
        });
    }
    Ok(records)
}

// ---------------------------------------------------------------------------------------------
// The sweep: icospheres against the analytic sphere.

/// The true sphere of the sweep scene, seen through every pixel centre: per pixel the f64
/// colour bytes of the first hit, or `None` where the ray misses it.
pub(crate) fn analytic_sphere(
    scene: &Scene,
    center: DVec3,
    radius: f64,
    w: u32,
    h: u32,
) -> Vec<Option<[u8; 3]>> {
    let cam = &scene.camera;
    let pv = (cam.projection(w as f32 / h as f32) * cam.view()).as_dmat4();
    let inv: DMat4 = pv.inverse();
    let unproject = |x: f64, y: f64, z: f64| {
        let p: DVec4 = inv * DVec4::new(x, y, z, 1.0);
        p.truncate() / p.w
    };
    let material = &scene.materials[scene.objects[0].material];
    let illumination = crate::reference::Illumination::new(scene);
    let mut out = Vec::with_capacity(w as usize * h as usize);
    for py in 0..h {
        for px in 0..w {
            // The pixel centre in NDC (y down, like the rasterizer's sub-pixel grid).
            let x = (px as f64 + 0.5) / w as f64 * 2.0 - 1.0;
            let y = (py as f64 + 0.5) / h as f64 * 2.0 - 1.0;
            let (o, far) = (unproject(x, y, 0.0), unproject(x, y, 1.0));
            let d = (far - o).normalize();
            // |o + t d - c|^2 = r^2, first root in front of the near plane.
            let oc = o - center;
            let b = oc.dot(d);
            let disc = b * b - (oc.length_squared() - radius * radius);
            let hit = (disc >= 0.0)
                .then(|| -b - disc.sqrt())
                .filter(|&t| t >= 0.0);
            out.push(hit.map(|t| {
                let p = o + d * t;
                let n = (p - center) / radius;
                illumination.at(material, p, n).map(raster::to_unorm8)
            }));
        }
    }
    out
}

/// Silhouette and shading error of `frame` against the analytic sphere.
fn sweep_error(level: u32, frame: &Frame, truth: &[Option<[u8; 3]>]) -> SweepFigures {
    let mut f = SweepFigures {
        level,
        ..Default::default()
    };
    let (mut sq, mut n) = (0f64, 0u64);
    for (i, (t, px)) in truth.iter().zip(frame.color.pixels()).enumerate() {
        let covered = frame.triangle[i] != NO_TRIANGLE;
        f.disc_px += t.is_some() as u64;
        match t {
            Some(c) if covered => {
                for k in 0..3 {
                    let d = c[k].abs_diff(px[k]);
                    f.shading_max_abs = f.shading_max_abs.max(d);
                    sq += (d as f64) * (d as f64);
                }
                n += 3;
            }
            Some(_) => f.silhouette_px += 1,
            None if covered => f.silhouette_px += 1,
            None => {}
        }
    }
    f.shading_rmse = if n > 0 { (sq / n as f64).sqrt() } else { 0.0 };
    f
}

/// Runs the sweep: every level with the compute path (each shading model) and native (Phong).
fn run_sweep(
    r: &mut Renderers,
    options: &BenchOptions,
    size: (u32, u32),
    bar: &ProgressBar,
) -> Result<Vec<Record>> {
    let (w, h) = size;
    let mut records = Vec::new();
    let models = [Shading::Flat, Shading::Gouraud, Shading::Phong];
    for level in 0..=options.sweep_max_level.min(procedural::MAX_SUBDIVISIONS) {
        bar.set_message(format!("sweep: icosphere level {level} {w}x{h}"));
        let truth = analytic_sphere(
            &sweep_scene(level, Shading::Phong, options.lights),
            DVec3::ZERO,
            SWEEP_RADIUS,
            w,
            h,
        );
        for shading in models {
            let scene = sweep_scene(level, shading, options.lights);
            // Only the compute path evaluates flat and Gouraud shading.
            let mut native = None;
            if shading != Shading::Phong {
                std::mem::swap(&mut native, &mut r.native);
            }
            let timed = time_gpu_native(r, &scene, size, options.frames, options.warmup, bar);
            if shading != Shading::Phong {
                std::mem::swap(&mut native, &mut r.native);
            }
            let (gpu_t, native_t) = timed?;
            let base = Record {
                scene: format!("icosphere-L{level}"),
                width: w,
                height: h,
                shading: shading.name().into(),
                lights: scene.lights.len() as u32,
                triangles: scene.triangle_count() as u64,
                frames: options.frames.max(1),
                ..Default::default()
            };
            for (backend, t) in [("gpu", &gpu_t), ("native", &native_t)] {
                let Some(t) = t else { continue };
                let Some(s) = Summary::of(&t.ms) else {
                    continue;
                };
                records.push(Record {
                    backend: backend.into(),
                    triangles_drawn: (backend == "gpu").then_some(t.frame.stats.triangles_drawn),
                    frame_ms: t.ms.clone(),
                    ms_median: s.median,
                    ms_min: s.min,
                    ms_max: s.max,
                    wall_ms_median: median(&t.wall).unwrap_or(f64::NAN),
                    stage_ms: stage_medians(&t.stages),
                    sweep: Some(sweep_error(level, &t.frame, &truth)),
                    ..base.clone()
                });
            }
        }
        bar.inc(1);
    }
    Ok(records)
}

// ---------------------------------------------------------------------------------------------
// Output: table, JSON, plot.

fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "-".into(),
    }
}

/// The records as readable tables: frame times, error, and the sweep.
pub fn table(records: &[Record]) -> String {
    let mut s = String::new();
    let (runs, sweep): (Vec<&Record>, Vec<&Record>) =
        records.iter().partition(|r| r.sweep.is_none());
    // The scene column is as wide as the longest name.
    let n = records
        .iter()
        .map(|r| r.scene.chars().count())
        .chain([16])
        .max()
        .unwrap_or(16);
    if !runs.is_empty() {
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:>10} {:>3} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} | {:>7} {:>7} {:>7} {:>7} {:>7}",
            "scene", "backend", "size", "lts", "tris", "drawn", "median", "min", "max", "wall",
            "compile", "vertex", "setup", "binning", "fill", "shade"
        );
        for r in &runs {
            let st = r.stage_ms.as_ref();
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:>10} {:>3} {:>9} {:>9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8} | {:>7} {:>7} {:>7} {:>7} {:>7}",
                r.scene,
                r.backend,
                format!("{}x{}", r.width, r.height),
                r.lights,
                r.triangles,
                r.triangles_drawn.map_or("-".into(), |d| d.to_string()),
                r.ms_median,
                r.ms_min,
                r.ms_max,
                r.wall_ms_median,
                opt(r.compile_ms, 1),
                opt(st.map(|t| t.vertex), 2),
                opt(st.map(|t| t.setup), 2),
                opt(st.map(|t| t.binning), 2),
                opt(st.map(|t| t.fill), 2),
                opt(st.map(|t| t.shade), 2),
            );
        }
    }
    if runs.iter().any(|r| r.error.is_some()) {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:>10} | {:>9} {:>9} {:>7} {:>7} {:>7} {:>8} | {:>19}",
            "error vs cpu",
            "backend",
            "size",
            "coverage",
            "visib.",
            "ties",
            "max",
            "rmse",
            "psnr dB",
            "native vs gpu cov/id"
        );
        for r in runs.iter().filter(|r| r.error.is_some()) {
            let e = r.error.as_ref().expect("filtered");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:>10} | {:>9} {:>9} {:>7} {:>7} {:>7.3} {:>8} | {:>19}",
                r.scene,
                r.backend,
                format!("{}x{}", r.width, r.height),
                e.coverage_px,
                e.visibility_px,
                e.tie_px,
                e.max_abs,
                e.rmse,
                e.psnr.map_or("inf".into(), |p| format!("{p:.1}")),
                match (r.native_coverage_diff_px, r.native_triangle_diff_px) {
                    (Some(c), Some(t)) => format!("{c} px / {t} px"),
                    (Some(c), None) => format!("{c} px"),
                    _ => "-".into(),
                },
            );
        }
    }
    if runs.iter().any(|r| r.counters.is_some()) {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:>9} {:>7} {:>9} {:>9} {:>7} {:>7} {:>8} {:>7} {:>9}",
            "counters",
            "backend",
            "tris in",
            "meshes",
            "backface",
            "frustum",
            "degen.",
            "clipped",
            "bins",
            "tiles",
            "shaded px"
        );
        for r in runs.iter().filter(|r| r.counters.is_some()) {
            let c = r.counters.as_ref().expect("filtered");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:>9} {:>7} {:>9} {:>9} {:>7} {:>7} {:>8} {:>7} {:>9}",
                r.scene,
                r.backend,
                c.triangles_in,
                c.meshes_culled,
                c.culled_backface,
                c.culled_frustum,
                c.culled_degenerate,
                c.clipped,
                c.bin_entries,
                c.tiles_nonempty,
                c.pixels_shaded
            );
        }
    }
    if !sweep.is_empty() {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:<8} {:>9} {:>8} {:>8} | {:>10} {:>8} | {:>9} {:>10}",
            "sweep",
            "backend",
            "shading",
            "tris",
            "median",
            "wall",
            "silhouette",
            "disc",
            "shade max",
            "shade rmse"
        );
        for r in &sweep {
            let f = r.sweep.as_ref().expect("partitioned");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:<8} {:>9} {:>8.2} {:>8.2} | {:>10} {:>8} | {:>9} {:>10.3}",
                r.scene,
                r.backend,
                r.shading,
                r.triangles,
                r.ms_median,
                r.wall_ms_median,
                f.silhouette_px,
                f.disc_px,
                f.shading_max_abs,
                f.shading_rmse
            );
        }
    }
    s
}

#[derive(Serialize)]
struct JsonOut<'a> {
    device: &'a str,
    lp_num_threads: Option<String>,
    mesa_shader_cache_disable: Option<String>,
    frames: u32,
    warmup: u32,
    records: &'a [Record],
    /// The ablation's records ([`run_ablation`]); left out of the normal benchmark's file.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    ablation: &'a [AblationRecord],
}

fn io_error(path: &Path, message: impl ToString) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Finds a TrueType sans-serif font for the plot's labels and registers it with plotters, once.
///
/// plotters draws text only through a font backend; with none it panics.  The font is looked
/// up where the XDG Base Directory specification keeps shared data (`$XDG_DATA_DIRS`, by
/// default /usr/local/share and /usr/share, each with `fonts/` below); Debian's
/// fonts-dejavu-core installs DejaVuSans.ttf there.  Without one the plot has no text.
fn plot_font() -> bool {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        let dirs = std::env::var("XDG_DATA_DIRS")
            .ok()
            .filter(|d| !d.is_empty())
            .unwrap_or_else(|| "/usr/local/share:/usr/share".into());
        const NAMES: [&str; 4] = [
            "DejaVuSans.ttf",
            "LiberationSans-Regular.ttf",
            "NotoSans-Regular.ttf",
            "FreeSans.ttf",
        ];
        fn find(dir: &Path, depth: u32) -> Option<PathBuf> {
            let entries = std::fs::read_dir(dir).ok()?;
            let mut subdirs = Vec::new();
            for e in entries.flatten() {
                let p = e.path();
                if p.is_dir() {
                    subdirs.push(p);
                } else if p
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| NAMES.contains(&n))
                {
                    return Some(p);
                }
            }
            subdirs.sort();
            (depth > 0)
                .then(|| subdirs.iter().find_map(|d| find(d, depth - 1)))
                .flatten()
        }
        let found = dirs
            .split(':')
            .find_map(|d| find(&Path::new(d).join("fonts"), 4));
        let Some(bytes) = found.and_then(|p| std::fs::read(p).ok()) else {
            return false;
        };
        // plotters keeps fonts for the life of the process; this happens once.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
            .is_ok()
    })
}

/// Draws the sweep records as a PNG: frame time against silhouette error (left) and against
/// shading error (right), one series per backend and shading model, both error axes
/// logarithmic (zero errors are drawn at the axis floor).
pub fn plot(records: &[Record], path: &Path) -> Result<()> {
    let text = plot_font();
    draw_plot(records, path, text)
}

fn draw_plot(records: &[Record], path: &Path, text: bool) -> Result<()> {
    use plotters::prelude::*;
    let (w, h) = (1400u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let err = |e: String| io_error(path, format!("drawing the plot: {e}"));
    // (label, colour, points (ms, silhouette, rmse, level)).
    type Series = (String, RGBColor, Vec<(f64, f64, f64, u32)>);
    let mut series: Vec<Series> = Vec::new();
    let palette = [
        RGBColor(200, 60, 40),
        RGBColor(40, 110, 200),
        RGBColor(60, 160, 70),
        RGBColor(150, 80, 170),
        RGBColor(200, 140, 20),
    ];
    for r in records {
        let Some(f) = &r.sweep else { continue };
        let label = format!("{} {}", r.backend, r.shading);
        let idx = match series.iter().position(|s| s.0 == label) {
            Some(i) => i,
            None => {
                let colour = palette[series.len() % palette.len()];
                series.push((label, colour, Vec::new()));
                series.len() - 1
            }
        };
        series[idx]
            .2
            .push((r.ms_median, f.silhouette_px as f64, f.shading_rmse, f.level));
    }
    if series.is_empty() {
        return Err(io_error(path, "no sweep records to plot (run the sweep)"));
    }
    let all = || series.iter().flat_map(|s| s.2.iter());
    let x_max = all().map(|p| p.0).fold(0.0, f64::max) * 1.1 + 1e-3;
    // Log axes from half the smallest non-zero error to twice the largest; a zero error is
    // drawn at the floor.
    let range = |values: Vec<f64>, zero_floor: f64| {
        let lo = values
            .iter()
            .copied()
            .filter(|&v| v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(0.0, f64::max);
        let lo = if lo.is_finite() { lo * 0.5 } else { zero_floor };
        (lo, (hi * 2.0).max(lo * 10.0))
    };
    let ranges = [
        range(all().map(|p| p.1).collect(), 0.5),
        range(all().map(|p| p.2).collect(), 0.01),
    ];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let panels = root.split_evenly((1, 2));
        for (k, panel) in panels.iter().enumerate() {
            let (y_floor, y_top) = ranges[k];
            let what = if k == 0 {
                "silhouette error (pixels)"
            } else {
                "shading error (RMSE, 1/255)"
            };
            let mut b = ChartBuilder::on(panel);
            b.margin(14)
                .x_label_area_size(if text { 44 } else { 8 })
                .y_label_area_size(if text { 70 } else { 8 });
            if text {
                b.caption(
                    format!("icosphere levels vs the analytic sphere: {what}"),
                    ("sans-serif", 17),
                );
            }
            let mut chart = b
                .build_cartesian_2d(0.0..x_max, (y_floor..y_top).log_scale())
                .map_err(|e| err(e.to_string()))?;
            // Without a font there is no mesh either: plotters lays out its labels even when
            // asked for none.
            if text {
                let mut mesh = chart.configure_mesh();
                mesh.x_desc("frame time (ms, GPU timestamps)")
                    .y_desc(what)
                    .y_label_formatter(&|v| {
                        if *v >= 10.0 {
                            format!("{v:.0}")
                        } else {
                            // Log ticks such as 0.3 carry binary noise: three decimals at most.
                            format!("{}", (v * 1000.0).round() / 1000.0)
                        }
                    });
                mesh.draw().map_err(|e| err(e.to_string()))?;
            }
            for (label, colour, points) in &series {
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .map(|p| (p.0, if k == 0 { p.1 } else { p.2 }.max(y_floor)))
                    .collect();
                let line = chart
                    .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?;
                if text {
                    let c = *colour;
                    line.label(label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                    .map_err(|e| err(e.to_string()))?;
                if text && label.ends_with("phong") && label.starts_with("gpu") {
                    chart
                        .draw_series(
                            points.iter().zip(&pts).map(|(p, &xy)| {
                                Text::new(format!("L{}", p.3), xy, ("sans-serif", 13))
                            }),
                        )
                        .map_err(|e| err(e.to_string()))?;
                }
            }
            if text {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    let image = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| io_error(path, "plot buffer of the wrong size"))?;
    image.save(path).map_err(|e| io_error(path, e))
}

/// The benchmark's progress bar on stderr with `len` steps (hidden unless `show`; indicatif
/// draws it only when stderr is a terminal).
fn progress_bar(show: bool, len: u64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Runs the benchmark: prints the tables to stdout, writes the JSON and the plot if asked,
/// and returns every record.  A backend that cannot start (no device, a missing feature) is
/// skipped with a warning on stderr; the shared meshes of the default set are skipped when
/// absent.
pub fn run(options: &BenchOptions) -> Result<Vec<Record>> {
    if let (Some(path), false) = (&options.plot, options.sweep) {
        // Refused before any work: the plot draws the sweep.
        return Err(io_error(
            path,
            "the plot draws the sweep, which is switched off",
        ));
    }
    let wanted: Vec<BenchBackend> = if options.backends.is_empty() {
        BenchBackend::ALL.to_vec()
    } else {
        BenchBackend::ALL
            .into_iter()
            .filter(|b| options.backends.contains(b))
            .collect()
    };
    let specs: Vec<SceneSpec> = if options.meshes.is_empty() {
        default_set()
    } else {
        options
            .meshes
            .iter()
            .map(|p| SceneSpec::file(p, (1280, 720)))
            .collect()
    };
    let size_of = |spec: &SceneSpec| {
        (
            options.width.unwrap_or(spec.size.0),
            options.height.unwrap_or(spec.size.1),
        )
    };
    let sweep_levels = if options.sweep {
        options.sweep_max_level.min(procedural::MAX_SUBDIVISIONS) + 1
    } else {
        0
    };
    let bar = progress_bar(options.progress, specs.len() as u64 + sweep_levels as u64);
    bar.set_message("compiling shaders");
    let mut renderers = Renderers::new(&wanted, &bar);
    let device = renderers.device.clone();
    let mut records = Vec::new();
    for spec in &specs {
        let (w, h) = size_of(spec);
        let (mut scene, warnings) = load(spec, w.max(1) as f32 / h.max(1) as f32)?;
        for warning in warnings {
            bar.suspend(|| eprintln!("warning: {}: {warning}", spec.name));
        }
        if let Some(n) = options.lights {
            scene.lights = ring_lights(&scene, n);
        }
        records.extend(bench_scene(
            &mut renderers,
            &spec.name,
            &scene,
            (w, h),
            options,
            &wanted,
            &bar,
        )?);
        bar.inc(1);
    }
    if options.sweep {
        let size = options
            .sweep_size
            .unwrap_or(match (options.width, options.height) {
                (Some(w), Some(h)) => (w, h),
                _ => (960, 540),
            });
        records.extend(run_sweep(&mut renderers, options, size, &bar)?);
    }
    bar.finish_and_clear();

    println!(
        "device: {device}; LP_NUM_THREADS={}, MESA_SHADER_CACHE_DISABLE={}; {} timed frames after {} warm-up",
        std::env::var("LP_NUM_THREADS").unwrap_or_else(|_| "(unset)".into()),
        std::env::var("MESA_SHADER_CACHE_DISABLE").unwrap_or_else(|_| "(unset)".into()),
        options.frames.max(1),
        options.warmup
    );
    print!("{}", table(&records));
    if let Some(path) = &options.json {
        let out = JsonOut {
            device: &device,
            lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
            mesa_shader_cache_disable: std::env::var("MESA_SHADER_CACHE_DISABLE").ok(),
            frames: options.frames.max(1),
            warmup: options.warmup,
            records: &records,
            ablation: &[],
        };
        let text = serde_json::to_string_pretty(&out).map_err(|e| io_error(path, e))?;
        std::fs::write(path, text + "\n").map_err(|e| io_error(path, e))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &options.plot {
        plot(&records, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(records)
}

// ---------------------------------------------------------------------------------------------
// The ablation: the compute path's skips turned off one at a time.

/// Name of the default set's scene that the ablation renders besides [`away_scene`].
const ABLATION_MESH: &str = "stanford-bunny";

/// Default image size of the ablation.
const ABLATION_SIZE: (u32, u32) = (1920, 1080);

/// One configuration of the ablation on one scene: [`Skips::ALL`] with one skip off (or none,
/// or every one), its times and counters, and whether its frames are those of every skip on.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AblationRecord {
    /// Scene name.
    pub scene: String,
    /// The skip turned off: "none" (every skip on, the baseline), a name from
    /// [`Skips::each_off`], or "all" ([`Skips::NONE`]).
    pub skip: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Number of lights.
    pub lights: u32,
    /// Objects in the scene.
    pub objects: u64,
    /// Triangles in the scene.
    pub triangles: u64,
    /// Triangles that reached the rasterizer.
    pub triangles_drawn: u64,
    /// Timed frames.
    pub frames: u32,
    /// Wall time of the first untimed frame, in ms: it compiles the shader variants this
    /// configuration uses first (lavapipe compiles at the first dispatch) and sizes buffers.
    pub warmup_ms: f64,
    /// Median wall time of a whole `render` call (upload, submission, wait, read-back), ms.
    pub wall_ms_median: f64,
    /// Fastest frame's wall time, ms.
    pub wall_ms_min: f64,
    /// Slowest frame's wall time, ms.
    pub wall_ms_max: f64,
    /// Median GPU time per frame, the sum of the stage timestamps ([`crate::StageTimes::total`]),
    /// ms; `None` on a device without timestamps.
    pub gpu_ms_median: Option<f64>,
    /// `wall_ms_median` over that of every skip on.
    pub vs_all_on: f64,
    /// `gpu_ms_median` over that of every skip on.
    pub gpu_vs_all_on: Option<f64>,
    /// Every timed frame's wall time, in order, ms.
    pub wall_ms: Vec<f64>,
    /// Every timed frame's GPU time, in order, ms.
    pub gpu_ms: Vec<f64>,
    /// Median per-stage GPU times.
    pub stage_ms: Option<StageTimes>,
    /// The last frame's counters.
    pub counters: FrameStats,
    /// Whether the colour image and the triangle ids of every frame of this configuration
    /// (its warm-up included) are byte-identical to the first frame with every skip on.  A
    /// skip changes no pixel, so `false` is a renderer bug.
    pub identical: bool,
    /// Pixels whose colour or triangle id differs from that frame, in the worst frame.
    pub differing_px: u64,
}

/// The configurations of the ablation, in order: every skip on (named "none", the one turned
/// off), each skip off in turn ([`Skips::each_off`]), and every skip off ("all").
pub fn ablation_configs() -> Vec<(&'static str, Skips)> {
    let mut configs = vec![("none", Skips::ALL)];
    configs.extend(Skips::each_off());
    configs.push(("all", Skips::NONE));
    configs
}

/// Pixels whose colour or triangle id differs between two frames of the same size.
fn differing_px(a: &Frame, b: &Frame) -> u64 {
    if a.color.as_raw() == b.color.as_raw() && a.triangle == b.triangle {
        return 0;
    }
    if a.color.dimensions() != b.color.dimensions() || a.triangle.len() != b.triangle.len() {
        return a.triangle.len().max(b.triangle.len()).max(1) as u64;
    }
    a.color
        .pixels()
        .zip(b.color.pixels())
        .zip(a.triangle.iter().zip(&b.triangle))
        .filter(|((p, q), (s, t))| p != q || s != t)
        .count() as u64
}

/// Runs the ablation of one scene with `gpu`: every configuration of [`ablation_configs`] in
/// turn, each with `warmup` (at least one) untimed frames and then `frames` (at least one)
/// timed ones, and returns one record per configuration.  Every frame is compared with the
/// first frame with every skip on (`identical`); a difference is reported in the record, not
/// as an error.  The renderer's skips are restored afterwards.
///
/// ```no_run
/// let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
/// let scene = fiatlux::scene::presets::away_scene();
/// let records = fiatlux::bench::ablate(&mut gpu, "away", &scene, (640, 360), 3, 1)?;
/// assert!(records.iter().all(|r| r.identical));
/// # Ok::<(), fiatlux::Error>(())
/// ```
pub fn ablate(
    gpu: &mut GpuRenderer,
    name: &str,
    scene: &Scene,
    size: (u32, u32),
    frames: u32,
    warmup: u32,
) -> Result<Vec<AblationRecord>> {
    ablate_with(
        gpu,
        name,
        scene,
        size,
        frames,
        warmup,
        &ProgressBar::hidden(),
    )
}

fn ablate_with(
    gpu: &mut GpuRenderer,
    name: &str,
    scene: &Scene,
    (w, h): (u32, u32),
    frames: u32,
    warmup: u32,
    bar: &ProgressBar,
) -> Result<Vec<AblationRecord>> {
    let before = gpu.skips();
    let configs = ablation_configs();
    let mut records = Vec::new();
    let mut run = || -> Result<()> {
        let (frames, warmup) = (frames.max(1), warmup.max(1));
        // Warm-up frames of every configuration first (each specialization variant compiles
        // at its first use), then the timed frames round by round, one frame of each
        // configuration per round, so that the machine's drifting load falls on all of them
        // alike instead of on the rows measured last.
        let mut warmup_ms = vec![0.0; configs.len()];
        let mut baseline: Option<Frame> = None;
        let mut worst = vec![0u64; configs.len()];
        for (c, (skip, skips)) in configs.iter().enumerate() {
            bar.set_message(if *skips == Skips::ALL {
                format!("{name} {w}x{h}: warm-up, every skip on")
            } else {
                format!("{name} {w}x{h}: warm-up, {skip} off")
            });
            gpu.set_skips(*skips);
            for i in 0..warmup {
                let t = Instant::now();
                let frame = gpu.render(scene, w, h)?;
                if i == 0 {
                    warmup_ms[c] = ms_since(t);
                }
                bar.tick();
                match &baseline {
                    Some(b) => worst[c] = worst[c].max(differing_px(b, &frame)),
                    None => baseline = Some(frame),
                }
            }
        }
        let baseline = baseline.expect("at least one warm-up frame");
        let mut wall = vec![Vec::new(); configs.len()];
        let mut gpu_ms = vec![Vec::new(); configs.len()];
        let mut stages = vec![Vec::new(); configs.len()];
        let mut last: Vec<Option<Frame>> = vec![None; configs.len()];
        for round in 0..frames {
            bar.set_message(format!("{name} {w}x{h}: round {} of {frames}", round + 1));
            for (c, (_, skips)) in configs.iter().enumerate() {
                gpu.set_skips(*skips);
                let t = Instant::now();
                let frame = gpu.render(scene, w, h)?;
                wall[c].push(ms_since(t));
                bar.tick();
                if let Some(s) = &frame.stats.stage_ms {
                    gpu_ms[c].push(s.total());
                    stages[c].push(s.clone());
                }
                worst[c] = worst[c].max(differing_px(&baseline, &frame));
                last[c] = Some(frame);
            }
        }
        for (c, (skip, _)) in configs.iter().enumerate() {
            let stats = last[c].take().expect("at least one frame").stats;
            let s = Summary::of(&wall[c]).expect("at least one timed frame");
            records.push(AblationRecord {
                scene: name.into(),
                skip: (*skip).into(),
                width: w,
                height: h,
                lights: scene.lights.len() as u32,
                objects: scene.objects.len() as u64,
                triangles: scene.triangle_count() as u64,
                triangles_drawn: stats.triangles_drawn,
                frames,
                warmup_ms: warmup_ms[c],
                wall_ms_median: s.median,
                wall_ms_min: s.min,
                wall_ms_max: s.max,
                gpu_ms_median: median(&gpu_ms[c]),
                wall_ms: std::mem::take(&mut wall[c]),
                gpu_ms: std::mem::take(&mut gpu_ms[c]),
                stage_ms: stage_medians(&stages[c]),
                counters: stats.clone(),
                identical: worst[c] == 0,
                differing_px: worst[c],
                ..Default::default()
            });
            bar.inc(1);
        }
        Ok(())
    };
    let result = run();
    gpu.set_skips(before);
    result?;
    let on_wall = records[0].wall_ms_median;
    let on_gpu = records[0].gpu_ms_median;
    for r in &mut records {
        r.vs_all_on = r.wall_ms_median / on_wall;
        r.gpu_vs_all_on = r.gpu_ms_median.zip(on_gpu).map(|(a, b)| a / b);
    }
    Ok(records)
}

/// What every skip on culls in one scene, in words: the line above its table.
fn culling_summary(r: &AblationRecord) -> String {
    let c = &r.counters;
    let pct = |part: u64, whole: u64| {
        if whole == 0 {
            0.0
        } else {
            100.0 * part as f64 / whole as f64
        }
    };
    let objects = |n: u64| format!("{n} object{}", if n == 1 { "" } else { "s" });
    let left = c.triangles_in.saturating_sub(c.culled_frustum);
    format!(
        "every skip on: {} triangles in {}; {} culled whole by their bounding spheres; {} \
         triangles ({:.1}%) outside the frustum, those objects' included; of the {left} left, \
         {} ({:.1}%) back-facing, {} degenerate; {} clipped; {} drawn; {} bin entries; {} tiles \
         non-empty; {} pixels shaded",
        c.triangles_in,
        objects(r.objects),
        objects(c.meshes_culled),
        c.culled_frustum,
        pct(c.culled_frustum, c.triangles_in),
        c.culled_backface,
        pct(c.culled_backface, left),
        c.culled_degenerate,
        c.clipped,
        r.triangles_drawn,
        c.bin_entries,
        c.tiles_nonempty,
        c.pixels_shaded,
    )
}

/// The counters an ablation table may show, by column title; a table shows those that differ
/// between its configurations.
type CounterColumn = (&'static str, fn(&AblationRecord) -> u64);
const ABLATION_COUNTERS: [CounterColumn; 9] = [
    ("triangles drawn", |r| r.triangles_drawn),
    ("bin entries", |r| r.counters.bin_entries),
    ("meshes culled", |r| r.counters.meshes_culled),
    ("back faces culled", |r| r.counters.culled_backface),
    ("frustum culled", |r| r.counters.culled_frustum),
    ("degenerate culled", |r| r.counters.culled_degenerate),
    ("clipped", |r| r.counters.clipped),
    ("tiles non-empty", |r| r.counters.tiles_nonempty),
    ("pixels shaded", |r| r.counters.pixels_shaded),
];

/// The ablation records as markdown: per scene, a line of what every skip on culls and a
/// table of the configurations (median wall and GPU time per frame, the stages, the ratio to
/// every skip on, whether the image is identical, and the counters that change).
pub fn ablation_table(records: &[AblationRecord]) -> String {
    let mut s = String::new();
    let mut scenes: Vec<&str> = Vec::new();
    for r in records {
        if !scenes.contains(&r.scene.as_str()) {
            scenes.push(&r.scene);
        }
    }
    for scene in scenes {
        let rows: Vec<&AblationRecord> = records.iter().filter(|r| r.scene == scene).collect();
        let first = rows[0];
        let varying: Vec<&CounterColumn> = ABLATION_COUNTERS
            .iter()
            .filter(|(_, get)| rows.iter().any(|r| get(r) != get(first)))
            .collect();
        // Triangles drawn at least, so that the table always shows what reaches the raster.
        let columns: Vec<&CounterColumn> = if varying.is_empty() {
            ABLATION_COUNTERS[..1].iter().collect()
        } else {
            varying
        };
        let _ = writeln!(
            s,
            "\n### {scene}: {}x{}, {} triangles, {} lights\n",
            first.width, first.height, first.triangles, first.lights
        );
        if let Some(on) = rows.iter().find(|r| r.skip == "none") {
            let _ = writeln!(s, "{}\n", culling_summary(on));
        }
        let mut header = String::from(
            "| skip off | frame ms (median) | GPU ms | vertex | setup | binning | fill | shade \
             | vs all on | identical |",
        );
        let mut rule = String::from("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|");
        for (title, _) in &columns {
            let _ = write!(header, " {title} |");
            rule.push_str("---:|");
        }
        let _ = writeln!(s, "{header}\n{rule}");
        for r in rows {
            let st = r.stage_ms.as_ref();
            let label = match r.skip.as_str() {
                "none" => "none (all on)".to_string(),
                "all" => "all (all off)".to_string(),
                other => other.to_string(),
            };
            let _ = write!(
                s,
                "| {label} | {:.2} | {} | {} | {} | {} | {} | {} | {:.2}x | {} |",
                r.wall_ms_median,
                opt(r.gpu_ms_median, 2),
                opt(st.map(|t| t.vertex), 2),
                opt(st.map(|t| t.setup), 2),
                opt(st.map(|t| t.binning), 2),
                opt(st.map(|t| t.fill), 2),
                opt(st.map(|t| t.shade), 2),
                r.vs_all_on,
                if r.identical {
                    "yes".to_string()
                } else {
                    format!("**NO** ({} px)", r.differing_px)
                },
            );
            for (_, get) in &columns {
                let _ = write!(s, " {} |", get(r));
            }
            let _ = writeln!(s);
        }
    }
    s
}

/// Runs the ablation (`fiatlux bench --ablation`): for the Stanford bunny of the default set
/// (skipped with a warning when the shared meshes are absent) and [`away_scene`], one
/// renderer each runs [`ablate`]; prints a header line and a markdown table per scene to
/// stdout and writes the records to the JSON file if asked (the `ablation` array beside an
/// empty `records`).  Of `options` it uses `width` and `height` (default 1920x1080),
/// `frames`, `warmup` (at least one), `lights`, `json` and `progress`.
///
/// A configuration whose image differs from every skip on is reported loudly on stderr after
/// the tables, and is `identical: false` in its record; it is not an error here (the command
/// line exits with one).
pub fn run_ablation(options: &BenchOptions) -> Result<Vec<AblationRecord>> {
    let (w, h) = (
        options.width.unwrap_or(ABLATION_SIZE.0),
        options.height.unwrap_or(ABLATION_SIZE.1),
    );
    let aspect = w.max(1) as f32 / h.max(1) as f32;
    let mut scenes: Vec<(String, Scene)> = Vec::new();
    match default_set().into_iter().find(|s| s.name == ABLATION_MESH) {
        Some(spec) => {
            let (scene, warnings) = load(&spec, aspect)?;
            for warning in warnings {
                eprintln!("warning: {}: {warning}", spec.name);
            }
            scenes.push((spec.name, scene));
        }
        None => {
            let relative = SHARED_MESHES
                .iter()
                .find(|m| m.0 == ABLATION_MESH)
                .map_or("../shared/meshes", |m| m.1);
            eprintln!(
                "warning: {ABLATION_MESH} skipped: {} is absent",
                Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join(relative)
                    .display()
            );
        }
    }
    scenes.push(("away".into(), away_scene()));
    if let Some(n) = options.lights {
        for (_, scene) in &mut scenes {
            scene.lights = ring_lights(scene, n);
        }
    }
    let frames = options.frames.max(1);
    let warmup = options.warmup.max(1);
    let configs = ablation_configs().len() as u64;
    let bar = progress_bar(options.progress, scenes.len() as u64 * configs);
    bar.set_message("creating the renderer");
    let ctx = Arc::new(Context::new()?);
    let device = format!("{} ({})", ctx.info.name, ctx.info.device_type);
    let mut records = Vec::new();
    for (name, scene) in &scenes {
        let mut gpu = GpuRenderer::with_context(ctx.clone())?;
        records.extend(ablate_with(
            &mut gpu,
            name,
            scene,
            (w, h),
            frames,
            warmup,
            &bar,
        )?);
    }
    bar.finish_and_clear();

    let threads = threads_label();
    println!(
        "ablation of the compute path's skips: device {device}; {w}x{h}; {threads}{frames} timed \
         frames after {warmup} warm-up per configuration; frame ms is the wall time of a whole \
         render call, GPU ms the sum of its stage timestamps (medians)"
    );
    print!("{}", ablation_table(&records));
    for r in records.iter().filter(|r| !r.identical) {
        eprintln!(
            "ERROR: {}: with the {} skip off the image differs from every skip on in {} pixels \
             (colour or triangle id): a renderer bug",
            r.scene, r.skip, r.differing_px
        );
    }
    if let Some(path) = &options.json {
        let out = JsonOut {
            device: &device,
            lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
            mesa_shader_cache_disable: std::env::var("MESA_SHADER_CACHE_DISABLE").ok(),
            frames,
            warmup,
            records: &[],
            ablation: &records,
        };
        let text = serde_json::to_string_pretty(&out).map_err(|e| io_error(path, e))?;
        std::fs::write(path, text + "\n").map_err(|e| io_error(path, e))?;
        eprintln!("wrote {}", path.display());
    }
    Ok(records)
}

// Each shading model's cost and error on one real mesh.

/// One shading model's figures in [`run_models`].
#[derive(Clone, Debug)]
pub struct ModelRecord {
    /// Model name: flat, gouraud, phong, toon, "wireframe over phong" or "wireframe alone".
    pub model: String,
    /// Median GPU time per frame, the sum of the stage timestamps (ms).
    pub gpu_ms: Option<f64>,
    /// Median shade stage time (ms).
    pub shade_ms: Option<f64>,
    /// Median wall time per frame (ms).
    pub wall_ms: f64,
    /// Error of the GPU frame against the CPU reference rendered with Phong shading.
    pub vs_phong: ErrorFigures,
    /// Error against the CPU reference of the same model: the GPU path's own accuracy.
    pub vs_same: ErrorFigures,
}

/// Renders the Stanford bunny (or the first of `options.meshes`) with each shading model and
/// the wireframe, and reports each one's GPU time and its error against the CPU Phong
/// reference (what the model costs and what it gives up), and against the CPU reference of the
/// same model.  Frames are timed round by round, one of each model per round.
pub fn run_models(options: &BenchOptions) -> Result<Vec<ModelRecord>> {
    let (w, h) = (
        options.width.unwrap_or(ABLATION_SIZE.0),
        options.height.unwrap_or(ABLATION_SIZE.1),
    );
    let aspect = w.max(1) as f32 / h.max(1) as f32;
    let spec = match options.meshes.first() {
        Some(path) => SceneSpec::file(path, ABLATION_SIZE),
        None => default_set()
            .into_iter()
            .find(|s| s.name == ABLATION_MESH)
            .ok_or_else(|| {
                Error::InvalidScene(format!(
                    "{ABLATION_MESH} is absent from the shared meshes folder; name a mesh"
                ))
            })?,
    };
    let (base, warnings) = load(&spec, aspect)?;
    for warning in warnings {
        eprintln!("warning: {}: {warning}", spec.name);
    }
    let with = |shading: Option<Shading>, wire: Option<bool>| {
        let mut s = base.clone();
        if let Some(shading) = shading {
            for m in &mut s.materials {
                m.shading = shading;
            }
        }
        s.wireframe = wire.map(|alone| crate::scene::Wireframe {
            width: 1.0,
            color: glam::Vec3::ZERO,
            alone,
        });
        s
    };
    let phong = Some(Shading::Phong);
    let models: Vec<(&str, Scene)> = vec![
        ("flat", with(Some(Shading::Flat), None)),
        ("gouraud", with(Some(Shading::Gouraud), None)),
        ("phong", with(phong, None)),
        ("toon", with(Some(Shading::Toon { bands: 4 }), None)),
        ("wireframe over phong", with(phong, Some(false))),
        ("wireframe alone", with(phong, Some(true))),
    ];
    let bar = progress_bar(options.progress, models.len() as u64 * 2);
    bar.set_message("CPU references");
    let reference = Reference::new(&models[2].1, w, h)?;
    let phong_frame = reference.render();
    let mut gpu = GpuRenderer::new()?;
    let device = format!("{} ({})", gpu.device().name, gpu.device().device_type);
    let mut frames: Vec<Option<Frame>> = vec![None; models.len()];
    for (k, (name, scene)) in models.iter().enumerate() {
        bar.set_message(format!("warm-up: {name}"));
        for _ in 0..options.warmup.max(1) {
            frames[k] = Some(gpu.render(scene, w, h)?);
        }
        bar.inc(1);
    }
    let mut wall = vec![Vec::new(); models.len()];
    let mut stages = vec![Vec::new(); models.len()];
    let rounds = options.frames.max(1);
    for round in 0..rounds {
        bar.set_message(format!("round {} of {rounds}", round + 1));
        for (k, (_, scene)) in models.iter().enumerate() {
            let t = Instant::now();
            let frame = gpu.render(scene, w, h)?;
            wall[k].push(ms_since(t));
            if let Some(st) = &frame.stats.stage_ms {
                stages[k].push(st.clone());
            }
            bar.tick();
        }
    }
    let mut records = Vec::new();
    for (k, (name, scene)) in models.iter().enumerate() {
        let frame = frames[k].take().expect("warm-up frame");
        let own = Reference::new(scene, w, h)?;
        let own_frame = own.render();
        let totals: Vec<f64> = stages[k].iter().map(|s| s.total()).collect();
        let shades: Vec<f64> = stages[k].iter().map(|s| s.shade).collect();
        records.push(ModelRecord {
            model: (*name).into(),
            gpu_ms: median(&totals),
            shade_ms: median(&shades),
            wall_ms: median(&wall[k]).unwrap_or(f64::NAN),
            vs_phong: ErrorFigures::from(&compare::compare(&reference, &phong_frame, &frame)?),
            vs_same: ErrorFigures::from(&compare::compare(&own, &own_frame, &frame)?),
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let threads = threads_label();
    println!(
        "shading models on {}: device {device}; {w}x{h}; {threads}{rounds} timed frames each, \
         round by round, after a warm-up (medians); error in 1/255 steps over the pixels both \
         frames cover with the same triangle\n",
        spec.name
    );
    println!("| model | GPU ms | shade ms | frame ms | vs CPU Phong: max | rmse | PSNR dB | vs CPU same model: max | coverage px |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &records {
        println!(
            "| {} | {} | {} | {:.1} | {} | {:.2} | {:.1} | {} | {} |",
            r.model,
            opt(r.gpu_ms, 1),
            opt(r.shade_ms, 1),
            r.wall_ms,
            r.vs_phong.max_abs,
            r.vs_phong.rmse,
            r.vs_phong.psnr.unwrap_or(f64::INFINITY),
            r.vs_same.max_abs,
            r.vs_same.coverage_px,
        );
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_odd_even_and_single_samples() {
        let s = Summary::of(&[5.0, 1.0, 3.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (3.0, 1.0, 5.0));
        let s = Summary::of(&[4.0, 1.0, 3.0, 2.0]).unwrap();
        assert_eq!((s.median, s.min, s.max), (2.5, 1.0, 4.0));
        let s = Summary::of(&[7.5]).unwrap();
        assert_eq!((s.median, s.min, s.max), (7.5, 7.5, 7.5));
        assert_eq!(Summary::of(&[]), None);
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[2.0, 2.0, 9.0, 2.0]), Some(2.0));
    }

    #[test]
    fn summary_is_robust_to_an_outlier_and_to_order() {
        // One slow frame (a compile, a page fault) moves the max, not the median.
        let a = Summary::of(&[10.0, 11.0, 10.5, 400.0, 10.2]).unwrap();
        assert_eq!(a.median, 10.5);
        assert_eq!(a.max, 400.0);
        let b = Summary::of(&[400.0, 10.2, 10.0, 10.5, 11.0]).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn nan_sorts_last() {
        let s = Summary::of(&[f64::NAN, 1.0, 2.0]).unwrap();
        assert_eq!((s.min, s.median), (1.0, 2.0));
        assert!(s.max.is_nan());
    }

    #[test]
    fn dominant_stage() {
        let s = StageTimes {
            vertex: 1.0,
            setup: 7.0,
            binning: 2.0,
            fill: 3.0,
            shade: 6.5,
        };
        assert_eq!(s.dominant(), crate::Stage::Setup);
    }

    #[test]
    fn backend_names_round_trip() {
        for b in BenchBackend::ALL {
            assert_eq!(b.name().parse::<BenchBackend>(), Ok(b));
        }
        assert_eq!("NATIVE".parse::<BenchBackend>(), Ok(BenchBackend::Native));
        assert!("vulkan".parse::<BenchBackend>().is_err());
    }

    #[test]
    fn analytic_sphere_covers_its_disc() {
        // The sphere's image is a disc (an ellipse off-axis); its area in pixels must be the
        // solid angle's, within the pixel grid's error.
        let s = sweep_scene(0, Shading::Phong, None);
        let (w, h) = (320, 240);
        let truth = analytic_sphere(&s, DVec3::ZERO, SWEEP_RADIUS, w, h);
        let covered = truth.iter().filter(|t| t.is_some()).count() as f64;
        // Angular radius asin(r / d); on the image plane at unit distance the disc's radius
        // is tan of it (the centre of the sphere is on the optical axis: eye looks at it).
        let d = s.camera.eye.length() as f64;
        let rho = (SWEEP_RADIUS / d).asin().tan();
        let px_per_unit = h as f64 / 2.0 / (s.camera.fov_y as f64 / 2.0).tan();
        let expected = std::f64::consts::PI * (rho * px_per_unit).powi(2);
        assert!(
            (covered - expected).abs() < 0.02 * expected,
            "{covered} px vs {expected}"
        );
        // The centre pixel is lit (the key light is on the camera's side).
        let centre = truth[(h / 2 * w + w / 2) as usize].unwrap();
        assert!(centre.iter().any(|&c| c > 60), "{centre:?}");
    }

    #[test]
    fn sweep_error_counts_silhouette_and_colour() {
        let (w, h) = (4, 1);
        let truth = vec![None, Some([10, 20, 30]), Some([0, 0, 0]), None];
        let mut frame = Frame {
            color: image::RgbaImage::new(w, h),
            depth: vec![f32::INFINITY; 4],
            triangle: vec![NO_TRIANGLE, 0, NO_TRIANGLE, 1],
            stats: Default::default(),
        };
        frame.color.put_pixel(1, 0, image::Rgba([13, 20, 26, 255]));
        let f = sweep_error(2, &frame, &truth);
        assert_eq!(f.level, 2);
        assert_eq!(f.disc_px, 2);
        // Pixel 2: the disc without the mesh; pixel 3: the mesh outside the disc.
        assert_eq!(f.silhouette_px, 2);
        assert_eq!(f.shading_max_abs, 4);
        assert!((f.shading_rmse - ((9.0 + 0.0 + 16.0) / 3.0f64).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn table_and_json_have_every_key() {
        let r = Record {
            scene: "s".into(),
            backend: "native".into(),
            width: 2,
            height: 1,
            shading: "phong".into(),
            lights: 4,
            triangles: 3,
            frames: 5,
            ms_median: 1.0,
            ms_min: 0.5,
            ms_max: 2.0,
            wall_ms_median: 3.0,
            compile_ms: Some(9.0),
            error: Some(ErrorFigures::default()),
            native_coverage_diff_px: Some(1),
            ..Default::default()
        };
        let v = serde_json::to_value(&r).unwrap();
        for key in [
            "scene",
            "backend",
            "width",
            "height",
            "shading",
            "lights",
            "triangles",
            "frames",
            "ms_median",
            "ms_min",
            "ms_max",
            "compile_ms",
            "stage_ms",
            "error",
            "native_coverage_diff_px",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        for key in [
            "coverage_px",
            "visibility_px",
            "tie_px",
            "max_abs",
            "rmse",
            "psnr",
        ] {
            assert!(v["error"].get(key).is_some(), "missing error.{key}");
        }
        let t = table(&[r]);
        assert!(t.contains("native") && t.contains("1 px"), "{t}");
    }

    #[test]
    fn ablation_table_flags_a_changed_image_and_shows_the_counters_that_change() {
        let on = AblationRecord {
            scene: "s".into(),
            skip: "none".into(),
            triangles_drawn: 10,
            wall_ms_median: 2.0,
            vs_all_on: 1.0,
            identical: true,
            counters: FrameStats {
                triangles_in: 20,
                meshes_culled: 1,
                ..Default::default()
            },
            ..Default::default()
        };
        let off = AblationRecord {
            skip: "back faces".into(),
            triangles_drawn: 15,
            wall_ms_median: 3.0,
            vs_all_on: 1.5,
            identical: false,
            differing_px: 7,
            ..on.clone()
        };
        let t = ablation_table(&[on.clone(), off]);
        assert!(t.contains("| none (all on) | 2.00 | - |"), "{t}");
        assert!(t.contains("| 1.50x | **NO** (7 px) | 15 |"), "{t}");
        // Only the counter that changes gets a column.
        assert!(t.contains("| identical | triangles drawn |\n"), "{t}");
        assert!(t.contains("in 0 objects; 1 object culled whole"), "{t}");
        // With nothing changing, triangles drawn still shows.
        let t = ablation_table(&[on]);
        assert!(t.contains("| identical | triangles drawn |"), "{t}");
        let names: Vec<&str> = ablation_configs().iter().map(|c| c.0).collect();
        assert_eq!(names.len(), Skips::each_off().len() + 2);
        assert_eq!((names[0], names[names.len() - 1]), ("none", "all"));
    }

    #[test]
    fn differing_pixels_count_colour_and_id() {
        let frame = |id: u32, red: u8| {
            let mut f = Frame {
                color: image::RgbaImage::new(2, 1),
                depth: vec![f32::INFINITY; 2],
                triangle: vec![NO_TRIANGLE, id],
                stats: Default::default(),
            };
            f.color.put_pixel(0, 0, image::Rgba([red, 0, 0, 255]));
            f
        };
        assert_eq!(differing_px(&frame(1, 0), &frame(1, 0)), 0);
        assert_eq!(differing_px(&frame(1, 0), &frame(2, 0)), 1);
        assert_eq!(differing_px(&frame(1, 0), &frame(2, 9)), 2);
    }

    #[test]
    fn plot_draws_with_and_without_a_font() {
        let dir = std::env::temp_dir().join(format!("fiatlux-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let records: Vec<Record> = (0..3)
            .flat_map(|level| {
                ["flat", "phong"].map(|shading| Record {
                    scene: format!("icosphere-L{level}"),
                    backend: "gpu".into(),
                    shading: shading.into(),
                    ms_median: 1.0 + level as f64,
                    sweep: Some(SweepFigures {
                        level,
                        silhouette_px: 1000 >> (3 * level),
                        shading_rmse: 4.0 / (1 + level) as f64,
                        ..Default::default()
                    }),
                    ..Default::default()
                })
            })
            .collect();
        let bare = dir.join("bare.png");
        draw_plot(&records, &bare, false).unwrap();
        assert_eq!(image::open(&bare).unwrap().width(), 1400);
        let labelled = dir.join("labelled.png");
        plot(&records, &labelled).unwrap();
        assert!(labelled.exists());
        assert!(draw_plot(&[], &bare, false).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
