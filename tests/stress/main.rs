//! Stress suite for the issue "Numerical stability and bad input": cases chosen to break the
//! rasterizer, each run on the GPU compute path (validation layer on) and on the CPU reference,
//! compared pixel by pixel.  Every test prints one line `stress: <case>: <figures>`, so
//!
//! ```text
//! cargo test --test stress -- --nocapture 2>&1 | grep stress:
//! ```
//!
//! prints a table.  A disagreement writes want/got/diff images under
//! `target/tmp/differential/stress_<case>/`.
//!
//! One module per concern: [`watertight`]ness, the [`fill_rule`], range ([`clipping`] of far
//! and near vertices, extreme [`sizes`]), [`density`], [`depth`], [`degenerate`] input,
//! [`malformed`] files, [`determinism`] and [`property`] tests on random input.  They are one
//! test binary so that they share one renderer (see [`gpu`]).
//!
//! Pixel-exact geometry uses [`common::Screen`], which places object-space points so that
//! vertices land exactly where a case needs them (on pixel centres, a hair beside them, ...).

#[path = "../common/mod.rs"]
mod common;

mod clipping;
mod degenerate;
mod density;
mod depth;
mod determinism;
mod fill_rule;
mod malformed;
mod property;
mod sizes;
mod watertight;

use common::{two_sided, Both, Bounds};
use fiatlux::abi::NO_TRIANGLE;
use fiatlux::gpu::GpuRenderer;
use fiatlux::scene::{Material, Scene};
use fiatlux::Frame;
use glam::Vec3;
use std::fmt::Display;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};
use std::time::Instant;

/// One renderer for the whole suite.  CI runs with Mesa's shader cache off, so every new
/// renderer recompiles all pipelines (about 2 s on lavapipe); sharing one keeps the suite
/// within its time budget.  The mutex also serialises GPU work, which lavapipe spreads over all
/// cores anyway.  A test that panicked while holding it leaves the renderer usable (a render
/// either finished or returned an error), so a poisoned lock is simply taken over.
fn gpu() -> MutexGuard<'static, GpuRenderer> {
    static GPU: OnceLock<Mutex<GpuRenderer>> = OnceLock::new();
    GPU.get_or_init(|| Mutex::new(common::gpu()))
        .lock()
        .unwrap_or_else(|p| p.into_inner())
}

/// The one line per case that makes up the printed table.
fn say(case: &str, result: impl Display) {
    common::say(&format!("stress: {case}: {result}"));
}

/// [`say`] with the seconds since `started` appended.
fn say_timed(case: &str, started: Instant, result: impl Display) {
    say(
        case,
        format!("{result}; {:.1} s", started.elapsed().as_secs_f64()),
    );
}

/// A case of the suite that prints its line with the seconds it took: its name, when it
/// started, and the suite's renderer, held from the start.
struct TimedCase {
    name: &'static str,
    started: Instant,
    gpu: MutexGuard<'static, GpuRenderer>,
}

impl TimedCase {
    /// Starts the clock, then takes the renderer.
    fn start(name: &'static str) -> TimedCase {
        let started = Instant::now();
        TimedCase {
            name,
            started,
            gpu: gpu(),
        }
    }

    /// The case's line: [`say_timed`] from its start.
    fn say(&self, result: impl Display) {
        say_timed(self.name, self.started, result);
    }
}

/// [`common::check_with`] for a case of this suite: its failure images go to
/// `target/tmp/differential/stress_<case>/`.
fn diff(gpu: &mut GpuRenderer, case: &str, scene: &Scene, w: u32, h: u32, bounds: Bounds) -> Both {
    common::check_with(gpu, &format!("stress_{case}"), scene, w, h, bounds)
}

/// "N px covered, <agreement>; CPU x s GPU y s" for the frames of a case, the seconds with
/// `digits` decimals.
fn covered_and_seconds(r: &Both, digits: usize) -> String {
    format!(
        "{} px covered, {}; CPU {:.digits$} s GPU {:.digits$} s",
        r.got.covered_pixels(),
        r.agreement,
        r.cpu_s,
        r.gpu_s
    )
}

fn flat_material() -> Material {
    two_sided(Material::plastic(Vec3::new(0.7, 0.6, 0.3)))
}

/// Result of rendering a set of triangles split into parts: each part alone and all together.
struct Partition {
    whole: Frame,
    covered: usize,
    part_px: Vec<usize>,
    /// Samples (pixels, with one sample per pixel) covered by more than one part.
    overlap: usize,
    /// Samples covered by the whole but by no part alone.
    missing: usize,
    /// Samples covered by a part alone but not by the whole.
    extra: usize,
}

impl Partition {
    /// Asserts that the parts tile the whole: no overlap, nothing missing, nothing extra.
    fn assert_tiles(&self, case: impl Display) {
        assert_eq!(
            (self.overlap, self.missing, self.extra),
            (0, 0, 0),
            "{case}: parts {:?} whole {}",
            self.part_px,
            self.covered
        );
    }
}

/// Renders `parts` one by one and all together (each render on both backends within `bounds`,
/// which should ask for exact ids) and counts how the parts' coverage masks relate to the
/// whole's.  When the parts only share edges, watertightness means: no overlap, nothing
/// missing, nothing extra.
fn partition(
    gpu: &mut GpuRenderer,
    name: &str,
    scene_of: &dyn Fn(&[[u32; 3]]) -> Scene,
    parts: &[Vec<[u32; 3]>],
    w: u32,
    h: u32,
    bounds: Bounds,
) -> Partition {
    let all: Vec<[u32; 3]> = parts.concat();
    let whole = diff(gpu, &format!("{name}_all"), &scene_of(&all), w, h, bounds).got;
    // One count per sample (per pixel with one sample per pixel).
    let mut count = vec![0u32; whole.triangle.len()];
    let mut part_px = Vec::new();
    for (i, part) in parts.iter().enumerate() {
        let f = diff(
            gpu,
            &format!("{name}_part{i}"),
            &scene_of(part),
            w,
            h,
            bounds,
        )
        .got;
        for (c, &t) in count.iter_mut().zip(&f.triangle) {
            *c += (t != NO_TRIANGLE) as u32;
        }
        part_px.push(f.covered_pixels());
    }
    let mut p = Partition {
        covered: whole.covered_pixels(),
        whole,
        part_px,
        overlap: 0,
        missing: 0,
        extra: 0,
    };
    for (&c, &t) in count.iter().zip(&p.whole.triangle) {
        p.overlap += (c > 1) as usize;
        p.missing += (c == 0 && t != NO_TRIANGLE) as usize;
        p.extra += (c > 0 && t == NO_TRIANGLE) as usize;
    }
    p
}

/// Where the test leaves its temporary files.
fn tmp_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("stress")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}
