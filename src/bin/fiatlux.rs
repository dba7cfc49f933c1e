//! `fiatlux`: render scenes and meshes with the compute rasterizer or the CPU reference.

use anyhow::{Context as _, Result};
use clap::{Parser, Subcommand, ValueEnum};
use fiatlux::scene::{Scene, Shading, Wireframe};
use fiatlux::{Backend, Frame};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Gpu,
    Cpu,
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
    /// Toon (cel) shading with 4 bands.
    Toon,
    /// The polygon edges alone, hidden lines removed (see --wire-width, --wire-color).
    Wireframe,
}

impl ShadingArg {
    /// The surface model, `None` for the wireframe alone.
    fn surface(self) -> Option<Shading> {
        match self {
            ShadingArg::Flat => Some(Shading::Flat),
            ShadingArg::Gouraud => Some(Shading::Gouraud),
            ShadingArg::Phong => Some(Shading::Phong),
            ShadingArg::Toon => Some(Shading::Toon { bands: 4 }),
            ShadingArg::Wireframe => None,
        }
    }
}

/// Parses "R,G,B" with each channel in 0..1.
fn parse_rgb(s: &str) -> std::result::Result<glam::Vec3, String> {
    let c: Vec<f32> = s
        .split(',')
        .map(|v| v.trim().parse::<f32>().map_err(|e| format!("`{v}`: {e}")))
        .collect::<std::result::Result<_, _>>()?;
    match c[..] {
        [r, g, b] if c.iter().all(|v| (0.0..=1.0).contains(v)) => Ok(glam::Vec3::new(r, g, b)),
        _ => Err("expected R,G,B with each channel in 0..1".into()),
    }
}

#[derive(Subcommand)]
enum Command {
    #[cfg(feature = "bench")]
    /// Benchmark run time against error: the compute path, the CPU reference and the device's
    /// own graphics pipeline side by side, then the icosphere sweep against the analytic sphere.
    Bench {
        /// OBJ (or scene) files; without any, the default set: three procedural scenes and the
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
        backends: Vec<fiatlux::bench::BenchBackend>,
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
    },
    /// Render a mesh (OBJ + MTL), or the built-in default scene, to a PNG.
    Render {
        /// OBJ file; without it (and without --scene) the built-in default scene is rendered.
        mesh: Option<PathBuf>,
        /// Scene description file (JSON with // comments; see README).
        #[arg(long, conflicts_with = "mesh")]
        scene: Option<PathBuf>,
        /// Which renderer to use.
        #[arg(long, value_enum, default_value = "gpu")]
        backend: BackendArg,
        /// Image width in pixels.
        #[arg(long, default_value_t = 1280)]
        width: u32,
        /// Image height in pixels.
        #[arg(long, default_value_t = 720)]
        height: u32,
        /// Output PNG.
        #[arg(long, default_value = "fiatlux.png")]
        out: PathBuf,
        /// Shading model for every material (otherwise each material's own, Phong by default);
        /// `wireframe` draws the polygon edges alone.
        #[arg(long, value_enum)]
        shading: Option<ShadingArg>,
        /// Draw the polygon edges, this many pixels wide, over the shaded image (or set the
        /// width of `--shading wireframe`).
        #[arg(long)]
        wire_width: Option<f32>,
        /// Wireframe line colour, as R,G,B in 0..1.
        #[arg(long, value_parser = parse_rgb)]
        wire_color: Option<glam::Vec3>,
        /// Frames to render and time (the median is reported; the GPU compiles its shaders
        /// in a warm-up first, timed on its own).
        #[arg(long, default_value_t = 1)]
        frames: u32,
    },
}

fn load(mesh: &Option<PathBuf>, scene: &Option<PathBuf>, width: u32, height: u32) -> Result<Scene> {
    if let Some(path) = scene {
        let (scene, warnings) = fiatlux::scene::file::load_scene(path)?;
        for w in warnings {
            eprintln!("warning: {w}");
        }
        return Ok(scene);
    }
    match mesh {
        None => Ok(Scene::default_scene()),
        Some(path) => {
            let aspect = width.max(1) as f32 / height.max(1) as f32;
            let (scene, warnings) = Scene::from_obj(path, aspect)?;
            for w in warnings {
                eprintln!("warning: {w}");
            }
            Ok(scene)
        }
    }
}

fn median(v: &[f64]) -> f64 {
    fiatlux::stats::median(v).unwrap_or(f64::NAN)
}

/// Renders `frames` times and prints the median wall time per frame (and of each GPU stage).
fn timed(frames: u32, mut render: impl FnMut() -> fiatlux::Result<Frame>) -> Result<Frame> {
    let mut wall = Vec::new();
    let mut stages = Vec::new();
    let mut last = None;
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        let frame = render()?;
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(s) = &frame.stats.stage_ms {
            stages.push(s.clone());
        }
        last = Some(frame);
    }
    let frame = last.expect("at least one frame");
    let s = &frame.stats;
    let mut gpu = String::new();
    if !stages.is_empty() {
        let m = |f: &dyn Fn(&fiatlux::StageTimes) -> f64| {
            median(&stages.iter().map(f).collect::<Vec<_>>())
        };
        gpu = String::from("; GPU timestamps:");
        for stage in fiatlux::Stage::ALL {
            gpu += &format!(" {stage} {:.2},", m(&|t| t[stage]));
        }
        gpu += &format!(" total {:.2} ms", m(&|t| t.total()));
    }
    eprintln!(
        "counters: culled back-facing {}, frustum {}, degenerate {}; clipped {}; tiles non-empty {}; pixels shaded {}",
        s.culled_backface, s.culled_frustum, s.culled_degenerate, s.clipped, s.tiles_nonempty, s.pixels_shaded
    );
    eprintln!(
        "{} triangles in, {} drawn, {} bin entries; frame {:.1} ms (median of {}, min {:.1}, max {:.1}){gpu}",
        s.triangles_in,
        s.triangles_drawn,
        s.bin_entries,
        median(&wall),
        wall.len(),
        wall.iter().cloned().fold(f64::INFINITY, f64::min),
        wall.iter().cloned().fold(0.0, f64::max),
    );
    Ok(frame)
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        #[cfg(feature = "bench")]
        Command::Bench {
            meshes,
            width,
            height,
            lights,
            frames,
            backends,
            json,
            plot,
            no_sweep,
            sweep_levels,
            ablation,
            models,
        } => {
            let options = fiatlux::bench::BenchOptions {
                meshes,
                width,
                height,
                lights,
                frames,
                backends,
                json,
                plot,
                sweep: !no_sweep,
                sweep_max_level: sweep_levels,
                ..Default::default()
            };
            if models {
                fiatlux::bench::run_models(&options)?;
            } else if ablation {
                let records = fiatlux::bench::run_ablation(&options)?;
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
                fiatlux::bench::run(&options)?;
            }
            Ok(())
        }
        Command::Render {
            mesh,
            scene,
            backend,
            width,
            height,
            out,
            frames,
            shading,
            wire_width,
            wire_color,
        } => {
            let mut scene = load(&mesh, &scene, width, height)?;
            match shading.map(ShadingArg::surface) {
                Some(Some(model)) => {
                    for m in &mut scene.materials {
                        m.shading = model;
                    }
                }
                Some(None) => {
                    let w = scene.wireframe.get_or_insert_with(Default::default);
                    w.alone = true;
                }
                None => {}
            }
            if wire_width.is_some() || wire_color.is_some() {
                let w = scene.wireframe.get_or_insert(Wireframe {
                    alone: false,
                    ..Default::default()
                });
                if let Some(width) = wire_width {
                    w.width = width;
                }
                if let Some(c) = wire_color {
                    w.color = c;
                }
            }
            let frame = match backend {
                BackendArg::Cpu => timed(frames, || {
                    fiatlux::render(&scene, width, height, Backend::Cpu)
                })?,
                BackendArg::Gpu => {
                    let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
                    let d = gpu.device();
                    eprintln!("device: {} ({})", d.name, d.device_type);
                    if frames > 1 {
                        // The default scene's pipelines, then this scene's specialised ones
                        // (and its geometry upload), in a tiny frame.
                        let t = std::time::Instant::now();
                        gpu.warm_up()?;
                        gpu.render(&scene, 64, 48)?;
                        let ms = t.elapsed().as_secs_f64() * 1e3;
                        eprintln!("shader compile and upload (warm-up frames): {ms:.1} ms");
                    }
                    timed(frames, || gpu.render(&scene, width, height))?
                }
            };
            frame
                .color
                .save(&out)
                .with_context(|| format!("writing {}", out.display()))?;
            eprintln!("wrote {}", out.display());
            Ok(())
        }
    }
}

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
