//! The headless benchmark: run time against error, side by side with the device's own
//! rasterizer.
//!
//! [`run`] renders each scene with the chosen backends — the compute path
//! ([`fiatlux::gpu::GpuRenderer`]), the CPU reference ([`fiatlux::reference`]) and the device's own
//! graphics pipeline ([`fiatlux::gpu::native::NativeRenderer`]) — and reports per run: the
//! median, minimum and maximum frame time over the timed frames (after warm-up frames), the
//! shader compile time on its own, the per-stage GPU times, the triangles in and drawn, the
//! error against the CPU reference ([`fiatlux::compare::compare`]) and, for native, how many
//! pixels its coverage differs from the compute path's.
//!
//! Frame times (`ms_*`) are GPU timestamps where there are any: for the compute path the span
//! of its five stages (the depth clear is timed with fill, the colour clear with shade), for
//! native the render pass including its clears; read-back is in neither.  The CPU reference's are wall
//! times of a whole render.  `wall_ms_median` is the wall time of the whole `render` call for
//! every backend (upload, submission, wait, read-back).  The timed frames of both GPU backends
//! ask for the colour only ([`fiatlux::Outputs::COLOR`]), as a user who wants the image would:
//! native then runs its plain pass, colour and depth attachments with back faces of one-sided
//! materials culled, the pipeline a user would write; the triangle-id attachment that the
//! coverage comparison needs is drawn in one more, untimed, frame of each backend.
//! [`UnitCosts`] divides each stage's median time by the work it is bound by (input
//! triangles, bin entries, shaded pixels, lights).
//!
//! The **sweep** renders icospheres of increasing subdivision level against the analytic
//! sphere they approximate: silhouette error is the number of pixels whose coverage differs
//! from the exact disc (a ray-sphere intersection per pixel centre, in f64), shading error the
//! colour difference from the true sphere shaded in f64 with its exact normal, over the pixels
//! both cover.  The compute path runs every level with each shading model (flat, Gouraud,
//! Phong); native runs Phong, the only model its fragment shader evaluates.  Each level is
//! also rendered (Phong, compute path) at the sample counts of `sweep_samples` (1, 4 and 16
//! by default), against the exact disc by the area-weighted coverage error: per pixel, |the
//! fraction of its area inside the disc - the fraction of its samples covered|, summed over
//! the pixels, and its mean over the pixels the disc's boundary crosses.  [`BenchOptions`]'s
//! `plot` draws time against error as a PNG, a series per backend, model and sample count.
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
//! The **scaling** ([`run_scaling`], `fiatlux bench --scaling`) measures how the compute path
//! and native grow with the input: a torus ([`scaling_torus`]) at increasing triangle counts
//! at 1920x1080, and the Stanford bunny at increasing resolutions, with the stage costs per
//! input triangle and per pixel, the ratio of the two backends and the device memory; a
//! scene a backend refuses (too large for the device) is a record that says why.
//!
//! The **texture filters** ([`run_textures`], `fiatlux bench --textures`) render a checkerboard
//! plane receding to the horizon and a textured sphere with each filter, time them against the
//! same scenes untextured, and measure each filter's error against the CPU reference rendered
//! with 16x16 samples a pixel.
//!
//! The procedural scenes are plain descriptions in [`fiatlux::scene::presets`]
//! ([`sweep_scene`], [`away_scene`], [`ring_lights`], ...), there without the benchmark; the
//! default set ([`default_set`], built by [`load`]) adds the shared meshes beside the
//! repository.  This module holds the rest, one part per file: the scene set, the records and
//! the statistics over their frames, the renderers and the timed frames of one scene, the
//! sweep, the tables and the JSON file, the plot, the ablation, the shading-model comparison
//! ([`run_models`]) and the exact shadows that the shadow-map comparison measures against
//! ([`shadow_error`]).
//!
//! [`away_scene`]: fiatlux::scene::presets::away_scene
//! [`ring_lights`]: fiatlux::scene::presets::ring_lights
//! [`scaling_torus`]: fiatlux::scene::presets::scaling_torus
//! [`sweep_scene`]: fiatlux::scene::presets::sweep_scene
//! [`Skips`]: fiatlux::gpu::Skips
//! [`Skips::each_off`]: fiatlux::gpu::Skips::each_off
//!
//! ```no_run
//! let records = fiatlux_cli::bench::run(&fiatlux_cli::bench::BenchOptions {
//!     frames: 3,
//!     json: Some("bench.json".into()),
//!     ..Default::default()
//! })?;
//! # Ok::<(), fiatlux::Error>(())
//! ```

mod ablation;
mod area;
mod bvh;
mod cutouts;
mod loader;
mod models;
mod plot;
mod records;
mod report;
mod scaling;
mod scenes;
mod shadow_error;
mod shadows;
mod sweep;
mod textures;
mod timing;

pub use ablation::{ablate, ablation_configs, ablation_table, run_ablation, AblationRecord};
pub use cutouts::{run_cutouts, CutoutRecord, CUTOUT_BENCH_SIZE, CUTOUT_ERROR_SIZE, CUTOUT_ROWS};
pub use loader::{loader_table, LoaderRecord};
pub use models::{run_models, ModelRecord};
pub use plot::plot;
pub use records::{ErrorFigures, Record, SweepFigures, UnitCosts};
pub use report::table;
pub use scaling::{
    before_records, plot_scaling, run_scaling, scaling_table, ScalingPlan, ScalingRecord, BEFORE,
};
pub use scenes::{default_set, load, SceneSource, SceneSpec};
pub use shadow_error::{shadow_error, ShadowError};
pub use shadows::{
    plot_shadows, run_shadows, spot_key_scene, ShadowRecord, SHADOW_BENCH_SIZE, SHADOW_ERROR_SIZE,
    SHADOW_MAP_SIZES, SHADOW_PCF,
};
pub use textures::{
    run_textures, TextureRecord, SUPERSAMPLE, TEXTURE_BENCH_SIZE, TEXTURE_ERROR_SIZE,
};

pub use fiatlux::stats::{median, Summary};

use fiatlux::scene::presets::ring_lights;
use fiatlux::scene::procedural;
use fiatlux::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use report::io_error;
use std::path::PathBuf;
use timing::{bench_scene, Renderers};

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
    /// OBJ or glTF files (or scene files, `.json`); empty: the default set ([`default_set`]).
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
    /// The triangle counts and image sizes of the scaling run ([`run_scaling`]).
    pub scaling: ScalingPlan,
    /// Samples per pixel of the scenes' runs (not the sweep's): the compute path, the
    /// reference and native at this count, native skipped with a note where its device
    /// does not render it.
    pub samples: u32,
    /// The sweep's sample counts: each level at each count (1, 4 and 16 by default).
    pub sweep_samples: Vec<u32>,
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
            scaling: ScalingPlan::default(),
            samples: 1,
            sweep_samples: vec![1, 4, 16],
        }
    }
}

/// The benchmark's progress bar on stderr with `len` steps (hidden unless `show`; indicatif
/// draws it only when stderr is a terminal).
pub(super) fn progress_bar(show: bool, len: u64) -> ProgressBar {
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
    fiatlux::raster::check_samples(options.samples)?;
    for &n in &options.sweep_samples {
        fiatlux::raster::check_samples(n)?;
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
        // The native baseline draws no shadows: every backend renders the scene without them
        // here (`fiatlux bench --shadows` times them).
        scene.shadows.set_all(scene.lights.len(), false);
        for warning in warnings {
            bar.suspend(|| eprintln!("warning: {}: {warning}", spec.name));
        }
        if let Some(n) = options.lights {
            scene.lights = ring_lights(&scene, n);
        }
        scene.antialias.samples = options.samples;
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
        records.extend(sweep::run_sweep(&mut renderers, options, size, &bar)?);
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
        report::write_json(
            path,
            &device,
            (options.frames.max(1), options.warmup),
            report::Sections {
                records: &records,
                ..Default::default()
            },
        )?;
    }
    if let Some(path) = &options.plot {
        plot(&records, path)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backend_names_round_trip() {
        for b in BenchBackend::ALL {
            assert_eq!(b.name().parse::<BenchBackend>(), Ok(b));
        }
        assert_eq!("NATIVE".parse::<BenchBackend>(), Ok(BenchBackend::Native));
        assert!("vulkan".parse::<BenchBackend>().is_err());
    }
}
