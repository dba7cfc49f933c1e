//! The scaling run (`fiatlux bench --scaling`): frame time against the triangle count (one
//! torus, [`scaling_torus`], at increasing tessellation and a fixed resolution) and against the
//! pixel count (one scene at increasing resolutions), on the compute path and the native
//! baseline, with the per-stage costs per input triangle and per pixel.
//!
//! [`scaling_torus`]: fiatlux::scene::presets::scaling_torus

use super::loader::loader_table;
use super::plot::{draw_png, legend, plot_font};
use super::records::stage_medians;
use super::report::{io_error, opt, threads_label, write_json, Sections};
use super::scenes::{default_set, load};
use super::timing::ms_since;
use super::{median, progress_bar, BenchBackend, BenchOptions, Summary};
use fiatlux::gpu::native::NativeRenderer;
use fiatlux::gpu::{Context, GpuRenderer};
use fiatlux::scene::presets::{ring_lights, scaling_torus, split_torus};
use fiatlux::scene::Scene;
use fiatlux::{FrameStats, Outputs, Result, Stage, StageTimes};
use indicatif::ProgressBar;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Name of the default set's scene of the pixel series; a torus stands in without it.
const PIXEL_MESH: &str = "stanford-bunny";

/// Triangles of the torus that stands in for [`PIXEL_MESH`] when the shared meshes are absent.
const PIXEL_TORUS_TRIANGLES: u64 = 70_000;

/// What the scaling run measures ([`BenchOptions::scaling`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ScalingPlan {
    /// Triangle counts of the torus of the triangle series, in increasing order (each is
    /// rounded to the nearest `2 * segments * sides` the torus can have).
    pub triangles: Vec<u64>,
    /// Image size of the triangle series.
    pub triangle_size: (u32, u32),
    /// Image sizes of the pixel series, in increasing order.
    pub sizes: Vec<(u32, u32)>,
    /// From this many triangles, or from `few_frames_pixels` pixels, a run has at most
    /// `few_frames` timed frames (the largest scenes take seconds a frame).
    pub few_frames_triangles: u64,
    /// See `few_frames_triangles`.
    pub few_frames_pixels: u64,
    /// Timed frames of the largest runs.
    pub few_frames: u32,
    /// Triangle counts of the OBJ files the loader measurement writes and loads
    /// ([`LoaderRecord`](crate::bench::LoaderRecord)); empty: none.
    pub loader_triangles: Vec<u64>,
    /// Triangles of the objects series: the torus at this count as one object, then cut into
    /// `objects` objects with `object_materials` materials ([`split_torus`]), at
    /// `triangle_size`; 0: no objects series.
    ///
    /// [`split_torus`]: fiatlux::scene::presets::split_torus
    pub objects_triangles: u64,
    /// Objects of the objects series' cut torus.
    pub objects: usize,
    /// Materials of the objects series' cut torus.
    pub object_materials: usize,
    /// The JSON of an earlier scaling run (`--json`), whose compute-path frame times the plot
    /// draws beside this run's as "gpu before" (the table and the JSON hold this run only).
    pub before: Option<std::path::PathBuf>,
}

impl Default for ScalingPlan {
    fn default() -> Self {
        ScalingPlan {
            triangles: vec![
                10_000, 40_000, 160_000, 640_000, 1_100_000, 2_500_000, 4_400_000, 16_000_000,
            ],
            triangle_size: (1920, 1080),
            sizes: vec![
                (640, 360),
                (1280, 720),
                (1920, 1080),
                (3840, 2160),
                (7680, 4320),
            ],
            few_frames_triangles: 2_000_000,
            few_frames_pixels: 30_000_000,
            few_frames: 2,
            loader_triangles: vec![1_100_000, 4_400_000],
            objects_triangles: 1_000_000,
            objects: 64,
            object_materials: 16,
            before: None,
        }
    }
}

/// One run of the scaling: a scene at one triangle count and one resolution, on one backend.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ScalingRecord {
    /// "triangles" (the torus at increasing counts), "pixels" (one scene at increasing
    /// resolutions) or "objects" (one torus as one object and cut into many).
    pub series: String,
    /// Scene name.
    pub scene: String,
    /// "gpu" or "native".
    pub backend: String,
    /// Triangles in the scene.
    pub triangles: u64,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// `width * height`.
    pub pixels: u64,
    /// Timed frames (0 when refused before the first).
    pub frames: u32,
    /// Why the backend refused the scene (its error), `None` when it rendered it; a refused
    /// run has no times.
    pub refused: Option<String>,
    /// Median frame time in ms: GPU timestamps (the compute path's five stages; native's
    /// render pass), the wall time without them.
    pub ms_median: Option<f64>,
    /// Fastest frame, ms.
    pub ms_min: Option<f64>,
    /// Slowest frame, ms.
    pub ms_max: Option<f64>,
    /// Median wall time of the whole `render` call (upload, submission, wait, read-back), ms.
    pub wall_ms_median: Option<f64>,
    /// Every timed frame's time, in order, ms.
    pub frame_ms: Vec<f64>,
    /// Median per-stage GPU times (compute path only).
    pub stage_ms: Option<StageTimes>,
    /// Vertex plus setup stage per input triangle, ns (compute path only).
    pub vertex_setup_ns_per_triangle: Option<f64>,
    /// The whole frame (`ms_median`) per input triangle, ns.
    pub frame_ns_per_triangle: Option<f64>,
    /// Fill plus shade stage per pixel of the image, ns (compute path only).
    pub fill_shade_ns_per_pixel: Option<f64>,
    /// The whole frame per pixel of the image, ns.
    pub frame_ns_per_pixel: Option<f64>,
    /// The compute path's median over native's on the same scene and size (in both records
    /// of the pair); `None` unless both rendered it.
    pub gpu_vs_native: Option<f64>,
    /// Device memory in the compute path's buffers after the frame
    /// ([`FrameStats::device_bytes`]).
    pub device_bytes: Option<u64>,
    /// Triangles that reached the rasterizer (compute path only).
    pub triangles_drawn: Option<u64>,
    /// Pixels shaded in the last frame (compute path only).
    pub pixels_shaded: Option<u64>,
}

/// The timings of one backend on one scene, or why it refused it.
#[derive(Default)]
struct Run {
    ms: Vec<f64>,
    wall: Vec<f64>,
    stages: Vec<StageTimes>,
    stats: Option<FrameStats>,
    refused: Option<String>,
}

impl Run {
    /// Records one render's outcome; an error refuses the rest of the run.
    fn push(&mut self, outcome: Result<FrameStats>, wall: f64, timed: bool) {
        match outcome {
            Err(e) => self.refused = Some(e.to_string()),
            Ok(stats) => {
                if timed {
                    self.wall.push(wall);
                    self.ms.push(stats.gpu_ms.unwrap_or(wall));
                    if let Some(s) = &stats.stage_ms {
                        self.stages.push(s.clone());
                    }
                }
                self.stats = Some(stats);
            }
        }
    }
}

/// The renderers of the scaling run.
struct Renderers {
    gpu: Option<GpuRenderer>,
    native: Option<NativeRenderer>,
}

/// Renders `scene` `warmup + frames` times with each renderer, interleaved frame by frame; a
/// backend whose render fails is refused with the error from then on.
fn time_runs(
    r: &mut Renderers,
    scene: &Scene,
    (w, h): (u32, u32),
    frames: u32,
    warmup: u32,
    bar: &ProgressBar,
) -> (Option<Run>, Option<Run>) {
    let mut gpu_run = r.gpu.as_ref().map(|_| Run::default());
    let mut native_run = r.native.as_ref().map(|_| Run::default());
    for i in 0..warmup + frames {
        let timed = i >= warmup;
        if let (Some(g), Some(run)) = (r.gpu.as_mut(), gpu_run.as_mut()) {
            if run.refused.is_none() {
                let t = Instant::now();
                // Colour only, as the main benchmark times it (native: its plain pass).
                let outcome = g.render_with(scene, w, h, Outputs::COLOR).map(|f| f.stats);
                run.push(outcome, ms_since(t), timed);
            }
        }
        if let (Some(n), Some(run)) = (r.native.as_mut(), native_run.as_mut()) {
            if run.refused.is_none() {
                let t = Instant::now();
                let outcome = n.render_with(scene, w, h, Outputs::COLOR).map(|f| f.stats);
                run.push(outcome, ms_since(t), timed);
            }
        }
        bar.tick();
    }
    (gpu_run, native_run)
}

/// The records of one scene at one size: gpu and native, with their ratio.
fn records_of(
    series: &str,
    scene_name: &str,
    triangles: u64,
    (w, h): (u32, u32),
    runs: [(&str, Option<Run>); 2],
) -> Vec<ScalingRecord> {
    let pixels = w as u64 * h as u64;
    let mut records: Vec<ScalingRecord> = Vec::new();
    for (backend, run) in runs {
        let Some(run) = run else { continue };
        let s = Summary::of(&run.ms);
        let stages = stage_medians(&run.stages);
        let per = |ms: f64, n: u64| (n > 0).then(|| ms * 1e6 / n as f64);
        let gpu = backend == BenchBackend::Gpu.name();
        let stats = run.stats.as_ref().filter(|_| gpu);
        let rendered = run.refused.is_none();
        records.push(ScalingRecord {
            series: series.into(),
            scene: scene_name.into(),
            backend: backend.into(),
            triangles,
            width: w,
            height: h,
            pixels,
            frames: run.ms.len() as u32,
            ms_median: s.map(|s| s.median).filter(|_| rendered),
            ms_min: s.map(|s| s.min).filter(|_| rendered),
            ms_max: s.map(|s| s.max).filter(|_| rendered),
            wall_ms_median: median(&run.wall).filter(|_| rendered),
            frame_ms: run.ms.clone(),
            vertex_setup_ns_per_triangle: stages
                .as_ref()
                .and_then(|t| per(t[Stage::Vertex] + t[Stage::Setup], triangles)),
            fill_shade_ns_per_pixel: stages
                .as_ref()
                .and_then(|t| per(t[Stage::Fill] + t[Stage::Shade], pixels)),
            frame_ns_per_triangle: s
                .filter(|_| rendered)
                .and_then(|s| per(s.median, triangles)),
            frame_ns_per_pixel: s.filter(|_| rendered).and_then(|s| per(s.median, pixels)),
            stage_ms: stages.filter(|_| rendered),
            device_bytes: stats.map(|s| s.device_bytes),
            triangles_drawn: stats.map(|s| s.triangles_drawn),
            pixels_shaded: stats.map(|s| s.pixels_shaded),
            refused: run.refused,
            gpu_vs_native: None,
        });
    }
    let median_of = |name: &str| {
        records
            .iter()
            .find(|r| r.backend == name)
            .and_then(|r| r.ms_median)
    };
    let ratio = median_of("gpu")
        .zip(median_of("native"))
        .map(|(g, n)| g / n);
    for r in &mut records {
        r.gpu_vs_native = ratio;
    }
    records
}

/// The scene of the pixel series for an image of aspect `aspect`: the Stanford bunny of the
/// default set, or a torus when the shared meshes are absent; with its name.
fn pixel_scene(aspect: f32) -> Result<(String, Scene)> {
    match default_set().into_iter().find(|s| s.name == PIXEL_MESH) {
        Some(spec) => Ok((spec.name.clone(), load(&spec, aspect)?.0)),
        None => Ok(("torus".into(), scaling_torus(PIXEL_TORUS_TRIANGLES, aspect))),
    }
}

/// Aspect of a `(w, h)` image.
fn aspect((w, h): (u32, u32)) -> f32 {
    w.max(1) as f32 / h.max(1) as f32
}

/// Runs the scaling (`fiatlux bench --scaling`): the triangle series of `options.scaling`
/// (the torus of [`scaling_torus`] at each count, at `triangle_size`), its objects series (one
/// torus as one object and as many, with many materials, [`split_torus`]) and its pixel series
/// (the Stanford bunny, or a torus without the shared meshes, at each size), each run after
/// `warmup` untimed frames with `frames` timed ones (at most `few_frames` for the largest),
/// gpu and native interleaved.  A scene a backend refuses (an error from its render, such as
/// [`Error::InvalidScene`] for buffers beyond the device's memory) is a record with the error
/// in `refused`, not an error here.  Prints a header line and a table to stdout, writes the
/// JSON file (`scaling` beside an empty `records`) and the log-log plot if asked.  Of
/// `options` it also uses `backends` (gpu and native; empty: both), `lights` and `progress`.
///
/// [`scaling_torus`]: fiatlux::scene::presets::scaling_torus
/// [`split_torus`]: fiatlux::scene::presets::split_torus
/// [`Error::InvalidScene`]: fiatlux::Error::InvalidScene
pub fn run_scaling(options: &BenchOptions) -> Result<Vec<ScalingRecord>> {
    let plan = &options.scaling;
    let wants = |b: BenchBackend| options.backends.is_empty() || options.backends.contains(&b);
    let bar = progress_bar(
        options.progress,
        (plan.triangles.len() + plan.sizes.len() + 2 * (plan.objects_triangles > 0) as usize)
            as u64,
    );
    bar.set_message("compiling shaders");
    let ctx = Arc::new(Context::new()?);
    let device = format!("{} ({})", ctx.info.name, ctx.info.device_type);
    let mut renderers = Renderers {
        gpu: None,
        native: None,
    };
    // A renderer keeps the buffers of its largest frame: each series starts with a fresh one,
    // so that `device_bytes` is what the series' own frames need.
    let new_gpu = || -> Result<Option<GpuRenderer>> {
        if !wants(BenchBackend::Gpu) {
            return Ok(None);
        }
        let mut g = GpuRenderer::with_context(ctx.clone())?;
        g.warm_up()?;
        Ok(Some(g))
    };
    renderers.gpu = new_gpu()?;
    if wants(BenchBackend::Native) {
        let mut n = NativeRenderer::with_context(ctx.clone())?;
        n.warm_up()?;
        renderers.native = Some(n);
    }
    let with_lights = |mut scene: Scene| {
        if let Some(n) = options.lights {
            scene.lights = ring_lights(&scene, n);
        }
        scene
    };
    let frames_for = |triangles: u64, (w, h): (u32, u32)| {
        let frames = options.frames.max(1);
        if triangles >= plan.few_frames_triangles || w as u64 * h as u64 >= plan.few_frames_pixels {
            frames.min(plan.few_frames.max(1))
        } else {
            frames
        }
    };
    let mut records = Vec::new();
    // One size of one series: timed on both backends, its records appended.
    let mut measure =
        |renderers: &mut Renderers, series: &str, name: &str, scene: Scene, size: (u32, u32)| {
            let scene = with_lights(scene);
            let triangles = scene.triangle_count() as u64;
            bar.set_message(format!(
                "{series}: {name} {triangles} {}x{}",
                size.0, size.1
            ));
            let frames = frames_for(triangles, size);
            let (g, n) = time_runs(renderers, &scene, size, frames, options.warmup, &bar);
            records.extend(records_of(
                series,
                name,
                triangles,
                size,
                [("gpu", g), ("native", n)],
            ));
            bar.inc(1);
        };
    let size = plan.triangle_size;
    for &wanted in &plan.triangles {
        let scene = scaling_torus(wanted, aspect(size));
        measure(&mut renderers, "triangles", "torus", scene, size);
    }
    if plan.objects_triangles > 0 {
        let t = plan.objects_triangles;
        measure(
            &mut renderers,
            "objects",
            "torus",
            scaling_torus(t, aspect(size)),
            size,
        );
        let scene = split_torus(t, plan.objects, plan.object_materials, aspect(size));
        let name = format!("torus {}/{}", scene.objects.len(), scene.materials.len());
        measure(&mut renderers, "objects", &name, scene, size);
    }
    if !plan.sizes.is_empty() {
        // A fresh renderer, so that the buffers kept from the largest torus do not count as
        // the bunny's device memory.
        renderers.gpu = None;
        renderers.gpu = new_gpu()?;
    }
    for &size in &plan.sizes {
        let (name, scene) = pixel_scene(aspect(size))?;
        measure(&mut renderers, "pixels", &name, scene, size);
    }
    let mut loads = Vec::new();
    for &triangles in &plan.loader_triangles {
        bar.set_message(format!("loader: {triangles} triangles"));
        loads.push(super::loader::measure(triangles, &std::env::temp_dir())?);
    }
    bar.finish_and_clear();

    println!(
        "scaling: device {device}; {}MESA_SHADER_CACHE_DISABLE={}; {} timed frames after {} \
         warm-up ({} from {} triangles or {} pixels); ms: GPU timestamps (medians)",
        threads_label(),
        std::env::var("MESA_SHADER_CACHE_DISABLE").unwrap_or_else(|_| "(unset)".into()),
        options.frames.max(1),
        options.warmup,
        plan.few_frames.max(1).min(options.frames.max(1)),
        plan.few_frames_triangles,
        plan.few_frames_pixels,
    );
    print!("{}", scaling_table(&records));
    if !loads.is_empty() {
        println!("OBJ loader (the torus written with positions, normals and v//vn faces):");
        print!("{}", loader_table(&loads));
    }
    if let Some(path) = &options.json {
        let sections = Sections {
            scaling: &records,
            loader: &loads,
            ..Default::default()
        };
        write_json(
            path,
            &device,
            (options.frames.max(1), options.warmup),
            sections,
        )?;
    }
    if let Some(path) = &options.plot {
        let mut drawn = records.clone();
        if let Some(before) = &plan.before {
            drawn.extend(before_records(before)?);
        }
        plot_scaling(&drawn, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(records)
}

/// Backend name of an earlier run's compute-path records in the plot ([`ScalingPlan::before`]).
pub const BEFORE: &str = "gpu before";

/// The compute path's records of an earlier scaling run's JSON file (its `scaling` section),
/// renamed [`BEFORE`], with what the plot draws: series, scene, size, triangles and median.
pub fn before_records(path: &Path) -> Result<Vec<ScalingRecord>> {
    let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
    let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| io_error(path, e))?;
    let Some(runs) = json.get("scaling").and_then(|s| s.as_array()) else {
        return Err(io_error(
            path,
            "no \"scaling\" section (a --scaling run's --json)",
        ));
    };
    let text_of =
        |r: &serde_json::Value, k: &str| r.get(k).and_then(|v| v.as_str()).map(String::from);
    let int_of = |r: &serde_json::Value, k: &str| r.get(k).and_then(|v| v.as_u64()).unwrap_or(0);
    Ok(runs
        .iter()
        .filter(|r| text_of(r, "backend").as_deref() == Some("gpu"))
        .map(|r| ScalingRecord {
            series: text_of(r, "series").unwrap_or_default(),
            scene: text_of(r, "scene").unwrap_or_default(),
            backend: BEFORE.into(),
            triangles: int_of(r, "triangles"),
            width: int_of(r, "width") as u32,
            height: int_of(r, "height") as u32,
            pixels: int_of(r, "pixels"),
            ms_median: r.get("ms_median").and_then(|v| v.as_f64()),
            refused: text_of(r, "refused"),
            ..Default::default()
        })
        .collect())
}

/// The scaling records as a text table, one line per run; a refused run shows its error.
pub fn scaling_table(records: &[ScalingRecord]) -> String {
    let mut s = String::new();
    let mut header = format!(
        "{:<9} {:<14} {:<7} {:>9} {:>9} {:>9} {:>9} |",
        "series", "scene", "backend", "tris", "size", "median", "wall"
    );
    for stage in Stage::ALL {
        let _ = write!(header, " {:>8}", stage.name());
    }
    let _ = write!(
        header,
        " | {:>9} {:>9} {:>9} {:>9} | {:>7} {:>9}",
        "vs+su ns/t", "frame ns/t", "fl+sh ns/p", "frame ns/p", "gpu/nat", "dev MiB"
    );
    let _ = writeln!(s, "{header}");
    for r in records {
        let mut line = format!(
            "{:<9} {:<14} {:<7} {:>9} {:>9} {:>9} {:>9} |",
            r.series,
            r.scene,
            r.backend,
            r.triangles,
            format!("{}x{}", r.width, r.height),
            opt(r.ms_median, 2),
            opt(r.wall_ms_median, 1),
        );
        if let Some(why) = &r.refused {
            let _ = writeln!(s, "{line} refused: {why}");
            continue;
        }
        for stage in Stage::ALL {
            let _ = write!(
                line,
                " {:>8}",
                opt(r.stage_ms.as_ref().map(|t| t[stage]), 2)
            );
        }
        let _ = write!(
            line,
            " | {:>10} {:>10} {:>10} {:>10} | {:>7} {:>9}",
            opt(r.vertex_setup_ns_per_triangle, 1),
            opt(r.frame_ns_per_triangle, 1),
            opt(r.fill_shade_ns_per_pixel, 2),
            opt(r.frame_ns_per_pixel, 2),
            opt(r.gpu_vs_native, 2),
            opt(r.device_bytes.map(|b| b as f64 / (1 << 20) as f64), 1),
        );
        let _ = writeln!(s, "{line}");
    }
    s
}

/// Draws the scaling records as a PNG: frame time against triangles (left) and against pixels
/// (right), both axes logarithmic, a line per backend (and one for [`BEFORE`] records, an
/// earlier run's compute path); refused runs are left out.
pub fn plot_scaling(records: &[ScalingRecord], path: &Path) -> Result<()> {
    let text = plot_font();
    draw_scaling(records, path, text)
}

/// [`plot_scaling`], with the labels and the mesh when `text` (a font is registered).
fn draw_scaling(records: &[ScalingRecord], path: &Path, text: bool) -> Result<()> {
    use plotters::prelude::*;
    let err = |e: String| io_error(path, format!("drawing the plot: {e}"));
    let colour = |backend: &str| match backend {
        "gpu" => RGBColor(200, 60, 40),
        BEFORE => RGBColor(235, 165, 140),
        _ => RGBColor(40, 110, 200),
    };
    // Per panel: (series, x of a record, axis title).
    type XOf = fn(&ScalingRecord) -> f64;
    let panels: [(&str, XOf, &str); 2] = [
        ("triangles", |r| r.triangles as f64, "triangles (torus)"),
        ("pixels", |r| r.pixels as f64, "pixels"),
    ];
    let points = |series: &str, backend: &str, x: XOf| -> Vec<(f64, f64)> {
        records
            .iter()
            .filter(|r| r.series == series && r.backend == backend)
            .filter_map(|r| r.ms_median.filter(|&m| m > 0.0).map(|m| (x(r), m)))
            .collect()
    };
    if records.iter().all(|r| r.ms_median.is_none()) {
        return Err(io_error(path, "no scaling runs with times to plot"));
    }
    draw_png(path, (1400, 560), |root| {
        let areas = root.split_evenly((1, 2));
        for (area, (series, x, title)) in areas.iter().zip(panels) {
            let all: Vec<(f64, f64)> = ["gpu", "native", BEFORE]
                .iter()
                .flat_map(|b| points(series, b, x))
                .collect();
            let bounds = |v: &mut dyn Iterator<Item = f64>| {
                let (lo, hi) = v.fold((f64::INFINITY, 0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
                if lo.is_finite() {
                    (lo / 1.5, hi * 1.5)
                } else {
                    (1.0, 10.0)
                }
            };
            let (x_lo, x_hi) = bounds(&mut all.iter().map(|p| p.0));
            let (y_lo, y_hi) = bounds(&mut all.iter().map(|p| p.1));
            let scene = records
                .iter()
                .find(|r| r.series == series)
                .map_or("", |r| r.scene.as_str());
            let mut b = ChartBuilder::on(area);
            b.margin(14)
                .x_label_area_size(if text { 44 } else { 8 })
                .y_label_area_size(if text { 70 } else { 8 });
            if text {
                let fixed = records
                    .iter()
                    .find(|r| r.series == series)
                    .map(|r| {
                        if series == "triangles" {
                            format!("{}x{}", r.width, r.height)
                        } else {
                            format!("{} triangles", r.triangles)
                        }
                    })
                    .unwrap_or_default();
                b.caption(
                    format!("frame time against {series}: {scene}, {fixed}"),
                    ("sans-serif", 17),
                );
            }
            let mut chart = b
                .build_cartesian_2d(
                    (x_lo..x_hi).log_scale().with_key_points(ticks(x_lo, x_hi)),
                    (y_lo..y_hi).log_scale().with_key_points(ticks(y_lo, y_hi)),
                )
                .map_err(|e| err(e.to_string()))?;
            if text {
                chart
                    .configure_mesh()
                    .x_desc(title)
                    .y_desc("frame time (ms, GPU timestamps)")
                    .x_label_formatter(&|v| compact(*v))
                    .y_label_formatter(&|v| compact(*v))
                    .draw()
                    .map_err(|e| err(e.to_string()))?;
            }
            for backend in [BEFORE, "gpu", "native"] {
                let pts = points(series, backend, x);
                if pts.is_empty() {
                    continue;
                }
                let c = colour(backend);
                let line = chart
                    .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?;
                if text {
                    line.label(backend).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))
                    .map_err(|e| err(e.to_string()))?;
            }
            if text {
                // Refused runs have no point: a line under the legend says which.
                let refused: Vec<String> = records
                    .iter()
                    .filter(|r| r.series == series && r.refused.is_some())
                    .map(|r| {
                        format!(
                            "{} refused {}x{}, {} triangles",
                            r.backend,
                            r.width,
                            r.height,
                            compact(r.triangles as f64)
                        )
                    })
                    .collect();
                for (k, line) in refused.iter().enumerate() {
                    area.draw(&Text::new(
                        line.clone(),
                        (110, 110 + 18 * k as i32),
                        ("sans-serif", 14),
                    ))
                    .map_err(|e| err(e.to_string()))?;
                }
                legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(err)?;
            }
        }
        Ok(())
    })
}

/// Ticks of a logarithmic axis from `lo` to `hi`: 1, 2 and 5 times the powers of ten between.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut decade = 10f64.powf(lo.max(1e-9).log10().floor());
    while decade <= hi {
        ticks.extend(
            [1.0, 2.0, 5.0]
                .map(|m| m * decade)
                .into_iter()
                .filter(|t| (lo..=hi).contains(t)),
        );
        decade *= 10.0;
    }
    ticks
}

/// A tick label: 1.5k, 2M, 0.25 and so on.
fn compact(v: f64) -> String {
    let trim = |x: f64| {
        let s = format!("{x:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if v >= 1e6 {
        format!("{}M", trim(v / 1e6))
    } else if v >= 1e3 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(ms: &[f64], stages: Option<StageTimes>, refused: Option<&str>) -> Run {
        Run {
            ms: ms.to_vec(),
            wall: ms.to_vec(),
            stages: stages.into_iter().collect(),
            stats: Some(FrameStats {
                device_bytes: 1 << 20,
                ..Default::default()
            }),
            refused: refused.map(Into::into),
        }
    }

    #[test]
    fn records_have_per_triangle_and_per_pixel_costs_and_the_ratio() {
        let stages = StageTimes::from_fn(|s| (s.index() + 1) as f64);
        let r = records_of(
            "triangles",
            "torus",
            1000,
            (100, 10),
            [
                ("gpu", Some(run(&[15.0], Some(stages.clone()), None))),
                ("native", Some(run(&[5.0], None, None))),
            ],
        );
        assert_eq!(r.len(), 2);
        let (g, n) = (&r[0], &r[1]);
        // vertex 1 ms + setup 2 ms over 1000 triangles; fill 4 + shade 5 over 1000 pixels.
        assert!((g.vertex_setup_ns_per_triangle.unwrap() - 3000.0).abs() < 1e-9);
        assert!((g.fill_shade_ns_per_pixel.unwrap() - 9000.0).abs() < 1e-9);
        assert!((g.frame_ns_per_triangle.unwrap() - 15000.0).abs() < 1e-9);
        assert_eq!((g.gpu_vs_native, n.gpu_vs_native), (Some(3.0), Some(3.0)));
        assert_eq!((g.device_bytes, n.device_bytes), (Some(1 << 20), None));
        assert_eq!(n.vertex_setup_ns_per_triangle, None);

        let r = records_of(
            "triangles",
            "torus",
            1000,
            (100, 10),
            [
                ("gpu", Some(run(&[], None, Some("too big")))),
                ("native", Some(run(&[5.0], None, None))),
            ],
        );
        assert_eq!((r[0].ms_median, r[0].gpu_vs_native), (None, None));
        let t = scaling_table(&r);
        assert!(t.contains("refused: too big"), "{t}");
        let dir = std::env::temp_dir().join(format!("fiatlux-scaling-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("scaling.png");
        draw_scaling(&r, &png, false).unwrap();
        assert_eq!(image::open(&png).unwrap().width(), 1400);
        // An earlier run's JSON adds its compute path as "gpu before".
        let json = dir.join("before.json");
        let earlier = records_of(
            "triangles",
            "torus",
            1000,
            (100, 10),
            [
                ("gpu", Some(run(&[30.0], Some(stages), None))),
                ("native", Some(run(&[5.0], None, None))),
            ],
        );
        let sections = Sections {
            scaling: &earlier,
            ..Default::default()
        };
        super::super::report::write_json(&json, "test", (1, 1), sections).unwrap();
        let before = before_records(&json).unwrap();
        assert_eq!(before.len(), 1);
        assert_eq!(
            (before[0].backend.as_str(), before[0].ms_median),
            (BEFORE, Some(30.0))
        );
        assert_eq!((before[0].triangles, before[0].width), (1000, 100));
        let mut with_before = r.clone();
        with_before.extend(before);
        draw_scaling(&with_before, &png, false).unwrap();
        assert!(before_records(&png).is_err(), "not JSON");
        plot_scaling(&r, &png).unwrap();
        assert!(
            draw_scaling(&r[..1], &png, false).is_err(),
            "nothing to plot"
        );
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(ticks(15.0, 600.0), [20.0, 50.0, 100.0, 200.0, 500.0]);
        assert_eq!(compact(1_500_000.0), "1.5M");
        assert_eq!(compact(2000.0), "2k");
        assert_eq!(compact(0.25), "0.25");
    }
}
