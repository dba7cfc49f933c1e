//! A soak test: one renderer draws 1,000 frames, alternating scenes of very different sizes,
//! shadows on and off, and 1 and 4 samples per pixel, and nothing it holds may grow once it
//! has seen every kind of frame.
//!
//! A cycle is the eight combinations of {20 triangles at 200x120, 20,000 at 96x64} x
//! {shadows off, on} x {1, 4 samples}, each scene's four frames in a row, its point light
//! casting shadows in two of them.  After the first cycle (which sizes every buffer for the
//! largest frame of each kind):
//! * the renderer creates no device buffer
//!   ([`fiatlux::gpu::GpuRenderer::device_allocations`]) but the geometry upload's staging
//!   buffer, freed once the copy is done, when the scene changes: at most
//!   [`UPLOADS_PER_CYCLE`] a cycle; every frame fits in the buffers it holds;
//! * no frame holds more device memory ([`fiatlux::FrameStats::device_bytes`]) than the
//!   largest of the first cycle;
//! * the host heap of this process, counted exactly by a counting global allocator, is at
//!   the end of every cycle within [`HOST_SLACK`] of its size at the end of the first, and
//!   never peaks more than [`HOST_SLACK`] above the first cycle's peak (on lavapipe it is
//!   the same to the byte from the first cycle on).
//!
//! The resident set (VmRSS, which on lavapipe includes the device's memory and the driver's
//! own allocations, outside the Rust heap) is reported and held to [`RSS_SLACK`] after the
//! second cycle, by which time the driver has compiled every pipeline variant the cycle uses.

use fiatlux::scene::presets::{scaling_torus, sweep_scene};
use fiatlux::scene::{Scene, Shading};
use fiatlux::Outputs;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

mod common;

/// The system allocator, counting the bytes live and the most live since the last reset.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed to the system allocator unchanged; the counters only observe.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
            PEAK.fetch_max(live, Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Relaxed);
            let live = LIVE.fetch_add(new_size, Relaxed) + new_size;
            PEAK.fetch_max(live, Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

const FRAMES: usize = 1000;

/// How much the Rust heap may differ from the first cycle's (end and peak): room for a
/// collection's capacity rounding, not for anything that grows with the number of frames (a
/// leak of 17 bytes a frame exceeds it by the end).
const HOST_SLACK: usize = 16 << 10;

/// Device buffers a cycle may create after the first: the geometry upload's staging buffer,
/// once at each change of scene (small to big, big to small).
const UPLOADS_PER_CYCLE: u64 = 2;

/// How much the resident set may grow from the end of the second cycle to the end.
const RSS_SLACK: u64 = 32 << 20;

/// One frame of the cycle: the scene and its resolution.
struct Config {
    name: String,
    scene: Scene,
    width: u32,
    height: u32,
}

/// The cycle's eight frames.  The four of each scene share its meshes (clones of one scene),
/// as an application's frames of one scene do: the renderer uploads geometry only when the
/// scene changes.
fn cycle() -> Vec<Config> {
    let small = sweep_scene(0, Shading::Phong, None);
    let big = scaling_torus(20_000, 1.5);
    let mut out = Vec::new();
    for (base, (width, height)) in [(&small, (200, 120)), (&big, (96, 64))] {
        for shadows in [false, true] {
            for samples in [1, 4] {
                let mut scene = base.clone();
                scene.shadows.set(0, shadows);
                scene.shadows.map_size = 128;
                scene.antialias.samples = samples;
                out.push(Config {
                    name: format!(
                        "{} triangles at {width}x{height}, shadows {}, {samples} samples",
                        scene.triangle_count(),
                        if shadows { "on" } else { "off" }
                    ),
                    scene,
                    width,
                    height,
                });
            }
        }
    }
    out
}

/// The resident set of this process in bytes (VmRSS of /proc/self/status).
fn rss() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kib: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status");
    kib << 10
}

/// What one cycle used: the renderer's device buffers created and bytes held at the end, the
/// most device bytes of any frame, the heap at the end and at its peak, the resident set.
#[derive(Clone, Copy, Debug)]
struct Usage {
    allocations: u64,
    device_max: u64,
    live: usize,
    peak: usize,
    rss: u64,
}

#[test]
fn a_thousand_frames_allocate_nothing_after_the_first_cycle() {
    let configs = cycle();
    let mut gpu = common::gpu();
    let start = std::time::Instant::now();
    // Room for every cycle's figures from the start: this Vec must not grow the heap itself.
    let mut cycles: Vec<Usage> = Vec::with_capacity(FRAMES.div_ceil(configs.len()));
    let mut frames = 0;
    while frames < FRAMES {
        PEAK.store(LIVE.load(Relaxed), Relaxed);
        let mut device_max = 0;
        for c in &configs {
            if frames == FRAMES {
                break;
            }
            let frame = gpu
                .render_with(&c.scene, c.width, c.height, Outputs::ALL)
                .unwrap_or_else(|e| panic!("frame {frames} ({}): {e}", c.name));
            device_max = device_max.max(frame.stats.device_bytes);
            if let Some(first) = cycles.first() {
                assert!(
                    frame.stats.device_bytes <= first.device_max,
                    "frame {frames} ({}) holds {} device bytes, more than the first cycle's \
                     largest frame ({})",
                    c.name,
                    frame.stats.device_bytes,
                    first.device_max
                );
            }
            frames += 1;
        }
        let u = Usage {
            allocations: gpu.device_allocations(),
            device_max,
            live: LIVE.load(Relaxed),
            peak: PEAK.load(Relaxed),
            rss: rss(),
        };
        if let Some(first) = cycles.first() {
            let n = cycles.len() + 1;
            let before = cycles[cycles.len() - 1].allocations;
            assert!(
                u.allocations <= before + UPLOADS_PER_CYCLE,
                "cycle {n} (to frame {frames}) created {} device buffers, more than its \
                 {UPLOADS_PER_CYCLE} geometry uploads' staging buffers",
                u.allocations - before
            );
            assert!(
                u.live.abs_diff(first.live) <= HOST_SLACK && u.peak <= first.peak + HOST_SLACK,
                "cycle {n} (to frame {frames}): the heap holds {} bytes at its end (first cycle \
                 {}) and peaked at {} (first cycle {}), beyond {HOST_SLACK} bytes of slack",
                u.live,
                first.live,
                u.peak,
                first.peak
            );
        }
        cycles.push(u);
    }
    let (first, last) = (cycles[0], cycles[cycles.len() - 1]);
    let settled = cycles.get(1).copied().unwrap_or(first);
    common::say(&format!(
        "soak: {frames} frames in {} cycles of {} in {:.1} s; device buffers {} in the first \
         cycle, {} at the end; device bytes at most {}; heap {} bytes after the first cycle, {} at the \
         end (peaks {} and {}); resident set {} MiB after the first cycle, {} MiB after the \
         second, {} MiB at the end",
        cycles.len(),
        configs.len(),
        start.elapsed().as_secs_f64(),
        first.allocations,
        last.allocations,
        first.device_max,
        first.live,
        last.live,
        first.peak,
        last.peak,
        first.rss >> 20,
        settled.rss >> 20,
        last.rss >> 20
    ));
    assert!(
        last.rss <= settled.rss + RSS_SLACK,
        "the resident set grew from {} MiB (end of the second cycle) to {} MiB",
        settled.rss >> 20,
        last.rss >> 20
    );
}
