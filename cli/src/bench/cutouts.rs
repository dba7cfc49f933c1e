//! The cut-out cost (`fiatlux bench --cutouts`): rows of lattice screens
//! ([`lattice_rows`]) drawn opaque (no alpha test in the scene), opaque beside one small
//! cut-out (fill's alpha-tested variant, the big screens not tested) and cut out, at 1 and 4
//! samples per pixel: each configuration's GPU time and fill time, and its agreement with the
//! CPU reference.

use super::report::{opt, threads_label};
use super::timing::interleaved_rounds;
use super::{median, progress_bar, BenchOptions};
use fiatlux::gpu::GpuRenderer;
use fiatlux::reference::Reference;
use fiatlux::scene::presets::{lattice_rows, Screens};
use fiatlux::scene::Scene;
use fiatlux::{Result, Stage};

/// Rows of screens, one behind another.
pub const CUTOUT_ROWS: u32 = 6;

/// Size at which each configuration is compared with the reference.
pub const CUTOUT_ERROR_SIZE: (u32, u32) = (480, 270);

/// Default size of the timed frames.
pub const CUTOUT_BENCH_SIZE: (u32, u32) = (1920, 1080);

/// One row of [`run_cutouts`].
#[derive(Clone, Debug)]
pub struct CutoutRecord {
    /// "opaque", "one small cut-out" or "cut-out".
    pub screens: String,
    /// Samples per pixel.
    pub samples: u32,
    /// Median GPU time per frame, the sum of the stage timestamps (ms).
    pub gpu_ms: Option<f64>,
    /// Median fill time (ms).
    pub fill_ms: Option<f64>,
    /// The GPU frame against the reference's at [`CUTOUT_ERROR_SIZE`].
    pub agreement: fiatlux::compare::Agreement,
}

/// Times every configuration round by round (one frame of each per round, after warm-ups) at
/// `options.width` x `options.height` (default [`CUTOUT_BENCH_SIZE`]) and compares each with
/// the reference at [`CUTOUT_ERROR_SIZE`].  Prints a table and returns the rows.
pub fn run_cutouts(options: &BenchOptions) -> Result<Vec<CutoutRecord>> {
    let (w, h) = (
        options.width.unwrap_or(CUTOUT_BENCH_SIZE.0),
        options.height.unwrap_or(CUTOUT_BENCH_SIZE.1),
    );
    let mut configs: Vec<(&str, u32, Scene)> = Vec::new();
    for samples in [1, 4] {
        for (name, screens) in [
            ("opaque", Screens::Opaque),
            ("one small cut-out", Screens::OneSmall),
            ("cut-out", Screens::Cutout),
        ] {
            let mut s = lattice_rows(CUTOUT_ROWS, screens);
            s.antialias.samples = samples;
            configs.push((name, samples, s));
        }
    }
    let bar = progress_bar(options.progress, configs.len() as u64 * 2);
    let mut gpu = GpuRenderer::new()?;
    let device = format!("{} ({})", gpu.device().name, gpu.device().device_type);
    let (ew, eh) = CUTOUT_ERROR_SIZE;
    let mut agreements = Vec::new();
    for (name, samples, scene) in &configs {
        bar.set_message(format!("reference: {name}, {samples} samples"));
        let reference = Reference::new(scene, ew, eh)?;
        let want = reference.render();
        let got = gpu.render(scene, ew, eh)?;
        agreements.push(fiatlux::compare::compare(&reference, &want, &got)?);
        bar.inc(1);
        for _ in 0..options.warmup.max(1) {
            gpu.render(scene, w, h)?;
        }
        bar.inc(1);
    }
    let rounds = options.frames.max(1);
    let scenes: Vec<&Scene> = configs.iter().map(|c| &c.2).collect();
    let (totals, fills) =
        interleaved_rounds(&mut gpu, &scenes, (w, h), rounds as usize, Stage::Fill)?;
    bar.finish_and_clear();
    let records: Vec<CutoutRecord> = configs
        .iter()
        .zip(agreements)
        .enumerate()
        .map(|(k, ((name, samples, _), agreement))| CutoutRecord {
            screens: name.to_string(),
            samples: *samples,
            gpu_ms: median(&totals[k]),
            fill_ms: median(&fills[k]),
            agreement,
        })
        .collect();
    println!(
        "cut-outs: device {device}; {CUTOUT_ROWS} rows of lattice screens (60% holes) with a \
         shadow-casting light; timed at {w}x{h}; {}{rounds} timed frames each, round by round, \
         after a warm-up (medians); agreement with the CPU reference at {ew}x{eh}\n",
        threads_label()
    );
    println!(
        "| screens | samples | GPU ms | fill ms | fill vs opaque | agreement with the reference |"
    );
    println!("|---|---:|---:|---:|---:|---|");
    for r in &records {
        let base = records
            .iter()
            .find(|b| b.samples == r.samples && b.screens == "opaque")
            .and_then(|b| b.fill_ms);
        let ratio = match (r.fill_ms, base) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.2}x", a / b),
            _ => "-".into(),
        };
        println!(
            "| {} | {} | {} | {} | {ratio} | {} |",
            r.screens,
            r.samples,
            opt(r.gpu_ms, 1),
            opt(r.fill_ms, 1),
            r.agreement
        );
    }
    Ok(records)
}
