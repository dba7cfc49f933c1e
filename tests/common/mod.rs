//! Shared by the integration tests: renderers with the validation layer on, the GPU-against-
//! reference check with failure images, scenes used by several files, and [`Screen`] for
//! pixel-exact geometry.  Seeded random input comes from the library's own generator,
//! `fiatlux::scene::procedural::SplitMix64`.
#![allow(dead_code)]

mod screen;

#[allow(unused_imports)] // not every test file places pixels exactly
pub use screen::Screen;

use fiatlux::compare::{self, Agreement};
use fiatlux::gpu::{Context, GpuRenderer};
use fiatlux::reference::Reference;
use fiatlux::scene::{procedural, Camera, Light, Material, Mesh, Scene};
use fiatlux::{Frame, FrameStats};
use glam::{Mat4, Vec3};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A Vulkan context with the validation layer on, whatever the environment says: any
/// validation message makes a render return an error, which fails the test.
pub fn context() -> Arc<Context> {
    Arc::new(Context::with_validation(true).expect("Vulkan with validation (run scripts/setup.sh)"))
}

/// A compute-path renderer on a [`context`] of its own.
pub fn gpu() -> GpuRenderer {
    GpuRenderer::with_context(context()).expect("GPU renderer")
}

/// Where a failing test leaves its images.
pub fn output_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("differential")
        .join(name)
}

/// Prints one line on stderr with one write, after a line break, so that the test harness's
/// `test name ... ok` (stdout, from other threads) cannot land inside it.
pub fn say(line: &str) {
    use std::io::Write as _;
    let _ = std::io::stderr().write_all(format!("\n{line}\n").as_bytes());
}

/// What [`check_with`] demands of the GPU frame.  Always: identical coverage, visibility equal
/// up to reported depth ties, the same frame counters as the reference.
#[derive(Clone, Copy, Debug)]
pub struct Bounds {
    /// Largest colour difference, in steps of 1/255, where the triangle agrees (255: none, for
    /// cases whose colour another test checks).
    pub max_colour: u8,
    /// The triangle-id buffers identical bit for bit, ties included (for cases built so that
    /// no depth tie can occur).
    pub exact_ids: bool,
}

impl Bounds {
    /// The project's bounds: colour within 1/255, visibility up to depth ties.
    pub const USUAL: Bounds = Bounds {
        max_colour: 1,
        exact_ids: false,
    };
    /// [`Bounds::USUAL`] with identical triangle ids.
    pub const EXACT_IDS: Bounds = Bounds {
        exact_ids: true,
        ..Bounds::USUAL
    };
    /// Identical triangle ids, colour not checked.
    pub const IDS_ONLY: Bounds = Bounds {
        max_colour: 255,
        exact_ids: true,
    };
}

/// One scene rendered by both backends, and how the frames compare.
pub struct Both {
    /// The reference set up for the scene (it judges depth ties and draws the diff image).
    pub reference: Reference,
    /// The reference's frame.
    pub want: Frame,
    /// The GPU's frame.
    pub got: Frame,
    /// `got` against `want`.
    pub agreement: Agreement,
    /// Seconds the reference took (setup and render).
    pub cpu_s: f64,
    /// Seconds the GPU render took.
    pub gpu_s: f64,
}

/// Renders `scene` with both backends and compares the frames, asserting nothing but that both
/// render it (`name` names the case in the panic).
pub fn render_both(gpu: &mut GpuRenderer, name: &str, scene: &Scene, w: u32, h: u32) -> Both {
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
    let agreement = compare::compare(&reference, &want, &got).expect("compare");
    Both {
        reference,
        want,
        got,
        agreement,
        cpu_s,
        gpu_s,
    }
}

/// The frame counters that count the contract's decisions, which both backends must agree on:
/// triangles in, drawn, culled back-facing, frustum and degenerate, clipped, pixels shaded.
fn counters(s: &FrameStats) -> [u64; 7] {
    [
        s.triangles_in,
        s.triangles_drawn,
        s.culled_backface,
        s.culled_frustum,
        s.culled_degenerate,
        s.clipped,
        s.pixels_shaded,
    ]
}

/// [`check_with`] on a renderer of its own, with [`Bounds::USUAL`].
pub fn check(name: &str, scene: &Scene, w: u32, h: u32) -> Both {
    check_with(&mut gpu(), name, scene, w, h, Bounds::USUAL)
}

/// Renders `scene` with both backends and checks the GPU frame against the reference's within
/// `bounds`, and their counters (both follow one contract, so they also count the same
/// decisions, fan triangles of clipped polygons included).  Prints one line of figures.  On
/// failure writes want/got/diff PNGs to [`output_dir`]`(name)` and panics with the figures.
pub fn check_with(
    gpu: &mut GpuRenderer,
    name: &str,
    scene: &Scene,
    w: u32,
    h: u32,
    bounds: Bounds,
) -> Both {
    let both = render_both(gpu, name, scene, w, h);
    let (want, got, a) = (&both.want, &both.got, &both.agreement);
    eprintln!(
        "{name} {w}x{h}: {} triangles, {} drawn, {} px covered: {a}",
        want.stats.triangles_in,
        got.stats.triangles_drawn,
        want.covered_pixels()
    );
    let other_ids = want.differing_ids(got);
    let (cpu, gpu) = (counters(&want.stats), counters(&got.stats));
    if !a.within(bounds.max_colour) || (bounds.exact_ids && other_ids > 0) || cpu != gpu {
        let dir = output_dir(name);
        compare::write_images(&dir, &both.reference, want, got).expect("write failure images");
        panic!(
            "{name} {w}x{h}: GPU and reference disagree ({bounds:?}): {a}; {} px differ by more \
             than 1/255; {other_ids} px with another triangle id; counters (in, drawn, back, \
             frustum, degenerate, clipped, shaded) CPU {cpu:?} GPU {gpu:?}; images in {}",
            want.colour_differences(got, 1),
            dir.display()
        );
    }
    both
}

/// The lecture scene `scenes/lecture-<step>.json` (step: wireframe, ambient, diffuse or
/// specular).
pub fn lecture(step: &str) -> Scene {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/lecture-{step}.json"));
    fiatlux::scene::file::load_scene(&path).unwrap().0
}

/// A spot light above the objects of the [`lecture`] scenes, pointing down at them.
pub fn lecture_spot(intensity: Vec3, attenuation: Vec3) -> Light {
    Light::spot(
        Vec3::new(0.0, 4.0, 2.0),
        Vec3::new(0.0, -1.0, -0.4),
        0.45,
        6.0,
        intensity,
        attenuation,
    )
}

/// The shared meshes folder beside the project, if present.
pub fn shared_mesh(relative: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/meshes")
        .join(relative);
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "skipping: {} is absent (the shared meshes live in ../shared/meshes)",
            p.display()
        );
        None
    }
}

/// A scene with `camera` and two point lights.
pub fn lit(camera: Camera) -> Scene {
    let mut s = Scene::new(camera);
    s.lights.push(Light::point(
        Vec3::new(3.0, 4.0, 5.0),
        Vec3::new(1.0, 0.9, 0.8),
        Vec3::new(1.0, 0.0, 0.01),
    ));
    s.lights.push(Light::point(
        Vec3::new(-4.0, 1.0, 3.0),
        Vec3::new(0.3, 0.4, 0.6),
        Vec3::new(1.0, 0.05, 0.0),
    ));
    s
}

/// The colours of the ball and of the floor of the lighting and wireframe scenes.
pub const BALL: Vec3 = Vec3::new(0.9, 0.3, 0.2);
pub const FLOOR: Vec3 = Vec3::new(0.6, 0.6, 0.55);

/// Adds `material`, and `mesh` made of it moved to `position`.
pub fn add_placed(s: &mut Scene, mesh: Mesh, position: Vec3, material: Material) {
    let m = s.add_material(material);
    s.add_object(mesh, Mat4::from_translation(position), m);
}

/// Adds `material` and a floor made of it under the objects of the lighting and wireframe
/// scenes: a `size` x `size` plane of 6 x 6 quads at y = -0.5.
pub fn add_floor(s: &mut Scene, size: f32, material: Material) {
    let floor = procedural::plane(size, size, 6);
    add_placed(s, floor, Vec3::new(0.0, -0.5, 0.0), material);
}

/// `m`, drawn from both sides.
pub fn two_sided(m: Material) -> Material {
    Material {
        two_sided: true,
        ..m
    }
}

/// A binary glTF container (`.glb`) of the JSON document `json` and the binary chunk `bin`,
/// each chunk padded to 4 bytes as the format requires (JSON with spaces, data with zeros).
pub fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut text = json.to_vec();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut data = bin.to_vec();
    while !data.len().is_multiple_of(4) {
        data.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + data.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&data);
    out
}
