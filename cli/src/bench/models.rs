//! The shading-model comparison (`fiatlux bench --models`): each shading model's cost and
//! error on one real mesh.

use super::ablation::{ABLATION_MESH, ABLATION_SIZE};
use super::records::ErrorFigures;
use super::report::{opt, threads_label};
use super::scenes::{default_set, load, SceneSpec};
use super::timing::ms_since;
use super::{median, progress_bar, BenchOptions};
use fiatlux::compare;
use fiatlux::gpu::GpuRenderer;
use fiatlux::reference::Reference;
use fiatlux::scene::{Scene, Shading};
use fiatlux::{Error, Frame, Result};
use std::time::Instant;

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
        s.wireframe = wire.map(|alone| fiatlux::scene::Wireframe {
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
