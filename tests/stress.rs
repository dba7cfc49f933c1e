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
//! Pixel-exact geometry uses [`Screen`]: a camera for which object-space points are placed by
//! searching the f32 value whose *unrounded* sub-pixel coordinate (contract steps 1 and 4,
//! replicated here) is nearest to the wanted pixel position, so vertices land where a case
//! needs them (on pixel centres, a hair beside them, ...) and we can say exactly where.

mod common;

use common::{lit, two_sided};
use fiatlux::abi::{MAX_VIEWPORT, NO_TRIANGLE, TILE_SIZE};
use fiatlux::compare::{self, Agreement};
use fiatlux::gpu::GpuRenderer;
use fiatlux::raster::object_clip_matrix;
use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Camera, Light, Material, Mesh, Scene};
use fiatlux::Frame;
use glam::{Mat4, Vec3};
use std::f64::consts::TAU;
use std::fmt::Display;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, OnceLock};
use std::time::Instant;

// ------------------------------------------------------------------------------------------
// Helpers
// ------------------------------------------------------------------------------------------

/// One renderer for the whole file.  CI runs with Mesa's shader cache off, so every new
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

/// The one line per case that makes up the printed table.  Written with one call, and after
/// a line break, so that the test harness's `test name ... ok` (stdout, from other threads)
/// cannot land inside it.
fn say(case: &str, result: impl Display) {
    use std::io::Write as _;
    let line = format!("\nstress: {case}: {result}\n");
    let _ = std::io::stderr().write_all(line.as_bytes());
}

/// splitmix64: a tiny seeded generator, so every random case is reproducible from its seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A GPU render compared with the reference.
struct Both {
    want: Frame,
    got: Frame,
    a: Agreement,
    cpu_s: f64,
    gpu_s: f64,
}

/// Renders with both backends and compares them with the project's bounds (identical coverage,
/// visibility up to reported depth ties, colour within 1/255).  With `exact`, the triangle-id
/// buffers must also be identical, bit for bit (cases built so that no depth tie can occur).
/// On failure writes want/got/diff images and panics with the figures.
fn diff(gpu: &mut GpuRenderer, name: &str, scene: &Scene, w: u32, h: u32, exact: bool) -> Both {
    diff_with(gpu, name, scene, w, h, exact, 1)
}

/// [`diff`] with a colour bound of `max_colour` steps of 1/255 (255: coverage and visibility
/// only, for cases whose colour is checked by another test).
fn diff_with(
    gpu: &mut GpuRenderer,
    name: &str,
    scene: &Scene,
    w: u32,
    h: u32,
    exact: bool,
    max_colour: u8,
) -> Both {
    let t = Instant::now();
    let reference = Reference::new(scene, w, h)
        .unwrap_or_else(|e| panic!("{name}: the reference refused the scene: {e}"));
    let want = reference.render();
    let cpu_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let got = gpu
        .render(scene, w, h)
        .unwrap_or_else(|e| panic!("{name} {w}x{h}: GPU render failed: {e}"));
    let gpu_s = t.elapsed().as_secs_f64();
    let a = compare::compare(&reference, &want, &got).expect("compare");
    let id_diff = id_mismatches(&want, &got);
    // Both follow one contract, so they must also draw the same number of fan triangles.
    let drawn = (want.stats.triangles_drawn, got.stats.triangles_drawn);
    if !a.within(max_colour) || (exact && id_diff > 0) || drawn.0 != drawn.1 {
        let dir = common::output_dir(&format!("stress_{name}"));
        compare::write_images(&dir, &reference, &want, &got).expect("write failure images");
        panic!(
            "{name} {w}x{h}: GPU and reference disagree: {a}; {} px differ by more than 1/255; \
             {id_diff} px with another triangle id; drawn CPU {} GPU {}; images in {}",
            colour_over(&want, &got, 1),
            drawn.0,
            drawn.1,
            dir.display()
        );
    }
    Both {
        want,
        got,
        a,
        cpu_s,
        gpu_s,
    }
}

/// Pixels where some channel differs by more than `steps` / 255.
fn colour_over(a: &Frame, b: &Frame, steps: u8) -> usize {
    a.color
        .as_raw()
        .chunks(4)
        .zip(b.color.as_raw().chunks(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > steps))
        .count()
}

fn id_mismatches(a: &Frame, b: &Frame) -> usize {
    a.triangle
        .iter()
        .zip(&b.triangle)
        .filter(|(x, y)| x != y)
        .count()
}

fn covered(f: &Frame) -> usize {
    f.triangle.iter().filter(|&&t| t != NO_TRIANGLE).count()
}

/// Everything that identifies a frame's output, for byte-identity checks.
fn fingerprint(f: &Frame) -> (Vec<u8>, Vec<u32>, Vec<u32>) {
    (
        f.color.as_raw().clone(),
        f.triangle.clone(),
        f.depth.iter().map(|d| d.to_bits()).collect(),
    )
}

/// Uncovered pixels that the background cannot reach from the image border (4-connected):
/// returns (pixels in enclosed regions of at most `small` pixels, i.e. holes, and the number of
/// larger enclosed regions, which are real gaps in the shape such as a torus's hole).
fn enclosed_gaps(ids: &[u32], w: u32, h: u32, small: usize) -> (usize, usize) {
    let (w, h) = (w as usize, h as usize);
    let mut seen = vec![false; w * h];
    let (mut hole_px, mut regions) = (0, 0);
    for start in 0..w * h {
        if seen[start] || ids[start] != NO_TRIANGLE {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let (mut size, mut border) = (0, false);
        while let Some(i) = stack.pop() {
            size += 1;
            let (x, y) = (i % w, i / w);
            border |= x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let mut push = |j: usize| {
                if !seen[j] && ids[j] == NO_TRIANGLE {
                    seen[j] = true;
                    stack.push(j);
                }
            };
            if x > 0 {
                push(i - 1);
            }
            if x + 1 < w {
                push(i + 1);
            }
            if y > 0 {
                push(i - w);
            }
            if y + 1 < h {
                push(i + w);
            }
        }
        if !border {
            if size <= small {
                hole_px += size;
            } else {
                regions += 1;
            }
        }
    }
    (hole_px, regions)
}

/// Ordered integer key of an f32 (negative values below positive ones), for bisection over
/// every representable value.
fn key(f: f32) -> i64 {
    let b = f.to_bits();
    if b >> 31 == 0 {
        b as i64
    } else {
        -((b & 0x7fff_ffff) as i64)
    }
}

fn unkey(k: i64) -> f32 {
    if k >= 0 {
        f32::from_bits(k as u32)
    } else {
        f32::from_bits((-k) as u32 | 0x8000_0000)
    }
}

/// The f32 in [-1e7, 1e7] whose image under the monotonic `g` is nearest to `target`.
fn nearest(target: f64, g: impl Fn(f32) -> f64) -> f32 {
    let up = g(1.0) > g(-1.0);
    let reached = |k: i64| {
        let v = g(unkey(k));
        if up {
            v >= target
        } else {
            v <= target
        }
    };
    let (mut lo, mut hi) = (key(-1e7), key(1e7));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if reached(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let err = |k: i64| (g(unkey(k)) - target).abs();
    unkey(if err(lo - 1) < err(lo) { lo - 1 } else { lo })
}

/// A camera and viewport for which object positions map to known pixels.
///
/// The eye is at (0, 0, 1) looking down -z with a 90 degree vertical field of view, so clip w
/// is `1 - z` and the plane z = 0 is at distance 1; near 0.25 and far 4.
struct Screen {
    w: u32,
    h: u32,
    m: Mat4,
}

impl Screen {
    const NEAR: f32 = 0.25;
    const FAR: f32 = 4.0;

    fn camera() -> Camera {
        Camera {
            eye: Vec3::Z,
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y: std::f32::consts::FRAC_PI_2,
            near: Self::NEAR,
            far: Self::FAR,
        }
    }

    fn new(w: u32, h: u32) -> Self {
        // The library's own f32 clip matrix of an object with the identity transform, so the
        // placement below reproduces what both backends compute.
        let mut s = Scene::new(Self::camera());
        let m = s.add_material(Material::default());
        s.add_object(procedural::cube(1.0), Mat4::IDENTITY, m);
        Screen {
            w,
            h,
            m: object_clip_matrix(&s, 0, w, h),
        }
    }

    /// A lit scene with this camera.
    fn scene(&self) -> Scene {
        let mut s = Scene::new(Self::camera());
        s.lights.push(Light::point(
            Vec3::new(0.4, 0.6, 1.5),
            Vec3::splat(0.9),
            Vec3::new(1.0, 0.0, 0.1),
        ));
        s
    }

    /// Contract step 1: the clip position, operation by operation in f32.
    fn clip(&self, p: Vec3) -> [f32; 4] {
        let (c0, c1, c2, c3) = (self.m.col(0), self.m.col(1), self.m.col(2), self.m.col(3));
        let c = |k: usize| ((c0[k] * p.x + c1[k] * p.y) + c2[k] * p.z) + c3[k];
        [c(0), c(1), c(2), c(3)]
    }

    /// Contract step 4 before rounding: sub-pixel coordinates (256 per pixel).
    fn subpixel(&self, p: Vec3) -> (f32, f32) {
        let c = self.clip(p);
        let (sx, sy) = (self.w as f32 * 128.0, self.h as f32 * 128.0);
        ((c[0] / c[3] + 1.0) * sx, (c[1] / c[3] + 1.0) * sy)
    }

    /// Contract step 4: the snapped sub-pixel coordinates.
    fn snapped(&self, p: Vec3) -> (i32, i32) {
        let (x, y) = self.subpixel(p);
        (x.round_ties_even() as i32, y.round_ties_even() as i32)
    }

    /// The point of plane `z` whose unrounded position is nearest to pixel position (px, py)
    /// (pixel (i, j) spans [i, i+1) x [j, j+1); its centre is (i + 0.5, j + 0.5)).
    fn at(&self, px: f64, py: f64, z: f32) -> Vec3 {
        let mut p = self.approx(px, py, z);
        // x and y do not interact for this camera; the second pass only confirms it.
        for _ in 0..2 {
            p.x = nearest(px * 256.0, |x| self.subpixel(Vec3::new(x, p.y, z)).0 as f64);
            p.y = nearest(py * 256.0, |y| self.subpixel(Vec3::new(p.x, y, z)).1 as f64);
        }
        p
    }

    /// The analytic inverse, for bulk or far-away geometry where a fraction of a sub-pixel
    /// step does not matter.
    fn approx(&self, px: f64, py: f64, z: f32) -> Vec3 {
        let m = |c: usize, k: usize| self.m.col(c)[k] as f64;
        let z64 = z as f64;
        let w = m(2, 3) * z64 + m(3, 3);
        let nx = px / (self.w as f64 * 0.5) - 1.0;
        let ny = py / (self.h as f64 * 0.5) - 1.0;
        Vec3::new(
            ((nx * w - m(3, 0) - m(2, 0) * z64) / m(0, 0)) as f32,
            ((ny * w - m(3, 1) - m(2, 1) * z64) / m(1, 1)) as f32,
            z,
        )
    }

    /// The unrounded pixel position of `p`, for reporting.
    fn pixel_of(&self, p: Vec3) -> (f64, f64) {
        let (x, y) = self.subpixel(p);
        (x as f64 / 256.0, y as f64 / 256.0)
    }

    /// The z of the screen-parallel plane whose depth z/w is `depth`: depth =
    /// F (1 - near / d) at view distance d, F = far / (far - near).
    fn z_for_depth(depth: f64) -> f32 {
        let (n, f) = (Self::NEAR as f64, Self::FAR as f64);
        let d = n / (1.0 - depth * (f - n) / f);
        (1.0 - d) as f32
    }

    /// A mesh from pixel positions on plane `z`, placed exactly, normals facing the eye.
    fn mesh(&self, pts: &[(f64, f64)], triangles: &[[u32; 3]], z: f32) -> Mesh {
        let positions: Vec<Vec3> = pts.iter().map(|&(x, y)| self.at(x, y, z)).collect();
        Mesh {
            normals: vec![Vec3::Z; positions.len()],
            positions,
            triangles: triangles.to_vec(),
            polygon_edges: Vec::new(),
        }
    }

    /// This camera's scene with one object.
    fn scene_with(&self, mesh: Mesh, material: Material) -> Scene {
        let mut s = self.scene();
        let m = s.add_material(material);
        s.add_object(mesh, Mat4::IDENTITY, m);
        s
    }
}

fn flat_material() -> Material {
    two_sided(Material::plastic(Vec3::new(0.7, 0.6, 0.3)))
}

/// Result of rendering a set of triangles split into parts: each part alone and all together.
struct Partition {
    whole: Frame,
    covered: usize,
    part_px: Vec<usize>,
    /// Pixels covered by more than one part.
    overlap: usize,
    /// Pixels covered by the whole but by no part alone.
    missing: usize,
    /// Pixels covered by a part alone but not by the whole.
    extra: usize,
}

/// Renders `parts` one by one and all together (each render on both backends, ids compared
/// exactly) and counts how the parts' coverage masks relate to the whole's.  When the parts
/// only share edges, watertightness means: no overlap, nothing missing, nothing extra.
fn partition(
    gpu: &mut GpuRenderer,
    name: &str,
    scene_of: &dyn Fn(&[[u32; 3]]) -> Scene,
    parts: &[Vec<[u32; 3]>],
    w: u32,
    h: u32,
) -> Partition {
    partition_with(gpu, name, scene_of, parts, w, h, 1)
}

/// [`partition`] with a colour bound of `max_colour` steps (255: coverage only).
fn partition_with(
    gpu: &mut GpuRenderer,
    name: &str,
    scene_of: &dyn Fn(&[[u32; 3]]) -> Scene,
    parts: &[Vec<[u32; 3]>],
    w: u32,
    h: u32,
    max_colour: u8,
) -> Partition {
    let all: Vec<[u32; 3]> = parts.concat();
    let diff = |gpu: &mut GpuRenderer, name: &str, s: &Scene| {
        diff_with(gpu, name, s, w, h, true, max_colour)
    };
    let whole = diff(gpu, &format!("{name}_all"), &scene_of(&all)).got;
    let mut count = vec![0u32; (w * h) as usize];
    let mut part_px = Vec::new();
    for (i, part) in parts.iter().enumerate() {
        let f = diff(gpu, &format!("{name}_part{i}"), &scene_of(part)).got;
        let mut n = 0;
        for (c, &t) in count.iter_mut().zip(&f.triangle) {
            if t != NO_TRIANGLE {
                *c += 1;
                n += 1;
            }
        }
        part_px.push(n);
    }
    let mut p = Partition {
        covered: covered(&whole),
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

// ------------------------------------------------------------------------------------------
// 1. Watertightness
// ------------------------------------------------------------------------------------------

/// Closed meshes with a one-sided material: every pixel inside the silhouette is covered by
/// exactly the front layer, so an uncovered pixel enclosed by covered ones is a crack.
#[test]
fn watertight_closed_meshes() {
    let t = Instant::now();
    let mut gpu = gpu();
    let meshes = [
        ("icosphere", procedural::icosphere(1.5, 4)),
        ("torus", procedural::torus(1.3, 0.5, 96, 48)),
        ("uv_sphere", procedural::uv_sphere(1.5, 96, 48)),
    ];
    let axis = Vec3::new(1.0, 0.6, 0.2).normalize();
    let (mut renders, mut holes, mut regions, mut px) = (0, 0, 0, 0);
    let mut per_mesh = Vec::new();
    for (name, mesh) in &meshes {
        let mut mesh_holes = 0;
        // An odd size too, so that pixel centres fall differently on the (symmetric) meshes.
        let views = [0.3f32, 1.1, 2.4, 4.0].map(|a| (a, 320, 240));
        let views = views.iter().chain(&[(0.7f32, 643, 479), (5.1, 643, 479)]);
        for (k, &(angle, w, h)) in views.enumerate() {
            let mut s = lit(Camera::default());
            let m = s.add_material(Material::plastic(Vec3::new(0.8, 0.3, 0.2)));
            s.add_object(mesh.clone(), Mat4::from_axis_angle(axis, angle), m);
            let r = diff(&mut gpu, &format!("watertight_{name}_{k}"), &s, w, h, false);
            let (hp, reg) = enclosed_gaps(&r.got.triangle, w, h, 16);
            let (hp_cpu, _) = enclosed_gaps(&r.want.triangle, w, h, 16);
            assert_eq!(hp, hp_cpu);
            mesh_holes += hp;
            holes += hp;
            regions += reg;
            px += covered(&r.got);
            renders += 1;
        }
        per_mesh.push(format!(
            "{name} {} tris {mesh_holes} holes",
            mesh.triangles.len()
        ));
    }
    say(
        "watertight closed meshes",
        format!(
            "{renders} views at 320x240 and 643x479 ({}), {px} px covered, {holes} hole px, {regions} \
             large enclosed gaps (torus hole), GPU == CPU; {:.1} s",
            per_mesh.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
    assert_eq!(
        holes, 0,
        "pixels inside a closed mesh's silhouette were left uncovered"
    );
}

/// Two triangles sharing an edge whose ends sit a hair (2^-14 px) beside pixel centres: every
/// pixel of the pair is covered by exactly one of them, whatever the vertex order.
#[test]
fn watertight_shared_edge_pairs() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (8, 8);
    let scr = Screen::new(w, h);
    let (a, b) = (0.49993896484375, 6.50006103515625);
    // The values ask for positions 2^-14 px off pixel centres; snapping to 1/256 px puts them
    // exactly on the centres, so the shared edges and the outline run through pixel centres
    // and the top-left rule decides them.  Report the nearest achievable unrounded value.
    let square = [(a, a), (b, a), (b, b), (a, b)];
    let skewed = [
        (a, 1.50006103515625),
        (b, a),
        (5.49993896484375, b),
        (1.50006103515625, 5.49993896484375),
    ];
    let achieved = scr.pixel_of(scr.at(a, a, 0.0));
    let achieved_b = scr.pixel_of(scr.at(b, b, 0.0));
    assert_eq!(scr.snapped(scr.at(a, a, 0.0)), (128, 128));
    assert_eq!(
        scr.snapped(scr.at(b, b, 0.0)),
        (6 * 256 + 128, 6 * 256 + 128)
    );
    let mut configs = 0;
    let mut unions = Vec::new();
    for (qname, quad) in [("square", square), ("skewed", skewed)] {
        for diagonal in 0..2u32 {
            for reversed in [false, true] {
                for rotation in 0..3 {
                    let d = diagonal;
                    let mut tris = vec![[d, d + 1, (d + 2) % 4], [d, (d + 2) % 4, (d + 3) % 4]];
                    for t in &mut tris {
                        if reversed {
                            t.swap(1, 2);
                        }
                        t.rotate_left(rotation);
                    }
                    let scene_of = |tris: &[[u32; 3]]| {
                        scr.scene_with(scr.mesh(&quad, tris, 0.0), flat_material())
                    };
                    let name = format!("shared_edge_{qname}_{diagonal}_{reversed}_{rotation}");
                    let p = partition(
                        &mut gpu,
                        &name,
                        &scene_of,
                        &[vec![tris[0]], vec![tris[1]]],
                        w,
                        h,
                    );
                    assert_eq!(
                        (p.overlap, p.missing, p.extra),
                        (0, 0, 0),
                        "{name}: parts {:?} whole {}",
                        p.part_px,
                        p.covered
                    );
                    if qname == "square" {
                        // Centres 0.5 ..= 5.5 on both axes: the top and left edges are in, the
                        // bottom and right ones (through the centres at 6.5) are out.
                        assert_eq!(p.covered, 36, "{name}");
                    }
                    unions.push(p.covered);
                    configs += 1;
                }
            }
        }
    }
    unions.sort();
    unions.dedup();
    say(
        "watertight shared edge",
        format!(
            "{configs} pairs (2 quads x 2 diagonals x 2 windings x 3 rotations) at {w}x{h}, \
             vertices asked at 0.49993896484375 / 6.50006103515625 px, unrounded {:.9} / {:.9} \
             px, snapped to 0.5 / 6.5: 0 px overlap, 0 px missing, union sizes {unions:?} \
             (square 36 = 6x6 as the top-left rule says); {:.1} s",
            achieved.0,
            achieved_b.0,
            t.elapsed().as_secs_f64()
        ),
    );
}

/// A fan of 1000 slivers around a pixel centre: every pixel covered exactly once.  Adjacent
/// triangles go to different parts (even / odd), so only the shared centre vertex can be
/// claimed twice within a part; that pixel is checked by removing its owner.
#[test]
fn watertight_fan_of_1000_triangles() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (64, 64);
    let scr = Screen::new(w, h);
    let n = 1000u32;
    let (cx, cy, radius) = (32.5, 32.5, 30.0);
    let mut pts = vec![(cx, cy)];
    for k in 0..n {
        let a = TAU * k as f64 / n as f64;
        pts.push((cx + radius * a.cos(), cy + radius * a.sin()));
    }
    let mesh = scr.mesh(&pts, &[], 0.0);
    assert_eq!(
        scr.snapped(mesh.positions[0]),
        (32 * 256 + 128, 32 * 256 + 128)
    );
    let centre_px = (32 * w + 32) as usize;
    let mut figures = Vec::new();
    for reversed in [false, true] {
        let tris: Vec<[u32; 3]> = (0..n)
            .map(|k| {
                let t = [0, 1 + k, 1 + (k + 1) % n];
                if reversed {
                    [t[0], t[2], t[1]]
                } else {
                    t
                }
            })
            .collect();
        let scene_of = |tris: &[[u32; 3]]| {
            let mut m = mesh.clone();
            m.triangles = tris.to_vec();
            scr.scene_with(m, flat_material())
        };
        let even: Vec<_> = tris.iter().copied().step_by(2).collect();
        let odd: Vec<_> = tris.iter().copied().skip(1).step_by(2).collect();
        let name = format!("fan_{}", if reversed { "cw" } else { "ccw" });
        let p = partition(&mut gpu, &name, &scene_of, &[even, odd], w, h);
        // No holes: every pixel centre well inside the rim polygon is covered.
        let mut inside = 0;
        let mut holes = 0;
        for y in 0..h {
            for x in 0..w {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if (dx * dx + dy * dy).sqrt() < radius - 0.1 {
                    inside += 1;
                    holes += (p.whole.triangle[(y * w + x) as usize] == NO_TRIANGLE) as usize;
                }
            }
        }
        // The centre pixel: exactly one owner.
        let owner = p.whole.triangle[centre_px];
        assert_ne!(
            owner, NO_TRIANGLE,
            "{name}: the fan's centre pixel is not covered"
        );
        let rest: Vec<_> = tris
            .iter()
            .enumerate()
            .filter(|&(i, _)| i as u32 != owner)
            .map(|(_, t)| *t)
            .collect();
        let without = diff(
            &mut gpu,
            &format!("{name}_without_owner"),
            &scene_of(&rest),
            w,
            h,
            true,
        );
        let again = without.got.triangle[centre_px];
        let distinct = {
            let mut ids: Vec<u32> = p
                .whole
                .triangle
                .iter()
                .copied()
                .filter(|&t| t != NO_TRIANGLE)
                .collect();
            ids.sort();
            ids.dedup();
            ids.len()
        };
        assert_eq!(
            (p.overlap, p.missing, p.extra, holes),
            (0, 0, 0, 0),
            "{name}: parts {:?}, whole {}",
            p.part_px,
            p.covered
        );
        assert_eq!(
            again, NO_TRIANGLE,
            "{name}: the centre pixel is also claimed by triangle {again} besides {owner}"
        );
        figures.push(format!(
            "{name}: {} px = {} even + {} odd, 0 overlap, 0 holes in {inside} px inside, centre \
             owned by triangle {owner} only, {distinct} triangles own pixels",
            p.covered, p.part_px[0], p.part_px[1]
        ));
    }
    say(
        "watertight fan 1000",
        format!(
            "{} at {w}x{h}; {:.1} s",
            figures.join("; "),
            t.elapsed().as_secs_f64()
        ),
    );
}

// ------------------------------------------------------------------------------------------
// 2. Fill rule
// ------------------------------------------------------------------------------------------

/// Triangles with vertices and edges exactly on pixel centres, horizontal and vertical edges,
/// and boxes one sub-pixel step beside the centres: the triangle-id buffers of the two backends
/// must be identical bit for bit, and the shapes whose coverage the top-left rule fixes must
/// cover exactly those pixels.
#[test]
fn fill_rule_on_pixel_centres() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (cols, rows, cell) = (12u32, 8u32, 8u32);
    let (w, h) = (cols * cell, rows * cell);
    let scr = Screen::new(w, h);
    // Each cell: triangles in cell-local pixel coordinates, and the expected (pixel count,
    // first covered column and row) where the rule fixes them.
    type Tri = [(f64, f64); 3];
    let c = |i: f64, j: f64| (i + 0.5, j + 0.5);
    type Cell = (String, Vec<Tri>, Option<(usize, u32, u32)>);
    let mut cells: Vec<Cell> = vec![
        (
            "square 4x4".into(),
            vec![
                [c(0., 0.), c(4., 0.), c(4., 4.)],
                [c(0., 0.), c(4., 4.), c(0., 4.)],
            ],
            Some((16, 0, 0)),
        ),
        // Legs on the top and left edges are in, the hypotenuse (right) is out: i + j <= 3.
        (
            "top-left half".into(),
            vec![[c(0., 0.), c(4., 0.), c(0., 4.)]],
            Some((10, 0, 0)),
        ),
        // The complement: its hypotenuse is a left edge, so in; right and bottom legs out.
        (
            "bottom-right half".into(),
            vec![[c(4., 0.), c(4., 4.), c(0., 4.)]],
            Some((6, 1, 1)),
        ),
    ];
    let corners = [c(0., 0.), c(6., 0.), c(6., 6.), c(0., 6.)];
    for k in 0..4 {
        let tri = [corners[k], corners[(k + 1) % 4], corners[(k + 3) % 4]];
        cells.push((format!("right corner {k}"), vec![tri], None));
        cells.push((
            format!("right corner {k} cw"),
            vec![[tri[0], tri[2], tri[1]]],
            None,
        ));
    }
    for (name, tri) in [
        ("slopes 1/2", [c(0., 0.), c(6., 3.), c(0., 6.)]),
        ("slopes 2", [c(0., 0.), c(3., 6.), c(6., 0.)]),
        ("slope 1", [c(0., 0.), c(6., 6.), c(0., 6.)]),
        ("slope -1", [c(0., 6.), c(6., 0.), c(6., 6.)]),
    ] {
        cells.push((name.into(), vec![tri], None));
    }
    // A 4x4 box moved by -1, 0, +1 sub-pixel steps: still 16 pixels, shifted by one pixel
    // exactly when its left (top) edge passes the centres.
    let step = 1.0 / 256.0;
    for dx in [-1.0, 0.0, 1.0] {
        for dy in [-1.0, 0.0, 1.0] {
            let (ox, oy) = (0.5 + dx * step, 0.5 + dy * step);
            let p = [
                (ox, oy),
                (ox + 4.0, oy),
                (ox + 4.0, oy + 4.0),
                (ox, oy + 4.0),
            ];
            cells.push((
                format!("box offset ({dx}, {dy})/256"),
                vec![[p[0], p[1], p[2]], [p[0], p[2], p[3]]],
                Some((16, (dx > 0.0) as u32, (dy > 0.0) as u32)),
            ));
        }
    }
    let mut rng = Rng(2024);
    while cells.len() < (cols * rows) as usize {
        let v: Vec<(f64, f64)> = (0..3)
            .map(|_| c(rng.below(8) as f64, rng.below(8) as f64))
            .collect();
        let area = (v[1].0 - v[0].0) * (v[2].1 - v[0].1) - (v[1].1 - v[0].1) * (v[2].0 - v[0].0);
        if area != 0.0 {
            cells.push(("random lattice".into(), vec![[v[0], v[1], v[2]]], None));
        }
    }
    // One mesh, each cell's triangles with their own vertices, shifted into the cell.
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    let mut ranges = Vec::new();
    for (i, (_, ts, _)) in cells.iter().enumerate() {
        let (ox, oy) = (
            ((i as u32 % cols) * cell) as f64,
            ((i as u32 / cols) * cell) as f64,
        );
        let first = tris.len() as u32;
        for tri in ts {
            let base = pts.len() as u32;
            pts.extend(tri.iter().map(|&(x, y)| (x + ox, y + oy)));
            tris.push([base, base + 1, base + 2]);
        }
        ranges.push(first..tris.len() as u32);
    }
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let mut total_px = [0usize; 2];
    let mut checked = 0;
    for (side, material) in [
        ("two-sided", flat_material()),
        ("one-sided", Material::plastic(Vec3::new(0.3, 0.7, 0.4))),
    ]
    .into_iter()
    .enumerate()
    .map(|(i, (n, m))| ((i, n), m))
    {
        let s = scr.scene_with(mesh.clone(), material);
        let r = diff(&mut gpu, &format!("fill_rule_{}", side.1), &s, w, h, true);
        total_px[side.0] = covered(&r.got);
        if side.0 != 0 {
            continue;
        }
        for (i, (name, _, expect)) in cells.iter().enumerate() {
            let Some((count, col, row)) = *expect else {
                continue;
            };
            let (ox, oy) = ((i as u32 % cols) * cell, (i as u32 / cols) * cell);
            let mut n = 0;
            let (mut minx, mut miny) = (u32::MAX, u32::MAX);
            for y in 0..h {
                for x in 0..w {
                    if ranges[i].contains(&r.got.triangle[(y * w + x) as usize]) {
                        n += 1;
                        minx = minx.min(x - ox);
                        miny = miny.min(y - oy);
                    }
                }
            }
            assert_eq!((n, minx, miny), (count, col, row), "cell {i} ({name})");
            checked += 1;
        }
    }
    say(
        "fill rule on pixel centres",
        format!(
            "{} cells / {} triangles at {w}x{h} (vertices on centres, axis edges, boxes +-1/256 \
             px): ids identical bit for bit, two-sided {} px, one-sided {} px; {checked} shapes \
             match the top-left rule's pixel counts; {:.1} s",
            cells.len(),
            tris.len(),
            total_px[0],
            total_px[1],
            t.elapsed().as_secs_f64()
        ),
    );
}

// ------------------------------------------------------------------------------------------
// 3. Range
// ------------------------------------------------------------------------------------------

/// Forty triangles with one or two vertices 1e5 px out (beyond the 32768 px guard band) and
/// the rest on screen, at distinct depths so that no depth tie can occur.
fn reaching_1e5(scr: &Screen) -> Mesh {
    let far = 1e5;
    let mut rng = Rng(7);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..40u32 {
        let z = -0.5 + 0.02 * i as f32;
        for k in 0..3 {
            let p = if k == 0 || (k == 1 && rng.chance(0.5)) {
                let a = rng.range(0.0, TAU);
                (160.0 + far * a.cos(), 120.0 + far * a.sin())
            } else {
                (rng.range(0.0, 320.0), rng.range(0.0, 240.0))
            };
            positions.push(scr.approx(p.0, p.1, z));
        }
        triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    Mesh {
        normals: vec![Vec3::Z; positions.len()],
        positions,
        triangles,
        polygon_edges: Vec::new(),
    }
}

/// Four quads (as positions; triangles [0, 1, 2] and [1, 0, 3]) whose diagonal 0-1 runs from
/// the screen to 1e5 px out, so both halves are clipped along the shared edge.
fn shared_1e5_pairs(scr: &Screen) -> Vec<Vec<Vec3>> {
    let far = 1e5;
    [(far, 3e4), (-7e4, far), (2e4, -far), (-far, -far)]
        .iter()
        .map(|&(fx, fy)| {
            let pts = [(150.3, 110.7), (fx, fy), (40.2, 30.9), (290.6, 200.1)];
            // Vertices 2 and 3 on opposite sides of the shared edge.
            let side = |p: (f64, f64)| {
                (fx - pts[0].0) * (p.1 - pts[0].1) - (fy - pts[0].1) * (p.0 - pts[0].0)
            };
            assert!(side(pts[2]) * side(pts[3]) < 0.0);
            pts.iter().map(|&(x, y)| scr.approx(x, y, 0.0)).collect()
        })
        .collect()
}

/// Vertices 1e5 pixels away (far outside the 32768 px guard band): a full-screen triangle,
/// triangles reaching out of the screen (coverage and ids; their colour is the next test), and
/// pairs sharing a long edge that is clipped, which must stay watertight.
#[test]
fn range_vertices_at_1e5_pixels() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let far = 1e5;
    let mk = |pts: &[(f64, f64)], z: f32| -> Vec<Vec3> {
        pts.iter().map(|&(x, y)| scr.approx(x, y, z)).collect()
    };
    // (a) A triangle containing the screen.
    let full = Mesh {
        positions: mk(&[(-far, -far), (far, 0.0), (0.0, far)], 0.0),
        normals: vec![Vec3::Z; 3],
        triangles: vec![[0, 1, 2]],
        polygon_edges: Vec::new(),
    };
    let r = diff(
        &mut gpu,
        "range_1e5_full",
        &scr.scene_with(full, flat_material()),
        w,
        h,
        true,
    );
    assert!(
        r.got.triangle.iter().all(|&t| t == 0),
        "every pixel is triangle 0"
    );
    // (b) Triangles reaching 1e5 px out: coverage and ids exact, colour in the next test.
    let rb = diff_with(
        &mut gpu,
        "range_1e5_reaching_ids",
        &scr.scene_with(reaching_1e5(&scr), flat_material()),
        w,
        h,
        true,
        255,
    );
    // (c) Pairs sharing an edge from inside the screen to 1e5 px out (colour: next test).
    let mut pair_px = Vec::new();
    for (i, positions) in shared_1e5_pairs(&scr).into_iter().enumerate() {
        let scene_of = |tris: &[[u32; 3]]| {
            let m = Mesh {
                positions: positions.clone(),
                normals: vec![Vec3::Z; 4],
                triangles: tris.to_vec(),
                polygon_edges: Vec::new(),
            };
            scr.scene_with(m, flat_material())
        };
        let p = partition_with(
            &mut gpu,
            &format!("range_1e5_shared_{i}"),
            &scene_of,
            &[vec![[0, 1, 2]], vec![[1, 0, 3]]],
            w,
            h,
            255,
        );
        assert_eq!(
            (p.overlap, p.missing, p.extra),
            (0, 0, 0),
            "shared edge {i}"
        );
        pair_px.push(p.covered);
    }
    say(
        "range vertices at 1e5 px",
        format!(
            "{w}x{h}: full-screen triangle all {} px id 0; 40 triangles reaching 1e5 px out at \
             distinct depths: {} drawn, {} px, ids identical; 4 clipped shared-edge pairs \
             (px {pair_px:?}): 0 overlap, 0 missing; {:.1} s",
            w * h,
            rb.got.stats.triangles_drawn,
            covered(&rb.got),
            t.elapsed().as_secs_f64()
        ),
    );
}

/// The shading of the triangles reaching 1e5 px out, and of the clipped shared-edge pairs,
/// must stay within 1/255 of the reference like any other.
#[test]
fn range_shading_of_triangles_reaching_1e5_pixels() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let mut scenes = vec![(
        "40 triangles".to_string(),
        scr.scene_with(reaching_1e5(&scr), flat_material()),
    )];
    for (i, positions) in shared_1e5_pairs(&scr).into_iter().enumerate() {
        let m = Mesh {
            positions,
            normals: vec![Vec3::Z; 4],
            triangles: vec![[0, 1, 2], [1, 0, 3]],
            polygon_edges: Vec::new(),
        };
        scenes.push((format!("pair {i}"), scr.scene_with(m, flat_material())));
    }
    let mut out = Vec::new();
    let mut failing = Vec::new();
    for (i, (name, s)) in scenes.iter().enumerate() {
        let r = diff_with(
            &mut gpu,
            &format!("range_1e5_colour_{i}"),
            s,
            w,
            h,
            true,
            255,
        );
        let over = colour_over(&r.want, &r.got, 1);
        out.push(format!(
            "{name}: max {}/255, {over} px beyond 1/255",
            r.a.max_abs
        ));
        if over > 0 {
            // Images of every scene beyond the bound, not only the first.
            let dir = common::output_dir(&format!("stress_range_1e5_colour_{i}"));
            let reference = Reference::new(s, w, h).unwrap();
            compare::write_images(&dir, &reference, &r.want, &r.got).unwrap();
            failing.push(format!("{name} ({over} px, images in {})", dir.display()));
        }
    }
    say(
        "range shading 1e5 px out",
        format!(
            "{w}x{h}: {}; {:.1} s",
            out.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
    assert!(
        failing.is_empty(),
        "colour beyond 1/255 of the reference: {}",
        failing.join("; ")
    );
}

/// Vertices at and behind the eye (clip w = 0 and w < 0) and w a hair above 0: they must be
/// clipped by the near plane, never divided by.
#[test]
fn range_w_zero_and_negative() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let scr = Screen::new(w, h);
    let tiny = 1.0 - f32::EPSILON / 2.0; // clip w = 1 - z = 2^-24
    let cases: [(&str, [Vec3; 3]); 8] = [
        (
            "vertex at the eye",
            [
                Vec3::new(-0.8, -0.6, 0.0),
                Vec3::new(0.7, -0.5, -0.2),
                Vec3::new(0.0, 0.0, 1.0),
            ],
        ),
        (
            "vertex on the eye plane (w = 0)",
            [
                Vec3::new(-0.8, -0.6, 0.0),
                Vec3::new(0.7, -0.5, 0.0),
                Vec3::new(0.4, 0.5, 1.0),
            ],
        ),
        (
            "vertex at w = 2^-24",
            [
                Vec3::new(-0.8, -0.6, 0.0),
                Vec3::new(0.7, -0.5, 0.0),
                Vec3::new(1e-3, 2e-3, tiny),
            ],
        ),
        (
            "two vertices behind",
            [
                Vec3::new(-0.8, -0.6, 0.0),
                Vec3::new(0.5, 0.4, 3.0),
                Vec3::new(-0.3, 0.8, 2.0),
            ],
        ),
        (
            "vertex far behind (w = -1e6)",
            [
                Vec3::new(-0.8, -0.6, 0.0),
                Vec3::new(0.7, -0.5, 0.0),
                Vec3::new(0.1, 0.1, 1e6),
            ],
        ),
        (
            "spanning behind, wide",
            [
                Vec3::new(-5.0, 0.0, 3.0),
                Vec3::new(5.0, 0.1, 3.0),
                Vec3::new(0.0, -0.2, -0.5),
            ],
        ),
        (
            "all behind",
            [
                Vec3::new(-0.8, -0.6, 2.0),
                Vec3::new(0.7, -0.5, 3.0),
                Vec3::new(0.1, 0.9, 4.0),
            ],
        ),
        (
            "all at w = 0",
            [
                Vec3::new(-0.8, -0.6, 1.0),
                Vec3::new(0.7, -0.5, 1.0),
                Vec3::new(0.1, 0.9, 1.0),
            ],
        ),
    ];
    let mut out = Vec::new();
    for (i, (name, p)) in cases.iter().enumerate() {
        let mesh = Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]]).unwrap();
        let r = diff(
            &mut gpu,
            &format!("range_w_{i}"),
            &scr.scene_with(mesh, flat_material()),
            w,
            h,
            true,
        );
        let n = covered(&r.got);
        if name.starts_with("all") {
            assert_eq!(n, 0, "{name}: nothing in front of the eye, nothing drawn");
        }
        out.push(format!("{name} {n} px"));
    }
    say(
        "range w = 0 and w < 0",
        format!(
            "{w}x{h}, ids identical: {}; {:.1} s",
            out.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
}

/// Triangles crossing the near plane, lying exactly on it, and a floor running under the eye.
#[test]
fn range_near_plane_crossing() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let scr = Screen::new(w, h);
    let zn = 1.0 - Screen::NEAR; // the near plane's z
    let zf = 1.0 - Screen::FAR;
    let cases: [(&str, [Vec3; 3]); 6] = [
        (
            "floor under the eye",
            [
                Vec3::new(-3.0, -0.5, -2.0),
                Vec3::new(3.0, -0.5, -2.0),
                Vec3::new(0.0, -0.5, 6.0),
            ],
        ),
        (
            "wall through the near plane",
            [
                Vec3::new(-0.6, -0.6, -1.0),
                Vec3::new(0.6, -0.4, 0.9),
                Vec3::new(0.2, 0.7, 0.9),
            ],
        ),
        (
            "on the near plane",
            [
                Vec3::new(-0.1, -0.1, zn),
                Vec3::new(0.1, -0.1, zn),
                Vec3::new(0.0, 0.1, zn),
            ],
        ),
        (
            "on the far plane",
            [
                Vec3::new(-3.0, -3.0, zf),
                Vec3::new(3.0, -3.0, zf),
                Vec3::new(0.0, 3.0, zf),
            ],
        ),
        (
            "through near and far",
            [
                Vec3::new(-0.4, -0.3, 0.95),
                Vec3::new(9.0, -0.3, -9.0),
                Vec3::new(-0.4, 5.0, -9.0),
            ],
        ),
        (
            "grazing the eye",
            [
                Vec3::new(-0.01, -0.3, 0.99),
                Vec3::new(0.01, -0.3, 0.99),
                Vec3::new(0.0, -0.3, -3.0),
            ],
        ),
    ];
    let mut out = Vec::new();
    let mut ties = 0;
    for (i, (name, p)) in cases.iter().enumerate() {
        let mesh = Mesh::from_triangles(p.to_vec(), vec![[0, 1, 2]]).unwrap();
        let r = diff(
            &mut gpu,
            &format!("range_near_{i}"),
            &scr.scene_with(mesh, flat_material()),
            w,
            h,
            true,
        );
        ties += r.a.tie_px;
        out.push(format!("{name} {} px", covered(&r.got)));
    }
    say(
        "range near plane",
        format!(
            "{w}x{h}, ids identical: {}; {:.1} s",
            out.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
    assert_eq!(ties, 0);
}

/// The classic full-screen triangle (corners at (0, 0), (2W, 0), (0, 2H)) covers every pixel.
#[test]
fn range_full_screen_triangle() {
    let t = Instant::now();
    let mut gpu = gpu();
    let mut out = Vec::new();
    for (w, h) in [(320u32, 240u32), (17, 5)] {
        let scr = Screen::new(w, h);
        let mesh = scr.mesh(
            &[(0.0, 0.0), (0.0, 2.0 * h as f64), (2.0 * w as f64, 0.0)],
            &[[0, 1, 2]],
            0.0,
        );
        let r = diff(
            &mut gpu,
            &format!("full_screen_{w}x{h}"),
            &scr.scene_with(mesh, Material::matte(Vec3::ONE)),
            w,
            h,
            true,
        );
        assert!(
            r.got.triangle.iter().all(|&t| t == 0),
            "{w}x{h}: every pixel is triangle 0"
        );
        out.push(format!("{w}x{h} all {} px id 0", w * h));
    }
    say(
        "range full-screen triangle",
        format!(
            "{} (one-sided, front-facing); {:.1} s",
            out.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
}

/// Slivers 1e-3 px wide and 4000 px long at 4096x64: below the 1/256 px snapping step, so most
/// collapse to zero area, the rest are a single step wide; both backends must agree on which
/// and on every pixel they cover.
#[test]
fn range_slivers() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (4096, 64);
    let scr = Screen::new(w, h);
    let mut rng = Rng(99);
    let mut pts = Vec::new();
    let mut tris = Vec::new();
    let width = 1e-3;
    for i in 0..48 {
        let a = (rng.range(40.0, 60.0), rng.range(2.0, 62.0));
        let mut b = (a.0 + 4000.0, rng.range(2.0, 62.0));
        if i % 8 == 0 {
            // Horizontal, exactly through a row of pixel centres.
            let y = (a.1.floor() + 0.5, 0.0);
            b.1 = y.0;
            pts.extend([(a.0, y.0), b, (b.0, b.1 + width), (a.0, y.0 + width)]);
        } else {
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let n = (-(b.1 - a.1) / len * width, (b.0 - a.0) / len * width);
            pts.extend([a, b, (b.0 + n.0, b.1 + n.1), (a.0 + n.0, a.1 + n.1)]);
        }
        let base = pts.len() as u32 - 4;
        if i % 2 == 0 {
            // A 1e-3 px wide parallelogram as two triangles.
            tris.push([base, base + 1, base + 2]);
            tris.push([base, base + 2, base + 3]);
        } else {
            // A needle: the third vertex 1e-3 px off the long edge's far end.
            tris.push([base, base + 1, base + 2]);
        }
    }
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let r = diff(
        &mut gpu,
        "slivers",
        &scr.scene_with(mesh, flat_material()),
        w,
        h,
        false,
    );
    say(
        "range slivers 1e-3 x 4000 px",
        format!(
            "{} triangles at {w}x{h}: {} survive snapping and culling, {} px covered, {}; CPU \
             {:.2} s GPU {:.2} s; {:.1} s",
            tris.len(),
            r.got.stats.triangles_drawn,
            covered(&r.got),
            r.a,
            r.cpu_s,
            r.gpu_s,
            t.elapsed().as_secs_f64()
        ),
    );
}

/// Triangles whose covered pixels span 127, 128 and 129 px, at offsets to the 16 px tile grid:
/// around 128 px (8x8 = 64 tiles) the binning switches from one invocation per triangle to a
/// workgroup per triangle.
#[test]
fn range_bounding_boxes_127_128_129() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (160, 160);
    let scr = Screen::new(w, h);
    let mut tiles_seen = Vec::new();
    let mut cases = 0;
    for n in [127.0, 128.0, 129.0] {
        for o in [0.0, 1.0, 8.0, 15.0] {
            // Legs n + 0.4 px long from a pixel corner: exactly n pixel centres per leg.
            let l = n + 0.4;
            let shapes: [(&str, [(f64, f64); 3]); 3] = [
                ("right", [(o, o), (o, o + l), (o + l, o)]),
                // Right-angle corner at the bottom right, legs reaching 0.4 px before the
                // box: again exactly n pixel centres per leg.
                (
                    "right flipped",
                    [(o + n, o + n), (o + n, o - 0.4), (o - 0.4, o + n)],
                ),
                // A wedge along the diagonal, 2 px wide at its far end.
                (
                    "thin diagonal",
                    [(o, o), (o + l, o + l), (o + l - 2.0, o + l)],
                ),
            ];
            for (s, pts) in shapes {
                let mesh = scr.mesh(&pts, &[[0, 1, 2]], 0.0);
                let name = format!("bbox_{n}_{o}_{}", s.replace(' ', "_"));
                let r = diff(
                    &mut gpu,
                    &name,
                    &scr.scene_with(mesh, flat_material()),
                    w,
                    h,
                    true,
                );
                let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
                for y in 0..h {
                    for x in 0..w {
                        if r.got.triangle[(y * w + x) as usize] == 0 {
                            lo = (lo.0.min(x), lo.1.min(y));
                            hi = (hi.0.max(x), hi.1.max(y));
                        }
                    }
                }
                let span = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
                if s != "thin diagonal" {
                    assert_eq!(span, (n as u32, n as u32), "{name}: pixel bounding box");
                }
                let tiles = (hi.0 / TILE_SIZE - lo.0 / TILE_SIZE + 1)
                    * (hi.1 / TILE_SIZE - lo.1 / TILE_SIZE + 1);
                tiles_seen.push(tiles);
                cases += 1;
            }
        }
    }
    tiles_seen.sort();
    tiles_seen.dedup();
    say(
        "range bounding boxes 127/128/129 px",
        format!(
            "{cases} triangles at {w}x{h} (3 sizes x 4 tile offsets x 3 shapes): pixel boxes \
             exactly n x n, ids identical, tiles touched {tiles_seen:?}; {:.1} s",
            t.elapsed().as_secs_f64()
        ),
    );
}

/// Extreme viewport shapes the reference can still check: 1x1, 4097x3 and 3x4097.
#[test]
fn range_viewports_1x1_and_4097x3() {
    let t = Instant::now();
    let mut gpu = gpu();
    let mut out = Vec::new();
    for (w, h) in [(1u32, 1u32), (4097, 3), (3, 4097), (1, 4097)] {
        let r = diff(
            &mut gpu,
            &format!("viewport_default_{w}x{h}"),
            &Scene::default_scene(),
            w,
            h,
            false,
        );
        let scr = Screen::new(w, h);
        let mesh = scr.mesh(
            &[(0.0, 0.0), (0.0, 2.0 * h as f64), (2.0 * w as f64, 0.0)],
            &[[0, 1, 2]],
            0.0,
        );
        let f = diff(
            &mut gpu,
            &format!("viewport_full_{w}x{h}"),
            &scr.scene_with(mesh, flat_material()),
            w,
            h,
            true,
        );
        assert!(f.got.triangle.iter().all(|&t| t == 0));
        out.push(format!(
            "{w}x{h} default scene {} px {}, full-screen all id 0",
            covered(&r.got),
            r.a
        ));
    }
    say(
        "range viewports",
        format!("{}; {:.1} s", out.join("; "), t.elapsed().as_secs_f64()),
    );
}

/// The largest viewport (MAX_VIEWPORT = 16384 square) must render on the GPU.  The reference
/// is too slow at this size, so the check is a full-screen triangle: every pixel id 0.  (Once
/// the GPU accepts it, expect several seconds and a few GiB of memory on lavapipe: 268 M px.)
#[test]
fn range_viewport_16384_square_gpu() {
    let t = Instant::now();
    let mut gpu = gpu();
    // The per-pixel (depth, id) buffer takes 8 bytes a pixel in one binding.
    let binding = gpu.device().max_storage_buffer_range;
    let limit = format!(
        "device binding limit {binding} bytes = {} px of depth and id, {}x{} at most square",
        binding / 8,
        ((binding / 8) as f64).sqrt() as u64,
        ((binding / 8) as f64).sqrt() as u64
    );
    let n = MAX_VIEWPORT;
    let scr = Screen::new(n, n);
    // A 200 px triangle across a band boundary (bands are whole tile rows, 1024 rows at
    // 16384 wide on lavapipe), so the test pays for the 2 GiB of per-pixel buffers but not for
    // shading 268 M pixels.  The reference at 16384^2 would take minutes: the triangle's
    // coverage is checked against the top-left rule's count instead (pixel centres strictly
    // inside a right triangle with legs on pixel edges).
    let mesh = scr.mesh(
        &[(8000.0, 924.0), (8000.0, 1124.0), (8200.0, 924.0)],
        &[[0, 1, 2]],
        0.0,
    );
    let s = scr.scene_with(mesh, flat_material());
    let result = gpu.render(&s, n, n);
    let elapsed = t.elapsed().as_secs_f64();
    match result {
        Ok(f) => {
            let covered = f.triangle.iter().filter(|&&t| t == 0).count();
            let stray = f
                .triangle
                .iter()
                .filter(|&&t| t != 0 && t != NO_TRIANGLE)
                .count();
            // Row y (924..1124) covers centres x + 0.5 > 8000 with (x + 0.5) + (y + 0.5) < 9124
            // (the hypotenuse is a right edge: centres on it are out): 1123 - y pixels.
            let want: usize = (924..1124).map(|y: i64| (1123 - y) as usize).sum::<usize>();
            say(
                "range viewport 16384x16384",
                format!("GPU rendered in {elapsed:.1} s in bands: {covered} px id 0 (expected {want}), {stray} stray"),
            );
            assert_eq!(stray, 0);
            assert_eq!(covered, want);
        }
        Err(e) => {
            say(
                "range viewport 16384x16384",
                format!("REFUSED by the GPU after {elapsed:.1} s ({limit}): {e}"),
            );
            panic!("16384x16384 must be accepted: {e}");
        }
    }
}

/// Sizes above the limit or zero: a clear error from both backends, never a panic.
#[test]
fn range_viewport_limits_are_refused() {
    let mut gpu = gpu();
    let s = Scene::default_scene();
    let mut out = Vec::new();
    for (w, h) in [
        (MAX_VIEWPORT + 1, 16),
        (16, MAX_VIEWPORT + 1),
        (0, 16),
        (16, 0),
        (u32::MAX, 1),
    ] {
        let g = gpu.render(&s, w, h).err().map(|e| e.to_string());
        let c = fiatlux::reference::render(&s, w, h)
            .err()
            .map(|e| e.to_string());
        let g = g.unwrap_or_else(|| panic!("{w}x{h}: GPU accepted it"));
        let c = c.unwrap_or_else(|| panic!("{w}x{h}: reference accepted it"));
        assert!(
            g.contains(&format!("{w}x{h}")) && (g.contains("16384") || g.contains("at least 1")),
            "{g}"
        );
        assert!(c.contains(&format!("{w}x{h}")), "{c}");
        out.push(g);
    }
    say(
        "range viewport limits",
        format!("refused by GPU and CPU: {}", out.join(" | ")),
    );
}

// ------------------------------------------------------------------------------------------
// 4. Density: nothing dropped
// ------------------------------------------------------------------------------------------

/// 10^6 sub-pixel triangles in one 16x16 tile (the whole viewport), about 3900 over each
/// pixel centre.  Vertices are shared from a pool of 60 per pixel (3e6 separate vertices would
/// not fit one storage buffer binding).  Per pixel one triangle, at a random id, lies in front
/// of all others (depth 0.05 against >= 0.2), so the winner is known by construction; the
/// rest are random triples of the pool around the centre, drawn in random order.  Nothing may
/// be dropped: same drawn count as the reference, at most one bin entry per drawn triangle
/// (the viewport is one tile), and the ids identical to the construction and the reference.
#[test]
fn density_million_subpixel_triangles_in_one_tile() {
    let t = Instant::now();
    let (w, h) = (TILE_SIZE, TILE_SIZE);
    let scr = Screen::new(w, h);
    let count = 1_000_000usize;
    let pixels = (w * h) as usize;
    let (pool, front) = (60usize, 3usize);
    let mut rng = Rng(1_000_000);
    let mut positions = Vec::with_capacity(pixels * pool);
    // Each triangle, with the pixel it is the front one for.
    let mut tris: Vec<([u32; 3], Option<usize>)> = Vec::with_capacity(count);
    for p in 0..pixels {
        let (cx, cy) = ((p as u32 % w) as f64 + 0.5, (p as u32 / w) as f64 + 0.5);
        let base = positions.len() as u32;
        let mut px = Vec::with_capacity(pool);
        let a0 = rng.range(0.0, TAU);
        for k in 0..pool {
            let (r, a, depth) = if k < front {
                (0.4, a0 + TAU * k as f64 / 3.0, 0.05)
            } else {
                (
                    rng.range(0.05, 0.45),
                    rng.range(0.0, TAU),
                    rng.range(0.2, 0.95),
                )
            };
            let q = (cx + r * a.cos(), cy + r * a.sin());
            px.push(q);
            positions.push(scr.approx(q.0, q.1, Screen::z_for_depth(depth)));
        }
        tris.push(([base, base + 1, base + 2], Some(p)));
        let wanted = count / pixels + (p < count % pixels) as usize;
        let mut made = 1;
        while made < wanted {
            let mut v = [0usize; 3];
            for k in &mut v {
                *k = front + rng.below(pool - front);
            }
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
                continue;
            }
            // Keep triples whose (unrounded) triangle holds the pixel centre.
            let side =
                |a: (f64, f64), b: (f64, f64)| (b.0 - a.0) * (cy - a.1) - (b.1 - a.1) * (cx - a.0);
            let s = [
                side(px[v[0]], px[v[1]]),
                side(px[v[1]], px[v[2]]),
                side(px[v[2]], px[v[0]]),
            ];
            if !(s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)) {
                continue;
            }
            tris.push((v.map(|k| base + k as u32), None));
            made += 1;
        }
    }
    assert_eq!(tris.len(), count);
    for i in (1..count).rev() {
        tris.swap(i, rng.below(i + 1));
    }
    let mut designated = vec![NO_TRIANGLE; pixels];
    for (id, (_, d)) in tris.iter().enumerate() {
        if let Some(p) = d {
            designated[*p] = id as u32;
        }
    }
    let mesh = Mesh {
        normals: vec![Vec3::Z; positions.len()],
        positions,
        triangles: tris.iter().map(|(t, _)| *t).collect(),
        polygon_edges: Vec::new(),
    };
    let s = scr.scene_with(mesh, flat_material());
    let built = t.elapsed().as_secs_f64();
    let mut gpu = gpu();
    let r = diff(&mut gpu, "million_in_one_tile", &s, w, h, true);
    let wrong = r
        .got
        .triangle
        .iter()
        .zip(&designated)
        .filter(|(g, d)| g != d)
        .count();
    let (drawn, cpu_drawn, bins) = (
        r.got.stats.triangles_drawn,
        r.want.stats.triangles_drawn,
        r.got.stats.bin_entries,
    );
    say(
        "density 1e6 sub-pixel triangles in one tile",
        format!(
            "{count} triangles at {w}x{h}: GPU drew {drawn} (CPU {cpu_drawn}), {bins} bin \
             entries, {} px covered, {wrong} px differ from the front-by-construction, ids \
             identical to the CPU; build {built:.1} s, CPU {:.1} s, GPU {:.1} s",
            covered(&r.got),
            r.cpu_s,
            r.gpu_s
        ),
    );
    assert_eq!(wrong, 0);
    assert_eq!(
        drawn, cpu_drawn,
        "the GPU drew a different number of triangles"
    );
    // The viewport is one tile: at most one bin entry per drawn triangle (a drawn triangle
    // whose snapped shape misses the centre may get none).
    assert!(
        bins <= drawn,
        "{bins} bin entries for {drawn} triangles in one tile"
    );
}

/// 2000 overlapping, interpenetrating triangles of about screen size.
#[test]
fn density_overlapping_screen_size_triangles() {
    let t = Instant::now();
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let mut rng = Rng(2000);
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..2000u32 {
        for _ in 0..3 {
            let z = rng.range(-0.6, 0.4) as f32;
            positions.push(scr.approx(rng.range(-200.0, 520.0), rng.range(-200.0, 440.0), z));
        }
        triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        triangles,
        polygon_edges: Vec::new(),
    };
    mesh.compute_vertex_normals();
    let s = scr.scene_with(mesh, flat_material());
    let mut gpu = gpu();
    // Bins must fit one storage buffer binding; a refusal with a clear message is acceptable
    // (and recorded), a wrong image is not.
    match gpu.render(&s, w, h) {
        Err(e) => {
            say(
                "density 2000 screen-size triangles",
                format!("GPU refused: {e}"),
            );
            assert!(
                e.to_string().contains("storage buffer"),
                "unclear error: {e}"
            );
        }
        Ok(_) => {
            let r = diff(&mut gpu, "overlapping_2000", &s, w, h, false);
            say(
                "density 2000 screen-size triangles",
                format!(
                    "{w}x{h}: {} drawn, {} bin entries, {} px covered, {}; CPU {:.1} s GPU {:.1} \
                     s; {:.1} s",
                    r.got.stats.triangles_drawn,
                    r.got.stats.bin_entries,
                    covered(&r.got),
                    r.a,
                    r.cpu_s,
                    r.gpu_s,
                    t.elapsed().as_secs_f64()
                ),
            );
        }
    }
}

/// More (triangle, tile) pairs than one storage buffer binding holds (128 MiB, 16.8 M entries
/// on lavapipe): 34,000 copies of one sliver along a whole 8192 px row (512 tiles each),
/// stacked at distinct depths.  A horizontal sliver touches every tile of its bounding box, so
/// binning does no wasted work, and spans two pixel rows, so fill would be cheap if the GPU
/// accepted it.  The answer is known without the reference: the coverage of one copy, every
/// pixel owned by the nearest copy.  Either that, or an error that says why.
#[test]
fn density_bins_beyond_one_binding() {
    let t = Instant::now();
    let (w, h) = (8192, 16);
    let scr = Screen::new(w, h);
    let copies = 34_000u32;
    // Unrounded positions on exact sub-pixel steps: every copy snaps to the same vertices.
    let pts = [(0.25, 8.5), (8191.75, 8.5), (8191.75, 9.5)];
    let snapped: Vec<(i32, i32)> = pts
        .iter()
        .map(|&(x, y)| scr.snapped(scr.at(x, y, 0.0)))
        .collect();
    let mut order: Vec<u32> = (0..copies).collect();
    let mut rng = Rng(3000);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut positions = Vec::with_capacity(3 * copies as usize);
    let mut triangles = Vec::with_capacity(copies as usize);
    let mut nearest_copy = (u32::MAX, 0u32);
    for c in 0..copies {
        let level = order[c as usize];
        let z = Screen::z_for_depth(0.05 + 0.9 * level as f64 / copies as f64);
        for (k, &(x, y)) in pts.iter().enumerate() {
            let p = scr.at(x, y, z);
            assert_eq!(
                scr.snapped(p),
                snapped[k],
                "copy {c} does not snap like the others"
            );
            positions.push(p);
        }
        triangles.push([3 * c, 3 * c + 1, 3 * c + 2]);
        if level < nearest_copy.0 {
            nearest_copy = (level, c);
        }
    }
    let single = {
        let m = Mesh {
            positions: positions[..3].to_vec(),
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            polygon_edges: Vec::new(),
        };
        fiatlux::reference::render(&scr.scene_with(m, flat_material()), w, h).unwrap()
    };
    let mesh = Mesh {
        normals: vec![Vec3::Z; positions.len()],
        positions,
        triangles,
        polygon_edges: Vec::new(),
    };
    let s = scr.scene_with(mesh, flat_material());
    let built = t.elapsed().as_secs_f64();
    let mut gpu = gpu();
    let t = Instant::now();
    let result = gpu.render(&s, w, h);
    let elapsed = t.elapsed().as_secs_f64();
    let case = "density bins beyond one binding";
    match result {
        Err(e) => {
            say(
                case,
                format!(
                    "{copies} stacked row-long slivers at {w}x{h} (build {built:.1} s): GPU \
                     refused with a clear error after {elapsed:.1} s: {e}"
                ),
            );
            assert!(
                e.to_string().contains("storage buffer"),
                "unclear error: {e}"
            );
        }
        Ok(f) => {
            let mut wrong = 0;
            for (g, c) in f.triangle.iter().zip(&single.triangle) {
                let want = if *c == NO_TRIANGLE {
                    NO_TRIANGLE
                } else {
                    nearest_copy.1
                };
                wrong += (*g != want) as usize;
            }
            say(
                case,
                format!(
                    "{copies} stacked row-long slivers at {w}x{h}: rendered, {} bin entries, \
                     {} px covered, {wrong} px wrong; {elapsed:.1} s",
                    f.stats.bin_entries,
                    covered(&single)
                ),
            );
            assert_eq!(wrong, 0);
        }
    }
}

// ------------------------------------------------------------------------------------------
// 5. Depth
// ------------------------------------------------------------------------------------------

/// Coplanar duplicates: exactly equal depths go to the smaller id, on every run.
#[test]
fn depth_coplanar_duplicates() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let scr = Screen::new(w, h);
    let tilted = [
        Vec3::new(-1.0, -0.8, -0.3),
        Vec3::new(1.1, -0.6, 0.2),
        Vec3::new(0.1, 0.9, -0.6),
    ];
    let mut out = Vec::new();
    // (1) The same triangle twice, three ways: shared indices, copied vertices, two objects.
    // (case, scene, which ids may win the contested pixels)
    type Case = (&'static str, Scene, Box<dyn Fn(u32) -> bool>);
    let mut scenes: Vec<Case> = Vec::new();
    let m = Mesh::from_triangles(tilted.to_vec(), vec![[0, 1, 2], [0, 1, 2]]).unwrap();
    scenes.push((
        "same indices twice",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t == 0),
    ));
    let mut p = tilted.to_vec();
    p.extend(tilted);
    let m = Mesh::from_triangles(p, vec![[0, 1, 2], [3, 4, 5]]).unwrap();
    scenes.push((
        "copied vertices",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t == 0),
    ));
    let mut s2 = scr.scene();
    let mat = s2.add_material(flat_material());
    let one = Mesh::from_triangles(tilted.to_vec(), vec![[0, 1, 2]]).unwrap();
    s2.add_object(one.clone(), Mat4::IDENTITY, mat);
    s2.add_object(one, Mat4::IDENTITY, mat);
    scenes.push(("two objects", s2, Box::new(|t| t == 0)));
    // (2) Two overlapping coplanar quads parallel to the screen: equal depths everywhere, so
    // the first quad (ids 0, 1) must win the whole overlap.
    let quad = |x0: f64, y0: f64, x1: f64, y1: f64| [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
    let mut pts = quad(20.3, 20.7, 200.1, 150.6).to_vec();
    pts.extend(quad(100.4, 60.2, 300.9, 220.8));
    let tris = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
    let m = scr.mesh(&pts, &tris, -0.3);
    // Where the first quad alone covers, its ids must win.
    let mut first_only = m.clone();
    first_only.triangles.truncate(2);
    let first_mask = fiatlux::reference::render(&scr.scene_with(first_only, flat_material()), w, h)
        .unwrap()
        .triangle;
    scenes.push((
        "screen-parallel quads",
        scr.scene_with(m, flat_material()),
        Box::new(|t| t <= 1),
    ));
    for (name, s, ok) in &scenes {
        let r = diff(
            &mut gpu,
            &format!("coplanar_{}", name.replace(' ', "_")),
            s,
            w,
            h,
            true,
        );
        let contested = |i: usize| *name != "screen-parallel quads" || first_mask[i] != NO_TRIANGLE;
        let losers = r
            .got
            .triangle
            .iter()
            .enumerate()
            .filter(|&(i, &t)| t != NO_TRIANGLE && contested(i) && !ok(t))
            .count();
        let first = fingerprint(&r.got);
        let mut same = 0;
        for _ in 0..10 {
            same += (fingerprint(&gpu.render(s, w, h).unwrap()) == first) as usize;
        }
        out.push(format!(
            "{name}: {} px, {losers} px won by the larger id, {same}/10 runs identical",
            covered(&r.got)
        ));
        assert_eq!(losers, 0, "{name}");
        assert_eq!(same, 10, "{name}");
    }
    // (3) Overlapping coplanar quads on a tilted plane: their depths come from different
    // vertices, so they differ by rounding and the contract promises no winner; report the
    // share that the smaller id wins, require determinism and agreement up to ties.
    let plane = |x: f64, y: f64| (x * 0.5, y * 0.4, (-0.2 + 0.3 * x - 0.2 * y) as f32);
    let q = |x0: f64, y0: f64, x1: f64, y1: f64| {
        [(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| {
            let (a, b, z) = plane(x, y);
            Vec3::new(a as f32, b as f32, z)
        })
    };
    let mut p = q(-1.5, -1.2, 0.6, 0.9).to_vec();
    p.extend(q(-0.7, -0.5, 1.6, 1.4));
    let m = Mesh::from_triangles(p, tris.to_vec()).unwrap();
    let s = scr.scene_with(m, flat_material());
    let r = diff(&mut gpu, "coplanar_tilted_quads", &s, w, h, false);
    let first = fingerprint(&r.got);
    let mut same = 0;
    for _ in 0..10 {
        same += (fingerprint(&gpu.render(&s, w, h).unwrap()) == first) as usize;
    }
    let in_first: usize = r.got.triangle.iter().filter(|&&t| t <= 1).count();
    out.push(format!(
        "tilted quads: {} px, first quad {in_first} px, {} tie px, {same}/10 runs identical",
        covered(&r.got),
        r.a.tie_px
    ));
    assert_eq!(same, 10);
    say(
        "depth coplanar duplicates",
        format!(
            "{w}x{h}: {}; {:.1} s",
            out.join("; "),
            t.elapsed().as_secs_f64()
        ),
    );
}

/// near = 1e-3, far = 1e5: interpenetrating spheres from 1e-2 to 1e4 units away.
#[test]
fn depth_near_1e_3_far_1e5() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let camera = Camera {
        eye: Vec3::ZERO,
        target: Vec3::new(0.0, 0.0, -1.0),
        up: Vec3::Y,
        fov_y: 60f32.to_radians(),
        near: 1e-3,
        far: 1e5,
    };
    let mut s = lit(camera);
    s.lights[0] = Light::point(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::ONE,
        Vec3::new(1.0, 0.0, 0.0),
    );
    let a = s.add_material(Material::plastic(Vec3::new(0.9, 0.3, 0.2)));
    let b = s.add_material(Material::plastic(Vec3::new(0.2, 0.5, 0.9)));
    let sphere = procedural::icosphere(1.0, 3);
    for (i, d) in [0.01f32, 1.0, 100.0, 1e4].iter().enumerate() {
        let x = (i as f32 - 1.5) * 0.5 * d;
        let at = |dx: f32, r: f32| {
            Mat4::from_translation(Vec3::new(x + dx * d, 0.0, -d))
                * Mat4::from_scale(Vec3::splat(r * d))
        };
        s.add_object(sphere.clone(), at(-0.06, 0.15), a);
        s.add_object(sphere.clone(), at(0.06, 0.13), b);
    }
    // A wall just before the far plane.
    s.add_object(
        procedural::plane(2e5, 2e5, 1),
        Mat4::from_translation(Vec3::new(0.0, 0.0, -9e4))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        b,
    );
    let r = diff(&mut gpu, "near_1e-3_far_1e5", &s, w, h, false);
    say(
        "depth near 1e-3 far 1e5",
        format!(
            "{w}x{h}, sphere pairs at 0.01, 1, 100, 1e4: {} px covered, {}; {:.1} s",
            covered(&r.got),
            r.a,
            t.elapsed().as_secs_f64()
        ),
    );
}

/// Planes crossing at 30, 1 and 0.01 degrees: the intersection lines are depth ties.
#[test]
fn depth_interpenetrating_planes() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let mut out = Vec::new();
    for (i, deg) in [30f32, 1.0, 0.01].iter().enumerate() {
        let mut s = lit(Camera::default());
        let a = s.add_material(two_sided(Material::plastic(Vec3::new(0.2, 0.8, 0.3))));
        let b = s.add_material(two_sided(Material::metal(Vec3::new(0.9, 0.7, 0.3))));
        let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let half = deg.to_radians() * 0.5;
        s.add_object(
            procedural::plane(3.0, 3.0, 4),
            Mat4::from_rotation_y(half) * facing,
            a,
        );
        s.add_object(
            procedural::plane(3.0, 3.0, 5),
            Mat4::from_rotation_y(-half) * facing,
            b,
        );
        let r = diff(&mut gpu, &format!("interpenetrating_{i}"), &s, w, h, false);
        out.push(format!(
            "{deg} deg: {} px, {} tie px, visibility {} px",
            covered(&r.got),
            r.a.tie_px,
            r.a.visibility_px
        ));
    }
    say(
        "depth interpenetrating planes",
        format!(
            "{w}x{h}: {}; {:.1} s",
            out.join(", "),
            t.elapsed().as_secs_f64()
        ),
    );
}

// ------------------------------------------------------------------------------------------
// 6. Degenerate input
// ------------------------------------------------------------------------------------------

/// What both renderers do with a scene: Ok(the compared renders) when it is valid, or
/// Err(message) when validation, the GPU and the reference all refuse it with that message.
fn render_or_refuse(
    gpu: &mut GpuRenderer,
    name: &str,
    s: &Scene,
    w: u32,
    h: u32,
) -> Result<Both, String> {
    match s.validate() {
        Ok(()) => Ok(diff(gpu, name, s, w, h, false)),
        Err(v) => {
            let g = gpu
                .render(s, w, h)
                .err()
                .unwrap_or_else(|| panic!("{name}: the GPU rendered a scene validate() refuses"));
            let c = fiatlux::reference::render(s, w, h)
                .err()
                .unwrap_or_else(|| {
                    panic!("{name}: the reference rendered a scene validate() refuses")
                });
            assert_eq!(g.to_string(), v.to_string(), "{name}");
            assert_eq!(c.to_string(), v.to_string(), "{name}");
            Err(v.to_string())
        }
    }
}

fn triangle_mesh() -> Mesh {
    Mesh::from_triangles(
        vec![
            Vec3::new(-1.0, -0.8, 0.0),
            Vec3::new(1.0, -0.7, 0.0),
            Vec3::new(0.1, 0.9, 0.0),
            Vec3::new(0.5, 0.5, 0.2),
        ],
        vec![[0, 1, 2], [1, 3, 2]],
    )
    .unwrap()
}

/// NaN, Inf and huge values in positions and normals, zero-length and non-unit normals.
#[test]
fn degenerate_non_finite_positions_and_normals() {
    let mut gpu = gpu();
    let (w, h) = (64, 48);
    type Edit = (&'static str, Box<dyn Fn(&mut Mesh)>);
    let mut edits: Vec<Edit> = vec![
        ("NaN position", Box::new(|m| m.positions[1].x = f32::NAN)),
        (
            "+Inf position",
            Box::new(|m| m.positions[2].y = f32::INFINITY),
        ),
        (
            "-Inf position",
            Box::new(|m| m.positions[0].z = f32::NEG_INFINITY),
        ),
        (
            "NaN normal",
            Box::new(|m| m.normals[1] = Vec3::new(f32::NAN, 0.0, 1.0)),
        ),
        (
            "Inf normal",
            Box::new(|m| m.normals[2] = Vec3::new(0.0, f32::INFINITY, 0.0)),
        ),
        (
            "zero-length normal",
            Box::new(|m| m.normals[0] = Vec3::ZERO),
        ),
        (
            "normal of length 2",
            Box::new(|m| m.normals[0] = Vec3::new(0.0, 0.0, 2.0)),
        ),
        ("index u32::MAX", Box::new(|m| m.triangles[1][2] = u32::MAX)),
        (
            "fewer normals than positions",
            Box::new(|m| {
                m.normals.pop();
            }),
        ),
    ];
    // Finite but overflowing in clip space: renderable, the triangles using it are dropped.
    edits.push((
        "position 3.4e38 (f32::MAX)",
        Box::new(|m| m.positions[3] = Vec3::splat(f32::MAX)),
    ));
    edits.push((
        "position 1e30",
        Box::new(|m| m.positions[3] = Vec3::new(1e30, -1e30, 0.0)),
    ));
    for (i, (name, edit)) in edits.iter().enumerate() {
        let mut mesh = triangle_mesh();
        edit(&mut mesh);
        let mesh_check = mesh.validate();
        let mut s = lit(Camera::default());
        let m = s.add_material(two_sided(Material::default()));
        s.add_object(mesh, Mat4::IDENTITY, m);
        match render_or_refuse(&mut gpu, &format!("nonfinite_{i}"), &s, w, h) {
            Ok(r) => {
                assert!(mesh_check.is_ok());
                say(
                    &format!("degenerate {name}"),
                    format!("rendered, {} px, {}", covered(&r.got), r.a),
                );
            }
            Err(e) => {
                let m =
                    mesh_check.expect_err("Scene::validate refused but Mesh::validate accepted");
                assert!(
                    e.contains("object 0")
                        && (e.contains("vertex")
                            || e.contains("triangle")
                            || e.contains("normals")),
                    "{e}"
                );
                say(
                    &format!("degenerate {name}"),
                    format!("refused by Mesh::validate, Scene::validate, GPU and CPU: {m}"),
                );
            }
        }
    }
    // Mesh::from_triangles refuses non-finite positions up front.
    let e =
        Mesh::from_triangles(vec![Vec3::ZERO, Vec3::NAN, Vec3::Y], vec![[0, 1, 2]]).unwrap_err();
    say(
        "degenerate NaN via Mesh::from_triangles",
        format!("refused: {e}"),
    );
}

/// Zero-area triangles and repeated indices beside one real triangle: drawn as nothing.
#[test]
fn degenerate_zero_area_and_repeated_indices() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let positions = vec![
        Vec3::new(-1.0, -0.8, 0.0),
        Vec3::new(1.0, -0.7, 0.0),
        Vec3::new(0.1, 0.9, 0.0),
        // Collinear.
        Vec3::new(-1.0, 0.0, 0.5),
        Vec3::new(0.0, 0.5, 0.5),
        Vec3::new(1.0, 1.0, 0.5),
        // All three equal.
        Vec3::new(0.2, 0.2, 0.6),
        Vec3::new(0.2, 0.2, 0.6),
        Vec3::new(0.2, 0.2, 0.6),
    ];
    let triangles = vec![
        [0, 1, 2],
        [3, 4, 5],
        [6, 7, 8],
        [0, 0, 1],
        [1, 2, 1],
        [2, 2, 2],
        [4, 4, 4],
    ];
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        triangles,
        polygon_edges: Vec::new(),
    };
    mesh.compute_vertex_normals();
    let mut s = lit(Camera::default());
    let m = s.add_material(two_sided(Material::plastic(Vec3::new(0.5, 0.7, 0.2))));
    s.add_object(mesh, Mat4::IDENTITY, m);
    let r = render_or_refuse(&mut gpu, "zero_area", &s, w, h)
        .expect("zero-area triangles are valid input");
    let stray = r
        .got
        .triangle
        .iter()
        .filter(|&&t| t != NO_TRIANGLE && t != 0)
        .count();
    say(
        "degenerate zero-area / repeated indices",
        format!("6 degenerate + 1 real triangle: rendered, {} drawn, {} px all from the real one ({stray} stray), {}", r.got.stats.triangles_drawn, covered(&r.got), r.a),
    );
    assert_eq!(stray, 0);
}

/// An empty mesh is refused; a scene without objects renders the background.
#[test]
fn degenerate_empty_mesh_and_scene() {
    let mut gpu = gpu();
    let (w, h) = (32, 24);
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::default());
    s.add_object(Mesh::default(), Mat4::IDENTITY, m);
    let e = render_or_refuse(&mut gpu, "empty_mesh", &s, w, h)
        .err()
        .expect("an empty mesh is refused");
    say("degenerate empty mesh", format!("refused: {e}"));
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::default());
    s.add_object(
        Mesh {
            positions: vec![Vec3::ZERO; 3],
            normals: vec![Vec3::Z; 3],
            triangles: vec![],
            polygon_edges: Vec::new(),
        },
        Mat4::IDENTITY,
        m,
    );
    let e = render_or_refuse(&mut gpu, "no_triangles", &s, w, h)
        .err()
        .expect("a mesh without triangles is refused");
    say(
        "degenerate mesh with vertices but no triangles",
        format!("refused: {e}"),
    );
    let s = lit(Camera::default());
    let r = render_or_refuse(&mut gpu, "no_objects", &s, w, h).expect("an empty scene renders");
    assert_eq!(covered(&r.got), 0);
    say(
        "degenerate scene without objects",
        format!("rendered background only, {}", r.a),
    );
}

/// Scene-level parameters that make no picture: refused with a message naming the cause.
#[test]
fn degenerate_scene_parameters_refused() {
    let mut gpu = gpu();
    let base = || {
        let mut s = lit(Camera::default());
        let m = s.add_material(Material::default());
        s.add_object(triangle_mesh(), Mat4::IDENTITY, m);
        s
    };
    type Edit = (&'static str, Box<dyn Fn(&mut Scene)>);
    let edits: Vec<Edit> = vec![
        (
            "singular transform (scale 0)",
            Box::new(|s| s.objects[0].transform = Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0))),
        ),
        (
            "NaN transform",
            Box::new(|s| s.objects[0].transform.x_axis.x = f32::NAN),
        ),
        (
            "material index out of range",
            Box::new(|s| s.objects[0].material = 7),
        ),
        (
            "NaN light position",
            Box::new(|s| s.lights[0] = Light::point(Vec3::NAN, Vec3::ONE, Vec3::X)),
        ),
        (
            "attenuation all zero",
            Box::new(|s| s.lights[0] = Light::point(Vec3::Y, Vec3::ONE, Vec3::ZERO)),
        ),
        (
            "negative attenuation",
            Box::new(|s| s.lights[0] = Light::point(Vec3::Y, Vec3::ONE, Vec3::new(1.0, -1.0, 0.0))),
        ),
        (
            "negative shininess",
            Box::new(|s| s.materials[0].shininess = -1.0),
        ),
        (
            "NaN coefficient",
            Box::new(|s| s.materials[0].diffuse.y = f32::NAN),
        ),
        (
            "eye == target",
            Box::new(|s| s.camera.target = s.camera.eye),
        ),
        ("up parallel to view", Box::new(|s| s.camera.up = Vec3::Z)),
        ("near = 0", Box::new(|s| s.camera.near = 0.0)),
        ("far < near", Box::new(|s| s.camera.far = 0.01)),
        (
            "fov 180 degrees",
            Box::new(|s| s.camera.fov_y = std::f32::consts::PI),
        ),
        ("NaN ambient", Box::new(|s| s.ambient.x = f32::NAN)),
    ];
    let mut out = Vec::new();
    for (i, (name, edit)) in edits.iter().enumerate() {
        let mut s = base();
        edit(&mut s);
        let e = render_or_refuse(&mut gpu, &format!("scene_param_{i}"), &s, 32, 24)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        out.push(format!("{name} -> {e}"));
    }
    say(
        "degenerate scene parameters",
        format!(
            "{} refused by validate, GPU and CPU: {}",
            out.len(),
            out.join(" | ")
        ),
    );
}

/// A point light exactly on a lit plane, with a = 0: f_att = 1/d^2 is infinite at the light
/// and N.L is 0 along the plane; no NaN may reach the image.
#[test]
fn degenerate_light_on_surface_without_constant_attenuation() {
    let mut gpu = gpu();
    // Odd size: the centre pixel's ray goes exactly through the origin, a vertex.
    let (w, h) = (33, 33);
    let scr = Screen::new(w, h);
    let pts = [
        (16.5, 16.5),
        (0.0, 0.0),
        (33.0, 0.0),
        (33.0, 33.0),
        (0.0, 33.0),
    ];
    // Counter-clockwise on screen: front-facing for the one-sided material.
    let tris = [[0, 2, 1], [0, 3, 2], [0, 4, 3], [0, 1, 4]];
    let mesh = scr.mesh(&pts, &tris, 0.0);
    let centre = mesh.positions[0];
    let mut out = Vec::new();
    for (name, light) in [
        ("at a vertex on the plane", centre),
        ("on the plane between vertices", scr.at(9.5, 20.5, 0.0)),
        ("1e-6 above the plane", centre + Vec3::new(0.0, 0.0, 1e-6)),
    ] {
        let mut s = scr.scene_with(mesh.clone(), Material::plastic(Vec3::new(0.9, 0.8, 0.7)));
        s.lights = vec![Light::point(light, Vec3::ONE, Vec3::new(0.0, 0.0, 1.0))];
        let r = diff(
            &mut gpu,
            &format!("light_on_surface_{}", name.split(' ').next().unwrap()),
            &s,
            w,
            h,
            false,
        );
        assert_eq!(
            covered(&r.got),
            (w * h) as usize,
            "{name}: the plane covers the view"
        );
        let i = (16 * w + 16) as usize;
        let (c, g) = (
            r.want.color.as_raw()[4 * i..4 * i + 3].to_vec(),
            r.got.color.as_raw()[4 * i..4 * i + 3].to_vec(),
        );
        out.push(format!("{name}: centre px CPU {c:?} GPU {g:?}, {}", r.a));
    }
    // A light exactly on a vertex of a lit sphere.
    let sphere = procedural::uv_sphere(1.5, 48, 24);
    let mut s = lit(Camera::default());
    let m = s.add_material(Material::plastic(Vec3::new(0.9, 0.8, 0.7)));
    let vertex = sphere.positions[sphere.positions.len() / 2 + 7];
    s.add_object(sphere, Mat4::IDENTITY, m);
    s.lights[0] = Light::point(vertex, Vec3::ONE, Vec3::new(0.0, 0.0, 1.0));
    let r = diff(&mut gpu, "light_on_sphere_vertex", &s, 160, 120, false);
    out.push(format!(
        "on a sphere vertex {vertex}: {} px, {}",
        covered(&r.got),
        r.a
    ));
    say(
        "degenerate light on the surface, a = 0",
        format!("{w}x{h}: {}", out.join("; ")),
    );
}

/// Shininess 0 ((R.V)^0 = 1 even where R.V <= 0: pow(0, 0) is undefined in GLSL), 1 and 10000.
#[test]
fn degenerate_shininess_0_1_10000() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let mut out = Vec::new();
    for n in [0.0f32, 1.0, 10000.0] {
        let mut s = lit(Camera::default());
        let m = s.add_material(Material::new(
            "shiny",
            Vec3::splat(0.1),
            Vec3::new(0.5, 0.3, 0.2),
            Vec3::splat(0.6),
            n,
        ));
        s.add_object(procedural::uv_sphere(1.5, 48, 24), Mat4::IDENTITY, m);
        let r = diff(&mut gpu, &format!("shininess_{n}"), &s, w, h, false);
        out.push(format!("n = {n}: {}", r.a));
    }
    say(
        "degenerate shininess",
        format!("{w}x{h} sphere: {}", out.join("; ")),
    );
}

/// Coefficients outside [0, 1] are accepted; the result is clamped per channel.
#[test]
fn degenerate_coefficients_outside_unit_range() {
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let mut out = Vec::new();
    for (name, k) in [
        ("2.0", Vec3::splat(2.0)),
        ("-1.0", Vec3::splat(-1.0)),
        ("mixed", Vec3::new(2.0, -1.0, 0.5)),
    ] {
        let mut s = lit(Camera::default());
        let m = s.add_material(Material::new(name, k, k, k, 16.0));
        s.add_object(procedural::uv_sphere(1.5, 48, 24), Mat4::IDENTITY, m);
        let v = s.validate();
        let r = diff(&mut gpu, &format!("coefficients_{name}"), &s, w, h, false);
        out.push(format!(
            "{name}: validate {}, {}",
            if v.is_ok() { "accepts" } else { "refuses" },
            r.a
        ));
    }
    say(
        "degenerate coefficients outside [0,1]",
        format!("{w}x{h}: {}", out.join("; ")),
    );
}

// ------------------------------------------------------------------------------------------
// 7. Malformed files
// ------------------------------------------------------------------------------------------

/// Bad OBJ files: an error that names the file and the line (or a warning with the line when
/// the file still loads); never a panic.  Files that load are rendered on both backends.
#[test]
fn malformed_obj_files() {
    let dir = tmp_dir("malformed");
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let mut garbage = Vec::new();
    let mut rng = Rng(0xbad);
    for _ in 0..4096 {
        garbage.push(rng.next() as u8);
    }
    // (file name, contents, Some(line) expected in the message, whether it should load).
    let files: Vec<(&str, Vec<u8>, Option<usize>, bool)> = vec![
        (
            "truncated_face.obj",
            format!("{quad}f 1 2 3\nf 1 3").into_bytes(),
            Some(6),
            true,
        ),
        (
            "truncated_number.obj",
            format!("{quad}f 1 2 3\nv 1.0 2").into_bytes(),
            Some(6),
            true,
        ),
        (
            "truncated_before_faces.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1".to_vec(),
            None,
            false,
        ),
        (
            "index_positive.obj",
            format!("{quad}f 1 2 3\nf 1 2 99\n").into_bytes(),
            Some(6),
            false,
        ),
        (
            "index_negative.obj",
            format!("{quad}f -1 -2 -3\nf -1 -2 -99\n").into_bytes(),
            Some(6),
            false,
        ),
        (
            "index_zero.obj",
            format!("{quad}f 0 1 2\n").into_bytes(),
            Some(5),
            false,
        ),
        (
            "index_not_a_number.obj",
            format!("{quad}f 1 x 3\n").into_bytes(),
            Some(5),
            false,
        ),
        (
            "missing_mtl.obj",
            format!("mtllib nothere.mtl\nusemtl red\n{quad}f 1 2 3\n").into_bytes(),
            None,
            true,
        ),
        (
            "nan_vertex.obj",
            format!("v nan 0 0\n{quad}f 2 3 4\n").into_bytes(),
            Some(1),
            false,
        ),
        (
            "inf_vertex.obj",
            format!("{quad}v 1e39 0 0\nf 1 2 3\n").into_bytes(),
            Some(5),
            false,
        ),
        ("binary_garbage.obj", garbage.clone(), Some(1), false),
        (
            "invalid_utf8.obj",
            [quad.as_bytes(), b"f 1 2 3\n# \xff\xfe\xfd\n"].concat(),
            Some(6),
            false,
        ),
        ("empty.obj", Vec::new(), None, false),
        (
            "only_comments.obj",
            b"# nothing\n\n# here\n".to_vec(),
            None,
            false,
        ),
    ];
    let mut out = Vec::new();
    let mut gpu = gpu();
    for (name, contents, line, loads) in &files {
        let path = dir.join(name);
        std::fs::write(&path, contents).unwrap();
        let shown = path.display().to_string();
        match Scene::from_obj(&path, 4.0 / 3.0) {
            Ok((scene, warnings)) => {
                assert!(
                    *loads,
                    "{name} loaded but should not have: warnings {warnings:?}"
                );
                let w = warnings.join(" / ");
                if let Some(l) = line {
                    assert!(
                        w.contains(&format!("line {l}")),
                        "{name}: warning without line {l}: {w}"
                    );
                }
                if *name == "missing_mtl.obj" {
                    assert!(
                        w.contains("nothere.mtl"),
                        "{name}: the warning does not name the MTL file: {w}"
                    );
                }
                assert!(!warnings.is_empty(), "{name}: loaded without a warning");
                let r = diff(&mut gpu, &format!("obj_{name}"), &scene, 64, 48, false);
                out.push(format!(
                    "{name}: loads with warning ({} the OBJ path) \"{w}\", renders {} px, GPU == CPU",
                    if w.contains(&shown) { "names" } else { "does not name" },
                    covered(&r.got)
                ));
            }
            Err(e) => {
                let e = e.to_string();
                assert!(!*loads, "{name} should load: {e}");
                assert!(
                    e.contains(&shown),
                    "{name}: the error does not name the file: {e}"
                );
                if let Some(l) = line {
                    assert!(
                        e.contains(&format!("line {l}")),
                        "{name}: the error does not name line {l}: {e}"
                    );
                }
                out.push(format!("{name}: error \"{}\"", e.replace(&shown, "<path>")));
            }
        }
    }
    // An MTL file full of garbage next to a valid OBJ: a warning naming it.
    std::fs::write(dir.join("garbage.mtl"), &garbage).unwrap();
    let path = dir.join("garbage_mtl.obj");
    std::fs::write(
        &path,
        format!("mtllib garbage.mtl\nusemtl a\n{quad}f 1 2 3\n"),
    )
    .unwrap();
    let (_, warnings) = Scene::from_obj(&path, 1.0).expect("a broken MTL is only a warning");
    let w = warnings.join(" / ");
    assert!(w.contains("garbage.mtl"), "{w}");
    out.push(format!("garbage_mtl.obj: loads with warning \"{w}\""));
    // A file that does not exist.
    let missing = dir.join("does_not_exist.obj");
    let e = Scene::from_obj(&missing, 1.0).unwrap_err().to_string();
    assert!(e.contains(&missing.display().to_string()), "{e}");
    out.push(format!(
        "does_not_exist.obj: error \"{}\"",
        e.replace(&missing.display().to_string(), "<path>")
    ));
    for line in &out {
        say("malformed", line);
    }
}

/// The warnings of an OBJ that loads despite a problem should name the file, as its errors
/// do: a user loading several files (or reading a log) cannot otherwise tell which one is cut
/// off.  The CLI prints them as they come, `warning: line 6: ...`.
#[test]
fn malformed_obj_warnings_name_the_file() {
    let dir = tmp_dir("warnings");
    let quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    let mut out = Vec::new();
    let mut unnamed = 0;
    for (name, text) in [
        ("cut_face.obj", format!("{quad}f 1 2 3\nf 1 3")),
        ("cut_vertex.obj", format!("{quad}f 1 2 3\nv 1.0 2")),
        ("polyline.obj", format!("{quad}f 1 2 3\nl 1 2 3\n")),
        ("short_face.obj", format!("{quad}f 1 2 3\nf 1 2\n")),
        (
            "unknown_material.obj",
            format!("{quad}usemtl nothing\nf 1 2 3\n"),
        ),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let (_, warnings) = Scene::from_obj(&path, 1.0).unwrap();
        assert!(!warnings.is_empty(), "{name}: no warning");
        let shown = path.display().to_string();
        let named = warnings
            .iter()
            .all(|w| w.contains(&shown) || w.contains(name));
        unnamed += !named as usize;
        out.push(format!(
            "{name}: {} \"{}\"",
            if named {
                "names the file"
            } else {
                "does NOT name the file"
            },
            warnings.join(" / ")
        ));
    }
    say("malformed warnings name the file", out.join("; "));
    assert_eq!(unnamed, 0, "warnings without the file name: {out:?}");
}

// ------------------------------------------------------------------------------------------
// 8. Determinism
// ------------------------------------------------------------------------------------------

/// Ten renders of a scene full of ties (coplanar overlaps, interpenetration, a soup) by one
/// renderer are byte-identical: colour, triangle ids and depth bits.
#[test]
fn determinism_ten_runs() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (320, 240);
    let mut s = Scene::default_scene();
    let m = s.add_material(two_sided(Material::plastic(Vec3::new(0.3, 0.6, 0.9))));
    s.add_object(
        procedural::triangle_soup(3000, 11, 3.0, 0.3),
        Mat4::IDENTITY,
        m,
    );
    let facing = Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2);
    s.add_object(procedural::plane(3.0, 3.0, 3), facing, m);
    s.add_object(procedural::plane(3.0, 3.0, 4), facing, m);
    let first = gpu.render(&s, w, h).unwrap();
    let fp = fingerprint(&first);
    let mut same = 1;
    for _ in 1..10 {
        same += (fingerprint(&gpu.render(&s, w, h).unwrap()) == fp) as usize;
    }
    say(
        "determinism 10 runs",
        format!(
            "{w}x{h}, {} triangles, {} px covered: {same}/10 byte-identical; {:.1} s",
            s.triangle_count(),
            covered(&first),
            t.elapsed().as_secs_f64()
        ),
    );
    assert_eq!(same, 10);
}

/// lavapipe's thread count changes how invocations interleave, never the image: the CLI run
/// with LP_NUM_THREADS = 1, 2 and 4 writes identical pixels, equal to this process's render.
#[test]
fn determinism_across_lp_num_threads() {
    let t = Instant::now();
    let dir = tmp_dir("threads");
    let mut images = Vec::new();
    for threads in [1, 2, 4] {
        let out = dir.join(format!("default-{threads}.png"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_fiatlux"))
            .args([
                "render",
                "--backend",
                "gpu",
                "--width",
                "320",
                "--height",
                "240",
                "--out",
            ])
            .arg(&out)
            .env("LP_NUM_THREADS", threads.to_string())
            .env("FIATLUX_VALIDATE", "1")
            .output()
            .expect("run the fiatlux binary");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "LP_NUM_THREADS={threads}: {stderr}");
        images.push(image::open(&out).unwrap().to_rgba8());
    }
    let here = gpu().render(&Scene::default_scene(), 320, 240).unwrap();
    let same = images
        .iter()
        .filter(|i| i.as_raw() == images[0].as_raw())
        .count();
    let as_here = images[0].as_raw() == here.color.as_raw();
    say(
        "determinism LP_NUM_THREADS 1/2/4",
        format!("CLI 320x240 default scene: {same}/3 identical to LP_NUM_THREADS=1, {} to the in-process render; {:.1} s", if as_here { "equal" } else { "NOT equal" }, t.elapsed().as_secs_f64()),
    );
    assert_eq!(same, 3);
    assert!(as_here);
}

// ------------------------------------------------------------------------------------------
// 9. Property tests
// ------------------------------------------------------------------------------------------

/// Seeded random soups: triangles of random size (some huge), some through the near plane or
/// behind the eye, random winding, one-sided and two-sided materials.
#[test]
fn property_random_soups() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (160, 120);
    let (mut tris, mut drawn, mut px, mut ties, mut max_colour) = (0, 0, 0, 0, 0);
    let seeds = 30;
    for seed in 0..seeds {
        let mut rng = Rng(seed);
        let mut s = lit(Camera::default());
        let one = s.add_material(Material::plastic(Vec3::new(0.8, 0.4, 0.2)));
        let two = s.add_material(two_sided(Material::metal(Vec3::new(0.3, 0.6, 0.9))));
        for material in [one, two] {
            let mut positions = Vec::new();
            let mut triangles = Vec::new();
            for i in 0..25u32 {
                let size = match rng.below(10) {
                    0 => rng.range(100.0, 1e5),
                    1 | 2 => rng.range(2.0, 20.0),
                    3 => rng.range(1e-3, 0.05),
                    _ => rng.range(0.1, 2.0),
                };
                // Centres around the view, some at or behind the eye (z = 5).
                let c = Vec3::new(
                    rng.range(-3.0, 3.0) as f32,
                    rng.range(-2.5, 2.5) as f32,
                    rng.range(-6.0, 6.0) as f32,
                );
                for _ in 0..3 {
                    let d = Vec3::new(
                        rng.range(-1.0, 1.0) as f32,
                        rng.range(-1.0, 1.0) as f32,
                        rng.range(-1.0, 1.0) as f32,
                    );
                    positions.push(c + d * size as f32);
                }
                triangles.push(if rng.chance(0.5) {
                    [3 * i, 3 * i + 1, 3 * i + 2]
                } else {
                    [3 * i, 3 * i + 2, 3 * i + 1]
                });
            }
            let mesh = Mesh::from_triangles(positions, triangles).unwrap();
            s.add_object(mesh, Mat4::IDENTITY, material);
        }
        let r = diff(&mut gpu, &format!("soup_{seed}"), &s, w, h, false);
        tris += s.triangle_count();
        drawn += r.got.stats.triangles_drawn;
        px += covered(&r.got);
        ties += r.a.tie_px;
        max_colour = max_colour.max(r.a.max_abs);
    }
    say(
        "property random soups",
        format!("{seeds} seeds at {w}x{h}: {tris} triangles, {drawn} drawn after clipping, {px} px covered, coverage identical, {ties} tie px, colour max {max_colour}/255; {:.1} s", t.elapsed().as_secs_f64()),
    );
}

/// Seeded random convex quads at random sub-pixel positions (a third of the vertices exactly
/// on pixel centres), split along a random diagonal: the two halves never overlap and leave
/// nothing out.
#[test]
fn property_random_shared_edges() {
    let t = Instant::now();
    let mut gpu = gpu();
    let (w, h) = (24, 24);
    let scr = Screen::new(w, h);
    let (mut pairs, mut px) = (0, 0);
    for seed in 0..30u64 {
        let mut rng = Rng(1000 + seed);
        // A convex quad: four angles around a centre, sorted, at random radii.
        let (cx, cy) = (rng.range(8.0, 16.0), rng.range(8.0, 16.0));
        let mut angles: Vec<f64> = (0..4)
            .map(|k| k as f64 * TAU / 4.0 + rng.range(-0.5, 0.5))
            .collect();
        angles.sort_by(f64::total_cmp);
        let pts: Vec<(f64, f64)> = angles
            .iter()
            .map(|a| {
                let r = rng.range(4.0, 8.0);
                let p = (cx + r * a.cos(), cy + r * a.sin());
                if rng.chance(0.33) {
                    (p.0.floor() + 0.5, p.1.floor() + 0.5)
                } else {
                    p
                }
            })
            .collect();
        let convex = (0..4).all(|i| {
            let (a, b, c) = (pts[i], pts[(i + 1) % 4], pts[(i + 2) % 4]);
            (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) > 0.5
        });
        if !convex {
            continue;
        }
        let d = rng.below(2) as u32;
        let tris = [[d, d + 1, (d + 2) % 4], [d, (d + 2) % 4, (d + 3) % 4]];
        let z = rng.range(-0.5, 0.3) as f32;
        let scene_of = |t: &[[u32; 3]]| scr.scene_with(scr.mesh(&pts, t, z), flat_material());
        let p = partition(
            &mut gpu,
            &format!("random_shared_edge_{seed}"),
            &scene_of,
            &[vec![tris[0]], vec![tris[1]]],
            w,
            h,
        );
        assert_eq!(
            (p.overlap, p.missing, p.extra),
            (0, 0, 0),
            "seed {seed}: parts {:?} whole {}",
            p.part_px,
            p.covered
        );
        pairs += 1;
        px += p.covered;
    }
    say(
        "property random shared edges",
        format!("{pairs} convex quads at {w}x{h}: {px} px, 0 overlap, 0 missing, ids identical; {:.1} s", t.elapsed().as_secs_f64()),
    );
    assert!(pairs >= 15);
}
