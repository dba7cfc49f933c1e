//! The shadow-map comparison (`fiatlux bench --shadows`): each configuration (map sizes 512 to
//! 4096, the filter off and 3x3) timed on the GPU and its error against exact ray-cast shadows
//! ([`super::shadow_error`]), and what shadows cost a frame of the default scene.
//!
//! The error is the method's, measured with the reference's own shadow maps (the GPU's agree
//! with them within the differential bound): over the pixels the light reaches, the pixels a
//! map shadows where the exact ray does not or the reverse, and the RMSE of the shadow factor.
//! The scene is the default scene with its key light made a spot light aimed at the scene's
//! centre, so that one map covers it (a point light's cube at 4096 texels would not fit one
//! binding); the cost row is the default scene as it is, its key light's cube at 2048 texels.

use super::plot::{draw_png, legend, plot_font};
use super::report::{io_error, opt, threads_label};
use super::shadow_error::shadow_error;
use super::{median, progress_bar, BenchOptions};
use fiatlux::gpu::GpuRenderer;
use fiatlux::reference::Reference;
use fiatlux::scene::{Light, Scene};
use fiatlux::{Outputs, Result};
use glam::Vec3;
use std::path::Path;
use std::time::Instant;

/// Map sizes compared.
pub const SHADOW_MAP_SIZES: [u32; 4] = [512, 1024, 2048, 4096];

/// Filter kernels compared: off, 3x3.
pub const SHADOW_PCF: [u32; 2] = [1, 3];

/// Size at which the error against exact shadows is measured.
pub const SHADOW_ERROR_SIZE: (u32, u32) = (480, 270);

/// Default size of the timed frames.
pub const SHADOW_BENCH_SIZE: (u32, u32) = (1920, 1080);

/// One row of [`run_shadows`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct ShadowRecord {
    /// "spot key light" or "default scene".
    pub scene: String,
    /// Map side in texels; 0 for the row without shadows.
    pub map_size: u32,
    /// Filter kernel side (1: off).
    pub pcf: u32,
    /// Median GPU time of a frame whose maps are reused (sum of the stage timestamps, ms).
    pub frame_ms: Option<f64>,
    /// Wall time of the first frame, which renders the maps (ms).
    pub first_frame_ms: f64,
    /// Pixels compared with exact shadows.
    pub pixels: u64,
    /// Of them, misclassified (shadowed by one method, lit by the other).
    pub misclassified: u64,
    /// RMSE of the shadow factor against the exact 0 or 1.
    pub rmse: f64,
}

/// The default scene with its key light (light 0) a spot light at the same place, aimed at
/// the scene's centre with a cone that holds it, casting shadows.
pub fn spot_key_scene() -> Scene {
    let mut s = Scene::default_scene();
    if let Light::Point {
        position,
        intensity,
        attenuation,
        ..
    } = s.lights[0]
    {
        let target = Vec3::new(0.0, 0.0, 0.0);
        s.lights[0] = Light::spot(
            position,
            target - position,
            0.75,
            1.0,
            intensity,
            attenuation,
        );
    }
    s.shadows.set_all(s.lights.len(), false);
    s.shadows.set(0, true);
    s
}

/// Times `scene` at `w` x `h`: the first frame's wall time (maps rendered) and the median GPU
/// time of `frames` frames after it (maps reused).
fn time(
    gpu: &mut GpuRenderer,
    scene: &Scene,
    (w, h): (u32, u32),
    frames: u32,
) -> Result<(f64, Option<f64>)> {
    let t = Instant::now();
    let mut frame = gpu.render_with(scene, w, h, Outputs::COLOR)?;
    let first = t.elapsed().as_secs_f64() * 1e3;
    let mut ms = Vec::new();
    for _ in 0..frames.max(1) {
        gpu.render_into(scene, w, h, Outputs::COLOR, &mut frame)?;
        if let Some(st) = &frame.stats.stage_ms {
            ms.push(st.total());
        }
    }
    Ok((first, median(&ms)))
}

/// Runs the comparison, prints its tables and returns the rows; `options.plot` draws the RMSE
/// against the frame time.
pub fn run_shadows(options: &BenchOptions) -> Result<Vec<ShadowRecord>> {
    let size = (
        options.width.unwrap_or(SHADOW_BENCH_SIZE.0),
        options.height.unwrap_or(SHADOW_BENCH_SIZE.1),
    );
    let frames = options.frames.max(1);
    let configs: Vec<(u32, u32)> = SHADOW_MAP_SIZES
        .iter()
        .flat_map(|&m| SHADOW_PCF.iter().map(move |&k| (m, k)))
        .collect();
    let bar = progress_bar(options.progress, configs.len() as u64 + 2);
    let mut gpu = GpuRenderer::new()?;
    let device = format!("{} ({})", gpu.device().name, gpu.device().device_type);
    gpu.warm_up()?;
    let (ew, eh) = SHADOW_ERROR_SIZE;
    let mut records = Vec::new();
    for &(map_size, pcf) in &configs {
        bar.set_message(format!("spot key light, {map_size} texels, pcf {pcf}"));
        let mut s = spot_key_scene();
        s.shadows.map_size = map_size;
        s.shadows.pcf = pcf;
        let (first, frame_ms) = time(&mut gpu, &s, size, frames)?;
        let r = Reference::new(&s, ew, eh)?;
        let e = shadow_error(&r, &r.render(), 0);
        records.push(ShadowRecord {
            scene: "spot key light".into(),
            map_size,
            pcf,
            frame_ms,
            first_frame_ms: first,
            pixels: e.pixels,
            misclassified: e.misclassified,
            rmse: e.rmse,
        });
        bar.inc(1);
    }
    // The cost: the default scene without shadows and with its key light's 2048-texel cube,
    // interleaved frame by frame.
    bar.set_message("default scene, shadows on and off");
    let plain = {
        let mut s = Scene::default_scene();
        s.shadows.set_all(s.lights.len(), false);
        s
    };
    let mut shadowed = Scene::default_scene();
    shadowed.shadows.map_size = 2048;
    let mut on = Vec::new();
    let mut off = Vec::new();
    let (first, _) = time(&mut gpu, &shadowed, size, 1)?;
    time(&mut gpu, &plain, size, 1)?;
    let mut frame = gpu.render_with(&plain, size.0, size.1, Outputs::COLOR)?;
    for _ in 0..frames.max(3) {
        for (scene, out) in [(&plain, &mut off), (&shadowed, &mut on)] {
            gpu.render_into(scene, size.0, size.1, Outputs::COLOR, &mut frame)?;
            if let Some(st) = &frame.stats.stage_ms {
                out.push(st.total());
            }
        }
    }
    bar.finish_and_clear();
    for (map_size, ms) in [(0, median(&off)), (2048, median(&on))] {
        records.push(ShadowRecord {
            scene: "default scene".into(),
            map_size,
            pcf: shadowed.shadows.pcf,
            frame_ms: ms,
            first_frame_ms: if map_size > 0 { first } else { 0.0 },
            pixels: 0,
            misclassified: 0,
            rmse: 0.0,
        });
    }
    let (w, h) = size;
    println!(
        "shadow maps: device {device}; timed at {w}x{h}; {}{frames} frames each after the \
         first (medians of the GPU timestamps, maps reused); error at {ew}x{eh} against exact \
         ray-cast shadows (the reference's BVH), over the pixels the light reaches\n",
        threads_label()
    );
    println!("| map | PCF | frame ms | first frame ms (maps rendered) | misclassified px | of px | RMSE |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for r in records.iter().filter(|r| r.pixels > 0) {
        println!(
            "| {} | {} | {} | {:.0} | {} | {} | {:.4} |",
            r.map_size,
            r.pcf,
            opt(r.frame_ms, 1),
            r.first_frame_ms,
            r.misclassified,
            r.pixels,
            r.rmse
        );
    }
    let ratio = match (median(&on), median(&off)) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2}x", a / b),
        _ => "-".into(),
    };
    println!(
        "\ndefault scene at {w}x{h}: {} ms without shadows, {} ms with its key light's \
         2048-texel cube map (maps reused; {:.0} ms for the frame that renders them): {ratio}",
        opt(median(&off), 1),
        opt(median(&on), 1),
        first
    );
    if let Some(path) = &options.plot {
        plot_shadows(&records, path)?;
    }
    Ok(records)
}

/// Draws each configuration's RMSE against its frame time, one series per filter.
pub fn plot_shadows(records: &[ShadowRecord], path: &Path) -> Result<()> {
    use plotters::prelude::*;
    let text = plot_font();
    let err = |e: String| io_error(path, format!("drawing the plot: {e}"));
    let points = |pcf: u32| -> Vec<(f64, f64, u32)> {
        records
            .iter()
            .filter(|r| r.pixels > 0 && r.pcf == pcf)
            .filter_map(|r| r.frame_ms.map(|t| (t, r.rmse, r.map_size)))
            .collect()
    };
    let all: Vec<(f64, f64, u32)> = SHADOW_PCF.iter().flat_map(|&k| points(k)).collect();
    if all.is_empty() {
        return Err(io_error(
            path,
            "no shadow configurations with times to plot",
        ));
    }
    let (x_lo, x_hi) = all
        .iter()
        .fold((f64::INFINITY, 0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let y_hi = all.iter().fold(0f64, |b, p| b.max(p.1));
    draw_png(path, (900, 560), |root| {
        let mut b = ChartBuilder::on(root);
        b.margin(14)
            .x_label_area_size(if text { 44 } else { 8 })
            .y_label_area_size(if text { 70 } else { 8 });
        if text {
            b.caption(
                "shadow maps: RMSE of the shadow factor against frame time",
                ("sans-serif", 17),
            );
        }
        let mut chart = b
            .build_cartesian_2d(x_lo * 0.9..x_hi * 1.1, 0.0..y_hi * 1.2)
            .map_err(|e| err(e.to_string()))?;
        if text {
            chart
                .configure_mesh()
                .x_desc("frame time (ms, GPU timestamps, maps reused)")
                .y_desc("RMSE against exact shadows")
                .draw()
                .map_err(|e| err(e.to_string()))?;
        }
        for (pcf, colour) in [(1, RGBColor(200, 60, 40)), (3, RGBColor(40, 110, 200))] {
            let pts = points(pcf);
            let label = if pcf == 1 {
                "PCF off".to_string()
            } else {
                format!("PCF {pcf}x{pcf}")
            };
            chart
                .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), colour))
                .map_err(|e| err(e.to_string()))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
            chart
                .draw_series(
                    pts.iter()
                        .map(|p| Circle::new((p.0, p.1), 4, colour.filled())),
                )
                .map_err(|e| err(e.to_string()))?;
            if text {
                chart
                    .draw_series(
                        pts.iter()
                            .map(|p| Text::new(format!("{}", p.2), (p.0, p.1), ("sans-serif", 13))),
                    )
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        if text {
            legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)?;
        }
        Ok(())
    })
}
