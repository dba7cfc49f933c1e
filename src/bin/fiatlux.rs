//! `fiatlux`: render scenes and meshes with the compute rasterizer or the CPU reference.

use anyhow::{Context as _, Result};
use clap::{Parser, Subcommand, ValueEnum};
use fiatlux::scene::Scene;
use fiatlux::{Backend, Frame};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "fiatlux", version, about = "A triangle rasterizer in Vulkan compute shaders")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Gpu,
    Cpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render a mesh (OBJ + MTL), or the built-in default scene, to a PNG.
    Render {
        /// OBJ file; without it the built-in default scene is rendered.
        mesh: Option<PathBuf>,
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
    },
}

fn load(mesh: &Option<PathBuf>, width: u32, height: u32) -> Result<Scene> {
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

fn report(frame: &Frame, ms: f64) {
    let s = &frame.stats;
    eprintln!(
        "{} triangles in, {} drawn, {:.1} ms{}",
        s.triangles_in,
        s.triangles_drawn,
        ms,
        s.stage_ms
            .as_ref()
            .map(|t| format!(
                " (GPU: vertex {:.2}, setup {:.2}, binning {:.2}, fill {:.2}, shade {:.2} ms)",
                t.vertex, t.setup, t.binning, t.fill, t.shade
            ))
            .unwrap_or_default()
    );
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render {
            mesh,
            backend,
            width,
            height,
            out,
        } => {
            let scene = load(&mesh, width, height)?;
            let t = Instant::now();
            let frame = match backend {
                BackendArg::Cpu => fiatlux::render(&scene, width, height, Backend::Cpu)?,
                BackendArg::Gpu => {
                    let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
                    gpu.render(&scene, width, height)?
                }
            };
            report(&frame, t.elapsed().as_secs_f64() * 1e3);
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
