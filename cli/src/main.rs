//! `fiatlux`: render scenes and meshes with the compute rasterizer or the CPU reference.

mod render;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "fiatlux",
    version,
    about = "A triangle rasterizer in Vulkan compute shaders"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Benchmark run time against error: the compute path, the CPU reference and the device's
    /// own graphics pipeline side by side, then the icosphere sweep against the analytic sphere.
    Bench(BenchArgs),
    /// Render a mesh (OBJ + MTL, glTF), or the built-in default scene, to a PNG: one view or
    /// several, with depth, normals and ids beside the colour if asked.
    Render(render::RenderArgs),
}

/// What `fiatlux bench` takes.
#[derive(Args)]
struct BenchArgs {
    /// OBJ, glTF (or scene) files; without any, the default set: three procedural scenes and the
    /// shared meshes that are present.
    meshes: Vec<PathBuf>,
    /// Image width (default: each scene's own, 1920x1080 for the bunny, 1280x720 otherwise).
    #[arg(long)]
    width: Option<u32>,
    /// Image height.
    #[arg(long)]
    height: Option<u32>,
    /// Replace each scene's lights with N point lights around its bounding sphere.
    #[arg(long)]
    lights: Option<u32>,
    /// Timed frames per scene and backend, after one warm-up frame.
    #[arg(long, default_value_t = 5)]
    frames: u32,
    /// Backends, comma-separated: gpu, cpu, native (default: all three).
    #[arg(long, value_delimiter = ',')]
    backends: Vec<fiatlux_cli::bench::BenchBackend>,
    /// Write every record, with the device and environment, as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw the sweep (frame time against silhouette and shading error) as a PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Skip the icosphere sweep.
    #[arg(long)]
    no_sweep: bool,
    /// Highest icosphere level of the sweep (20 * 4^level triangles).
    #[arg(long, default_value_t = 7)]
    sweep_levels: u32,
    /// Samples per pixel of the scenes' runs (1, 2, 4, 8 or 16): the compute path, the
    /// reference and native at that count (native skipped, with a note, where its device
    /// does not render it).
    #[arg(long, default_value_t = 1)]
    samples: u32,
    /// The sweep's sample counts, comma-separated: every level at each.
    #[arg(long, value_delimiter = ',', default_value = "1,4,16")]
    sweep_samples: Vec<u32>,
    /// Run only the ablation of the compute path's skips: the Stanford bunny and a scene
    /// of objects mostly beside and behind the camera, each with every skip on, each skip
    /// off in turn and every skip off (default 1920x1080); exits with an error if any
    /// configuration changes the image.
    #[arg(long, conflicts_with_all = ["meshes", "backends", "plot"])]
    ablation: bool,
    /// Run only the shading-model comparison: the Stanford bunny (or the first mesh given)
    /// with flat, Gouraud, Phong, toon and the wireframe, each one's GPU time and its error
    /// against the CPU Phong reference (default 1920x1080).
    #[arg(long, conflicts_with_all = ["ablation", "backends", "plot"])]
    models: bool,
    /// Run only the scaling: a torus from 10 k to 16 M triangles at 1920x1080 and the Stanford
    /// bunny from 640x360 to 7680x4320, gpu and native, with the stage costs per triangle and
    /// per pixel; a scene the device refuses is reported as refused.  --plot draws time against
    /// triangles and against pixels, log-log.
    #[arg(long, conflicts_with_all = ["meshes", "ablation", "models"])]
    scaling: bool,
    /// Triangle counts of the scaling's torus, comma-separated (default: 10 k to 16 M).
    #[arg(long, value_delimiter = ',', requires = "scaling")]
    scaling_triangles: Vec<u64>,
    /// Image sizes of the scaling's pixel series, comma-separated WxH (default: 640x360 to
    /// 7680x4320).
    #[arg(long, value_delimiter = ',', value_parser = parse_size, requires = "scaling")]
    scaling_sizes: Vec<(u32, u32)>,
    /// Triangles of the scaling's objects series: the torus as one object against the same
    /// torus cut into 64 objects with 16 materials (default 1 M; 0: none).
    #[arg(long, requires = "scaling")]
    scaling_objects: Option<u64>,
    /// The JSON (--json) of an earlier --scaling run: --plot draws its compute path beside
    /// this run's, as "gpu before".
    #[arg(long, requires = "scaling")]
    scaling_before: Option<PathBuf>,
    /// Run only the texture-filter comparison: a checkerboard plane receding to the horizon
    /// and a textured sphere with each filter and untextured, each filter's shade time and
    /// its error at 240x136 against a 16x16 supersampled CPU reference (timed at 1920x1080 by
    /// default).
    #[arg(long, conflicts_with_all = ["meshes", "ablation", "models", "scaling", "backends", "plot"])]
    textures: bool,
    /// Run only the shadow-map comparison: map sizes 512 to 4096 with the filter off and 3x3,
    /// each timed (1920x1080 by default) and its error against exact ray-cast shadows at
    /// 480x270, and the default scene with and without its key light's shadows.  --plot draws
    /// the error against the time.
    #[arg(long, conflicts_with_all = ["meshes", "ablation", "models", "scaling", "textures", "backends"])]
    shadows: bool,
    /// Run only the cut-out cost: rows of lattice screens drawn opaque, opaque beside one small
    /// cut-out, and cut out, at 1 and 4 samples, each timed (1920x1080 by default) with its
    /// agreement with the CPU reference at 480x270.
    #[arg(long, conflicts_with_all = ["meshes", "ablation", "models", "scaling", "textures", "shadows", "backends", "plot"])]
    cutouts: bool,
}

/// Parses `WxH` with both sides positive.
fn parse_size(text: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("expected WxH (such as 1920x1080), got \"{text}\"");
    let (w, h) = text.split_once('x').ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(bad());
    }
    Ok((w, h))
}

impl BenchArgs {
    /// The benchmark's options, the library's defaults where the command line has no say.
    fn options(&self) -> fiatlux_cli::bench::BenchOptions {
        fiatlux_cli::bench::BenchOptions {
            meshes: self.meshes.clone(),
            width: self.width,
            height: self.height,
            lights: self.lights,
            frames: self.frames,
            backends: self.backends.clone(),
            json: self.json.clone(),
            plot: self.plot.clone(),
            sweep: !self.no_sweep,
            sweep_max_level: self.sweep_levels,
            samples: self.samples,
            sweep_samples: self.sweep_samples.clone(),
            scaling: {
                let mut plan = fiatlux_cli::bench::ScalingPlan::default();
                if !self.scaling_triangles.is_empty() {
                    plan.triangles = self.scaling_triangles.clone();
                    plan.triangles.sort_unstable();
                }
                if let Some(t) = self.scaling_objects {
                    plan.objects_triangles = t;
                }
                plan.before = self.scaling_before.clone();
                if !self.scaling_sizes.is_empty() {
                    plan.sizes = self.scaling_sizes.clone();
                    plan.sizes
                        .sort_unstable_by_key(|&(w, h)| w as u64 * h as u64);
                }
                plan
            },
            ..Default::default()
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Bench(args) => {
            let options = args.options();
            if args.cutouts {
                fiatlux_cli::bench::run_cutouts(&options)?;
            } else if args.shadows {
                fiatlux_cli::bench::run_shadows(&options)?;
            } else if args.textures {
                fiatlux_cli::bench::run_textures(&options)?;
            } else if args.scaling {
                fiatlux_cli::bench::run_scaling(&options)?;
            } else if args.models {
                fiatlux_cli::bench::run_models(&options)?;
            } else if args.ablation {
                let records = fiatlux_cli::bench::run_ablation(&options)?;
                let changed: Vec<String> = records
                    .iter()
                    .filter(|r| !r.identical)
                    .map(|r| format!("{}: {} off", r.scene, r.skip))
                    .collect();
                if !changed.is_empty() {
                    anyhow::bail!(
                        "the image changed in {} of {} ablation configurations ({}): a renderer bug",
                        changed.len(),
                        records.len(),
                        changed.join(", ")
                    );
                }
            } else {
                fiatlux_cli::bench::run(&options)?;
            }
            Ok(())
        }
        Command::Render(args) => render::run(args),
    }
}

/// Exit status: 0 on success, 1 for bad input (files, scenes, outputs, render errors), 2 for
/// usage errors (clap's own, from `Cli::parse`).
fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the cause chain joined.
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
