//! The ablation: the compute path's skips turned off one at a time, on the Stanford bunny,
//! [`away_scene`] and a textured checkerboard floor, with the time each one saves and a check
//! that no pixel changes.

use super::records::stage_medians;
use super::report::{opt, threads_label, write_json, Sections};
use super::scenes::{default_set, load, repository_root, SHARED_MESHES};
use super::timing::ms_since;
use super::{median, progress_bar, BenchOptions, Summary};
use fiatlux::gpu::{Context, GpuRenderer, Skips};
use fiatlux::scene::presets::{away_scene, checker_floor, ring_lights};
use fiatlux::scene::Scene;
use fiatlux::{Frame, FrameStats, Result, Stage, StageTimes};
use indicatif::ProgressBar;
use serde::Serialize;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

/// Name of the default set's scene that the ablation renders besides [`away_scene`].
pub(super) const ABLATION_MESH: &str = "stanford-bunny";

/// Default image size of the ablation.
pub(super) const ABLATION_SIZE: (u32, u32) = (1920, 1080);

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
    /// Median GPU time per frame, the sum of the stage timestamps ([`fiatlux::StageTimes::total`]),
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

/// Runs the ablation of one scene with `gpu`: every configuration of [`ablation_configs`] in
/// turn, each with `warmup` (at least one) untimed frames and then `frames` (at least one)
/// timed ones, and returns one record per configuration.  Every frame is compared with the
/// first frame with every skip on (`identical`); a difference is reported in the record, not
/// as an error.  The renderer's skips are restored afterwards.
///
/// ```no_run
/// let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
/// let scene = fiatlux::scene::presets::away_scene();
/// let records = fiatlux_cli::bench::ablate(&mut gpu, "away", &scene, (640, 360), 3, 1)?;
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

/// [`ablate`], with a progress bar.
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
                    Some(b) => worst[c] = worst[c].max(b.differing_pixels(&frame) as u64),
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
                worst[c] = worst[c].max(baseline.differing_pixels(&frame) as u64);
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
        let mut header = String::from("| skip off | frame ms (median) | GPU ms |");
        let mut rule = String::from("|---|---:|---:|");
        for stage in Stage::ALL {
            let _ = write!(header, " {stage} |");
            rule.push_str("---:|");
        }
        header.push_str(" vs all on | identical |");
        rule.push_str("---:|---|");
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
                "| {label} | {:.2} | {} |",
                r.wall_ms_median,
                opt(r.gpu_ms_median, 2)
            );
            for stage in Stage::ALL {
                let _ = write!(s, " {} |", opt(st.map(|t| t[stage]), 2));
            }
            let _ = write!(
                s,
                " {:.2}x | {} |",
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
/// (skipped with a warning when the shared meshes are absent), [`away_scene`] and the textured
/// floor of [`checker_floor`], one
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
                repository_root().join(relative).display()
            );
        }
    }
    scenes.push(("away".into(), away_scene()));
    // Textured: the specialization skip then also compiles the filter and the map kinds in.
    scenes.push((
        "textured floor".into(),
        checker_floor(fiatlux::scene::TextureFilter::Trilinear, true),
    ));
    // Shadows from the default scene's key light: what the shadow-map cache and the culling of
    // cube faces that miss the scene save.
    scenes.push(("default, shadows".into(), Scene::default_scene()));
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
        let sections = Sections {
            ablation: &records,
            ..Default::default()
        };
        write_json(path, &device, (frames, warmup), sections)?;
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fiatlux::abi::NO_TRIANGLE;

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
                samples: 1,
                depth: vec![f32::INFINITY; 2],
                triangle: vec![NO_TRIANGLE, id],
                stats: Default::default(),
            };
            f.color.put_pixel(0, 0, image::Rgba([red, 0, 0, 255]));
            f
        };
        assert_eq!(frame(1, 0).differing_pixels(&frame(1, 0)), 0);
        assert_eq!(frame(1, 0).differing_pixels(&frame(2, 0)), 1);
        assert_eq!(frame(1, 0).differing_pixels(&frame(2, 9)), 2);
        let mut wider = frame(1, 0);
        wider.color = image::RgbaImage::new(3, 1);
        wider.triangle.push(NO_TRIANGLE);
        wider.depth.push(f32::INFINITY);
        assert_eq!(frame(1, 0).differing_pixels(&wider), 3);
    }
}
