//! The sweep: icospheres of increasing subdivision level ([`sweep_scene`]) against the
//! analytic sphere they approximate, silhouette and shading error per level and sample
//! count.

use super::area::{area_error, Disc};
use super::records::{stage_medians, SweepFigures};
use super::timing::{gpu_refuses, ms_since, time_gpu_native, Renderers, Timed};
use super::{median, BenchOptions, Record, Summary};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::scene::presets::{sweep_scene, SWEEP_RADIUS};
use fiatlux::scene::{procedural, Scene, Shading};
use fiatlux::{raster, Frame, Result};
use glam::{DMat4, DVec3, DVec4};
use indicatif::ProgressBar;
use std::time::Instant;

/// The true sphere of the sweep scene, seen through every pixel centre: per pixel the f64
/// colour bytes of the first hit, or `None` where the ray misses it.
pub(crate) fn analytic_sphere(
    scene: &Scene,
    center: DVec3,
    radius: f64,
    w: u32,
    h: u32,
) -> Vec<Option<[u8; 3]>> {
    let cam = &scene.camera;
    let pv = (cam.projection(w as f32 / h as f32) * cam.view()).as_dmat4();
    let inv: DMat4 = pv.inverse();
    let unproject = |x: f64, y: f64, z: f64| {
        let p: DVec4 = inv * DVec4::new(x, y, z, 1.0);
        p.truncate() / p.w
    };
    let material = &scene.materials[scene.objects[0].material];
    let illumination = fiatlux::reference::Illumination::new(scene);
    let mut out = Vec::with_capacity(w as usize * h as usize);
    for py in 0..h {
        for px in 0..w {
            // The pixel centre in NDC (y down, like the rasterizer's sub-pixel grid).
            let x = (px as f64 + 0.5) / w as f64 * 2.0 - 1.0;
            let y = (py as f64 + 0.5) / h as f64 * 2.0 - 1.0;
            let (o, far) = (unproject(x, y, 0.0), unproject(x, y, 1.0));
            let d = (far - o).normalize();
            // |o + t d - c|^2 = r^2, first root in front of the near plane.
            let oc = o - center;
            let b = oc.dot(d);
            let disc = b * b - (oc.length_squared() - radius * radius);
            let hit = (disc >= 0.0)
                .then(|| -b - disc.sqrt())
                .filter(|&t| t >= 0.0);
            out.push(hit.map(|t| {
                let p = o + d * t;
                let n = (p - center) / radius;
                illumination.at(material, p, n).map(raster::to_unorm8)
            }));
        }
    }
    out
}

/// Silhouette and shading error of `frame` against the analytic sphere: `truth` at the pixel
/// centres, `disc` its exact image.  With several samples a pixel counts as covered when half
/// its samples are, and the shading error is taken where all are.
fn sweep_error(level: u32, frame: &Frame, truth: &[Option<[u8; 3]>], disc: &Disc) -> SweepFigures {
    let area = area_error(frame, disc);
    let mut f = SweepFigures {
        level,
        samples: frame.samples,
        area_error_px: area.sum_px,
        boundary_px: area.boundary_px,
        area_error_boundary_mean: area.boundary_mean,
        ..Default::default()
    };
    let (mut sq, mut n) = (0f64, 0u64);
    let per_pixel = frame.samples.max(1) as usize;
    let pixels = truth.iter().zip(frame.color.pixels());
    for ((t, px), ids) in pixels.zip(frame.triangle.chunks(per_pixel)) {
        let hits = ids.iter().filter(|&&t| t != NO_TRIANGLE).count();
        let covered = 2 * hits >= per_pixel;
        f.disc_px += t.is_some() as u64;
        match t {
            Some(c) if hits == per_pixel => {
                for k in 0..3 {
                    let d = c[k].abs_diff(px[k]);
                    f.shading_max_abs = f.shading_max_abs.max(d);
                    sq += (d as f64) * (d as f64);
                }
                n += 3;
            }
            Some(_) if covered => {}
            Some(_) => f.silhouette_px += 1,
            None if covered => f.silhouette_px += 1,
            None => {}
        }
    }
    f.shading_rmse = if n > 0 { (sq / n as f64).sqrt() } else { 0.0 };
    f
}

/// Runs the sweep: every level at each sample count of `options.sweep_samples`; at one
/// sample the compute path with each shading model (flat, Gouraud, Phong, pbr: pbr against its
/// own equation on the analytic sphere) and native (Phong), at more the compute path with
/// Phong.  Native's multi-sampled frames give colour only (no coverage to measure),
/// so it runs at one sample.  Where the compute path refuses a sample count, the CPU
/// reference stands in for it (backend "cpu", its wall time) so that the error is measured,
/// with a note on stderr.
pub(super) fn run_sweep(
    r: &mut Renderers,
    options: &BenchOptions,
    size: (u32, u32),
    bar: &ProgressBar,
) -> Result<Vec<Record>> {
    let (w, h) = size;
    let mut records = Vec::new();
    let mut noted = Vec::new();
    for level in 0..=options.sweep_max_level.min(procedural::MAX_SUBDIVISIONS) {
        bar.set_message(format!("sweep: icosphere level {level} {w}x{h}"));
        let phong = sweep_scene(level, Shading::Phong, options.lights);
        let truth = analytic_sphere(&phong, DVec3::ZERO, SWEEP_RADIUS, w, h);
        // The pbr model has a true image of its own: its equation on the analytic sphere.
        let pbr = sweep_scene(level, Shading::Pbr, options.lights);
        let truth_pbr = analytic_sphere(&pbr, DVec3::ZERO, SWEEP_RADIUS, w, h);
        let disc = Disc::of_sphere(&phong, DVec3::ZERO, SWEEP_RADIUS, w, h);
        for &samples in &options.sweep_samples {
            let models: &[Shading] = if samples == 1 {
                &[
                    Shading::Flat,
                    Shading::Gouraud,
                    Shading::Phong,
                    Shading::Pbr,
                ]
            } else {
                &[Shading::Phong]
            };
            for &shading in models {
                let truth = if shading == Shading::Pbr {
                    &truth_pbr
                } else {
                    &truth
                };
                let mut scene = sweep_scene(level, shading, options.lights);
                scene.antialias.samples = samples;
                // Only the compute path evaluates flat and Gouraud shading.
                let with_native = shading == Shading::Phong && samples == 1;
                let refused = gpu_refuses(r, &scene);
                let (mut native, mut gpu) = (None, None);
                if !with_native {
                    std::mem::swap(&mut native, &mut r.native);
                }
                if refused.is_some() {
                    std::mem::swap(&mut gpu, &mut r.gpu);
                }
                let timed = time_gpu_native(r, &scene, size, options.frames, options.warmup, bar);
                if !with_native {
                    std::mem::swap(&mut native, &mut r.native);
                }
                if refused.is_some() {
                    std::mem::swap(&mut gpu, &mut r.gpu);
                }
                let (gpu_t, native_t) = timed?;
                let cpu_t = match refused {
                    Some(e) => {
                        if !noted.contains(&samples) {
                            noted.push(samples);
                            bar.suspend(|| {
                                eprintln!(
                                    "note: sweep at {samples} samples: the compute path refused ({e}); \
                                     the CPU reference stands in (backend cpu, wall time)"
                                )
                            });
                        }
                        let t = Instant::now();
                        let frame = fiatlux::reference::render(&scene, w, h)?;
                        let ms = ms_since(t);
                        Some(Timed {
                            frame,
                            ms: vec![ms],
                            wall: vec![ms],
                            stages: Vec::new(),
                        })
                    }
                    None => None,
                };
                let base = Record {
                    scene: format!("icosphere-L{level}"),
                    width: w,
                    height: h,
                    samples,
                    shading: shading.name().into(),
                    lights: scene.lights.len() as u32,
                    triangles: scene.triangle_count() as u64,
                    frames: options.frames.max(1),
                    ..Default::default()
                };
                for (backend, t) in [("gpu", &gpu_t), ("native", &native_t), ("cpu", &cpu_t)] {
                    let Some(t) = t else { continue };
                    let Some(s) = Summary::of(&t.ms) else {
                        continue;
                    };
                    records.push(Record {
                        backend: backend.into(),
                        triangles_drawn: (backend != "native")
                            .then_some(t.frame.stats.triangles_drawn),
                        frame_ms: t.ms.clone(),
                        frames: t.ms.len() as u32,
                        ms_median: s.median,
                        ms_min: s.min,
                        ms_max: s.max,
                        wall_ms_median: median(&t.wall).unwrap_or(f64::NAN),
                        stage_ms: stage_medians(&t.stages),
                        sweep: Some(sweep_error(level, &t.frame, truth, &disc)),
                        ..base.clone()
                    });
                }
            }
        }
        bar.inc(1);
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_sphere_covers_its_disc() {
        // The sphere's image is a disc (an ellipse off-axis); its area in pixels must be the
        // solid angle's, within the pixel grid's error.
        let s = sweep_scene(0, Shading::Phong, None);
        let (w, h) = (320, 240);
        let truth = analytic_sphere(&s, DVec3::ZERO, SWEEP_RADIUS, w, h);
        let covered = truth.iter().filter(|t| t.is_some()).count() as f64;
        // Angular radius asin(r / d); on the image plane at unit distance the disc's radius
        // is tan of it (the centre of the sphere is on the optical axis: eye looks at it).
        let d = s.camera.eye.length() as f64;
        let rho = (SWEEP_RADIUS / d).asin().tan();
        let px_per_unit = h as f64 / 2.0 / (s.camera.fov_y as f64 / 2.0).tan();
        let expected = std::f64::consts::PI * (rho * px_per_unit).powi(2);
        assert!(
            (covered - expected).abs() < 0.02 * expected,
            "{covered} px vs {expected}"
        );
        // The centre pixel is lit (the key light is on the camera's side).
        let centre = truth[(h / 2 * w + w / 2) as usize].unwrap();
        assert!(centre.iter().any(|&c| c > 60), "{centre:?}");
    }

    #[test]
    fn sweep_error_counts_silhouette_and_colour() {
        let (w, h) = (4, 1);
        let truth = vec![None, Some([10, 20, 30]), Some([0, 0, 0]), None];
        let mut frame = Frame {
            color: image::RgbaImage::new(w, h),
            samples: 1,
            depth: vec![f32::INFINITY; 4],
            triangle: vec![NO_TRIANGLE, 0, NO_TRIANGLE, 1],
            stats: Default::default(),
        };
        frame.color.put_pixel(1, 0, image::Rgba([13, 20, 26, 255]));
        let disc = Disc {
            cx: 2.0,
            cy: 0.5,
            r: 0.5,
        };
        let f = sweep_error(2, &frame, &truth, &disc);
        assert_eq!(f.level, 2);
        assert_eq!(f.disc_px, 2);
        // Pixel 2: the disc without the mesh; pixel 3: the mesh outside the disc.
        assert_eq!(f.silhouette_px, 2);
        assert_eq!(f.shading_max_abs, 4);
        assert!((f.shading_rmse - ((9.0 + 0.0 + 16.0) / 3.0f64).sqrt()).abs() < 1e-12);
        // The disc of radius 1/2 in pixels 1 and 2 (pi/8 each); pixel 1 and 3 covered.
        let q = std::f64::consts::PI / 8.0;
        assert_eq!((f.samples, f.boundary_px), (1, 2));
        assert!(
            (f.area_error_px - ((1.0 - q) + q + 1.0)).abs() < 1e-4,
            "{f:?}"
        );
    }

    #[test]
    fn the_disc_is_the_analytic_sphere_s_image() {
        // Every pixel centre well inside the exact disc is a hit of the ray cast, every one
        // well outside a miss.
        let s = sweep_scene(0, Shading::Phong, None);
        let (w, h) = (320, 240);
        let truth = analytic_sphere(&s, DVec3::ZERO, SWEEP_RADIUS, w, h);
        let disc = Disc::of_sphere(&s, DVec3::ZERO, SWEEP_RADIUS, w, h);
        for (i, t) in truth.iter().enumerate() {
            let (x, y) = ((i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5);
            let d = ((x - disc.cx).powi(2) + (y - disc.cy).powi(2)).sqrt() - disc.r;
            // 1e-3 px: the camera's matrices are f32.
            if d.abs() > 1e-3 {
                assert_eq!(t.is_some(), d < 0.0, "pixel {i}: {d} px from the edge");
            }
        }
    }
}
