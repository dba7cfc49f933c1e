//! The texture-filter comparison (`fiatlux bench --textures`): each filter's cost and its
//! error against a 16x16 supersampled image of the same scene, on a checkerboard plane
//! receding to the horizon and a textured sphere, and the cost of a textured shade against the
//! same scene untextured.

use super::report::{opt, threads_label};
use super::timing::interleaved_rounds;
use super::{median, progress_bar, BenchOptions};
use fiatlux::gpu::GpuRenderer;
use fiatlux::reference::Reference;
use fiatlux::scene::presets::{checker_floor, textured_sphere};
use fiatlux::scene::{Scene, TextureFilter};
use fiatlux::{Result, Stage};

/// Supersampling of the ground truth, per axis: 16x16 reference samples per pixel.
pub const SUPERSAMPLE: u32 = 16;

/// Size at which the filters' error is measured (the ground truth is 16 times as large per
/// axis, 3840x2176).
pub const TEXTURE_ERROR_SIZE: (u32, u32) = (240, 136);

/// Default size of the timed frames.
pub const TEXTURE_BENCH_SIZE: (u32, u32) = (1920, 1080);

/// One row of [`run_textures`].
#[derive(Clone, Debug)]
pub struct TextureRecord {
    /// "checkerboard floor" or "textured sphere".
    pub scene: String,
    /// The filter, or "untextured" for the same scene without its map.
    pub filter: String,
    /// Median GPU time per frame, the sum of the stage timestamps (ms).
    pub gpu_ms: Option<f64>,
    /// Median shade stage time (ms).
    pub shade_ms: Option<f64>,
    /// Root mean square difference from the supersampled image at [`TEXTURE_ERROR_SIZE`], in
    /// 1/255 steps over every pixel and channel (`None` for the untextured row).
    pub rmse: Option<f64>,
    /// The same as a PSNR in dB.
    pub psnr: Option<f64>,
}

/// The scene rendered by the reference at [`SUPERSAMPLE`] times the size per axis, averaged
/// back to `w` x `h`: RGB in 0..255, row-major.
fn supersampled(scene: &Scene, w: u32, h: u32) -> Result<Vec<[f64; 3]>> {
    let s = SUPERSAMPLE;
    let big = Reference::new(scene, w * s, h * s)?.render();
    let mut out = vec![[0.0; 3]; (w * h) as usize];
    for (x, y, p) in big.color.enumerate_pixels() {
        let o = &mut out[((y / s) * w + x / s) as usize];
        for (sum, &v) in o.iter_mut().zip(&p.0[..3]) {
            *sum += v as f64;
        }
    }
    let n = (s * s) as f64;
    for o in &mut out {
        for c in o.iter_mut() {
            *c /= n;
        }
    }
    Ok(out)
}

/// RMSE (1/255 steps) of `image` against `truth`, over every pixel and channel.
fn rmse(image: &image::RgbaImage, truth: &[[f64; 3]]) -> f64 {
    let mut sum = 0.0;
    for (p, t) in image.pixels().zip(truth) {
        for (&v, want) in p.0[..3].iter().zip(t) {
            sum += (v as f64 - want).powi(2);
        }
    }
    (sum / (3 * truth.len().max(1)) as f64).sqrt()
}

/// Renders [`checker_floor`] and [`textured_sphere`] with each filter and untextured on the
/// compute path, timing frames at `options.width` x `options.height` (default 1920x1080)
/// round by round (one of each configuration per round, after a warm-up), and measures each
/// filter's error at [`TEXTURE_ERROR_SIZE`] against the supersampled reference image.  Prints
/// a table and returns the rows.
pub fn run_textures(options: &BenchOptions) -> Result<Vec<TextureRecord>> {
    let (w, h) = (
        options.width.unwrap_or(TEXTURE_BENCH_SIZE.0),
        options.height.unwrap_or(TEXTURE_BENCH_SIZE.1),
    );
    type Make = fn(TextureFilter, bool) -> Scene;
    let scenes: [(&str, Make); 2] = [
        ("checkerboard floor", checker_floor),
        ("textured sphere", textured_sphere),
    ];
    let mut configs: Vec<(String, String, Scene)> = Vec::new();
    for (name, make) in scenes {
        for f in TextureFilter::ALL {
            configs.push((name.into(), f.name().into(), make(f, true)));
        }
        configs.push((
            name.into(),
            "untextured".into(),
            make(TextureFilter::default(), false),
        ));
    }
    let bar = progress_bar(options.progress, configs.len() as u64 + 2);
    let (ew, eh) = TEXTURE_ERROR_SIZE;
    let mut truth = Vec::new();
    for (name, make) in scenes {
        bar.set_message(format!("{SUPERSAMPLE}x{SUPERSAMPLE} reference: {name}"));
        truth.push(supersampled(&make(TextureFilter::Trilinear, true), ew, eh)?);
        bar.inc(1);
    }
    let mut gpu = GpuRenderer::new()?;
    let device = format!("{} ({})", gpu.device().name, gpu.device().device_type);
    let mut images = Vec::new();
    for (_, _, scene) in &configs {
        images.push(gpu.render(scene, ew, eh)?.color);
        for _ in 0..options.warmup.max(1) {
            gpu.render(scene, w, h)?;
        }
        bar.inc(1);
    }
    let rounds = options.frames.max(1);
    let scenes: Vec<&Scene> = configs.iter().map(|c| &c.2).collect();
    let (totals, shades) =
        interleaved_rounds(&mut gpu, &scenes, (w, h), rounds as usize, Stage::Shade)?;
    bar.finish_and_clear();
    let records: Vec<TextureRecord> = configs
        .iter()
        .enumerate()
        .map(|(k, (scene, filter, _))| {
            let error = (filter != "untextured").then(|| {
                let t = &truth[usize::from(scene != "checkerboard floor")];
                rmse(&images[k], t)
            });
            TextureRecord {
                scene: scene.clone(),
                filter: filter.clone(),
                gpu_ms: median(&totals[k]),
                shade_ms: median(&shades[k]),
                rmse: error,
                psnr: error.map(|e| 20.0 * (255.0 / e).log10()),
            }
        })
        .collect();
    println!(
        "texture filters: device {device}; timed at {w}x{h}; {}{rounds} timed frames each, \
         round by round, after a warm-up (medians); error at {ew}x{eh} against the CPU \
         reference rendered at {SUPERSAMPLE}x{SUPERSAMPLE} samples a pixel (trilinear) and \
         box-filtered, in 1/255 steps over every pixel\n",
        threads_label()
    );
    println!("| scene | filter | GPU ms | shade ms | shade vs untextured | rmse | PSNR dB |");
    println!("|---|---|---:|---:|---:|---:|---:|");
    for r in &records {
        let base = records
            .iter()
            .find(|b| b.scene == r.scene && b.filter == "untextured")
            .and_then(|b| b.shade_ms);
        let ratio = match (r.shade_ms, base) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.2}x", a / b),
            _ => "-".into(),
        };
        println!(
            "| {} | {} | {} | {} | {ratio} | {} | {} |",
            r.scene,
            r.filter,
            opt(r.gpu_ms, 1),
            opt(r.shade_ms, 1),
            r.rmse.map_or("-".into(), |e| format!("{e:.2}")),
            r.psnr.map_or("-".into(), |p| format!("{p:.1}")),
        );
    }
    Ok(records)
}
