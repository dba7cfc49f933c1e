//! `fiatlux render`: one or several views of a mesh or a scene, with their outputs beside
//! colour.

use anyhow::{bail, Context as _, Result};
use clap::{Args, ValueEnum};
use fiatlux::aov::{Aov, Format};
use fiatlux::scene::views::{self, View};
use fiatlux::scene::{Scene, Shading, Wireframe};
use fiatlux::{Backend, Frame, StageTimes};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Gpu,
    Cpu,
}

impl BackendArg {
    fn name(self) -> &'static str {
        match self {
            BackendArg::Gpu => "gpu",
            BackendArg::Cpu => "cpu",
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum FilterArg {
    /// The nearest texel of the full-resolution image.
    Nearest,
    /// Bilinear on the full-resolution image.
    Bilinear,
    /// Bilinear on the two mip levels around the pixel's footprint, blended.
    Trilinear,
    /// Up to 16 trilinear samples along the footprint's longer axis.
    Anisotropic,
}

impl FilterArg {
    fn filter(self) -> fiatlux::scene::TextureFilter {
        use fiatlux::scene::TextureFilter as F;
        match self {
            FilterArg::Nearest => F::Nearest,
            FilterArg::Bilinear => F::Bilinear,
            FilterArg::Trilinear => F::Trilinear,
            FilterArg::Anisotropic => F::Anisotropic,
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
    /// Toon (cel) shading with 4 bands.
    Toon,
    /// The metallic-roughness BRDF of glTF 2.0 (a glTF material's own model).
    Pbr,
    /// The polygon edges alone, hidden lines removed (see --wire-width, --wire-color).
    Wireframe,
}

impl ShadingArg {
    /// The surface model, `None` for the wireframe alone.
    fn surface(self) -> Option<Shading> {
        match self {
            ShadingArg::Flat => Some(Shading::Flat),
            ShadingArg::Gouraud => Some(Shading::Gouraud),
            ShadingArg::Phong => Some(Shading::Phong),
            ShadingArg::Toon => Some(Shading::Toon { bands: 4 }),
            ShadingArg::Pbr => Some(Shading::Pbr),
            ShadingArg::Wireframe => None,
        }
    }
}

/// Parses "R,G,B" with each channel in 0..1.
fn parse_rgb(s: &str) -> std::result::Result<glam::Vec3, String> {
    let c: Vec<f32> = s
        .split(',')
        .map(|v| v.trim().parse::<f32>().map_err(|e| format!("`{v}`: {e}")))
        .collect::<std::result::Result<_, _>>()?;
    match c[..] {
        [r, g, b] if c.iter().all(|v| (0.0..=1.0).contains(v)) => Ok(glam::Vec3::new(r, g, b)),
        _ => Err("expected R,G,B with each channel in 0..1".into()),
    }
}

/// What `fiatlux render` takes.  Every option without a value of its own says what its
/// absence means in `[default: ...]`, so that `--help` lists a default for each.
#[derive(Args)]
pub struct RenderArgs {
    /// OBJ or glTF 2.0 file (.gltf, .glb); without it (and without --scene) the built-in
    /// default scene is rendered.
    mesh: Option<PathBuf>,
    /// A glTF file's scene to render [default: the file's default scene]
    #[arg(long, value_name = "N", requires = "mesh")]
    gltf_scene: Option<usize>,
    /// A glTF file's camera to render from [default: its first camera; without any, the
    /// model is framed as an OBJ is]
    #[arg(long, value_name = "N", requires = "mesh")]
    camera: Option<usize>,
    /// Scene description file (JSON with // comments; see docs/scene-format.md) [default: none]
    #[arg(long, conflicts_with = "mesh")]
    scene: Option<PathBuf>,
    /// Which renderer to use.
    #[arg(long, value_enum, default_value = "gpu")]
    backend: BackendArg,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1280)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 720)]
    height: u32,
    /// Output PNG; `{}` in the name is replaced by the view's index (required with several
    /// views).
    #[arg(long, default_value = "fiatlux.png")]
    out: PathBuf,
    /// Shading model for every material; `wireframe` draws the polygon edges alone
    /// [default: each material's own, Phong unless it names one]
    #[arg(long, value_enum)]
    shading: Option<ShadingArg>,
    /// How texture maps are filtered [default: the scene file's "texture_filter", else
    /// trilinear]
    #[arg(long, value_enum)]
    texture_filter: Option<FilterArg>,
    /// Every light casts shadows (overrides the scene file's per-light "shadows")
    #[arg(long, conflicts_with = "no_shadows")]
    shadows: bool,
    /// No light casts shadows (overrides the scene file and the default scene's key light)
    #[arg(long)]
    no_shadows: bool,
    /// Side of each shadow map in texels [default: the scene file's "shadow" "map_size", else
    /// 1024]
    #[arg(long, value_name = "N")]
    shadow_map_size: Option<u32>,
    /// Side of the shadow filter's kernel in texels, odd, 1 = no filtering [default: the scene
    /// file's "shadow" "pcf", else 3]
    #[arg(long, value_name = "K")]
    shadow_pcf: Option<u32>,
    /// Draw the polygon edges, this many pixels wide, over the shaded image (or set the
    /// width of `--shading wireframe`) [default: no lines; 1 with --shading wireframe]
    #[arg(long, value_name = "PX")]
    wire_width: Option<f32>,
    /// Wireframe line colour, as R,G,B in 0..1 [default: 0.9,0.9,0.9]
    #[arg(long, value_parser = parse_rgb, value_name = "R,G,B")]
    wire_color: Option<glam::Vec3>,
    /// Samples per pixel, 1, 2, 4, 8 or 16 (multi-sample anti-aliasing at Vulkan's standard
    /// positions, box-filter resolve) [default: the scene file's "samples", else 4 for smooth
    /// edges; 1 when an output beside colour is asked for, since those are written at one
    /// sample per pixel]
    #[arg(long, value_name = "N")]
    samples: Option<u32>,
    /// Shade every sample at its own position instead of once per pixel and visible
    /// triangle [default: the scene file's "sample_shading", else off]
    #[arg(long)]
    sample_shading: bool,
    /// Frames to render and time per view (the median is reported; the GPU compiles its
    /// shaders in a warm-up first, timed on its own).
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Render N views around the vertical axis through the camera's target (a mesh: around
    /// its bounding sphere), at the same distance and elevation, the azimuth stepping by
    /// 360/N degrees; view 0 is the single view.  A mesh's light rig turns with the camera,
    /// a scene's lights stay [default: one view, or each of the scene file's "cameras"]
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    orbit: Option<u32>,
    /// Write the depth z/w: .png (16-bit grey, 0 nearest visible, 65534 farthest, 65535
    /// background) or .npy (f32, H x W) [default: not written]
    #[arg(long, value_name = "FILE")]
    depth: Option<PathBuf>,
    /// Write the world-space normals: .png (RGB8 = 0.5 + 0.5 n, background 0) or .npy (f32,
    /// H x W x 3) [default: not written]
    #[arg(long, value_name = "FILE")]
    normals: Option<PathBuf>,
    /// Write the visible triangle's id: .png (RGBA8 = the u32's little-endian bytes,
    /// background 0xFFFFFFFF) or .npy (u32, H x W) [default: not written]
    #[arg(long, value_name = "FILE")]
    ids: Option<PathBuf>,
    /// Write the visible object's index, as --ids [default: not written]
    #[arg(long, value_name = "FILE")]
    object_ids: Option<PathBuf>,
    /// Write the visible material's index, as --ids [default: not written]
    #[arg(long, value_name = "FILE")]
    material_ids: Option<PathBuf>,
    /// Print the frame times and counters of every view as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Print nothing but errors on stderr.
    #[arg(long, short)]
    quiet: bool,
}

impl RenderArgs {
    /// The requested outputs beside colour.
    fn aovs(&self) -> Vec<(Aov, &Path)> {
        let paths = [
            &self.depth,
            &self.normals,
            &self.ids,
            &self.object_ids,
            &self.material_ids,
        ];
        Aov::ALL
            .into_iter()
            .zip(paths)
            .filter_map(|(aov, p)| Some((aov, p.as_deref()?)))
            .collect()
    }
}

/// Where view `index` of an output goes: `{}` replaced by the index.
fn view_path(template: &Path, index: usize) -> PathBuf {
    match template.to_str() {
        Some(s) if s.contains("{}") => PathBuf::from(s.replace("{}", &index.to_string())),
        _ => template.to_path_buf(),
    }
}

/// Checks an output path before anything is rendered: its format, and `{}` when there are
/// several views.
fn check_output(what: &str, path: &Path, views: usize, png_only: bool) -> Result<()> {
    let format = Format::from_path(path);
    if png_only && !matches!(format, Ok(Format::Png)) {
        bail!(
            "{}: unsupported image format (the image is written as PNG: use .png)",
            path.display()
        );
    }
    format?;
    let templated = path.to_str().is_some_and(|s| s.contains("{}"));
    if views > 1 && !templated {
        bail!(
            "{views} views need `{{}}` in the {what} file name (replaced by the view's index): {}",
            path.display()
        );
    }
    Ok(())
}

/// Prints a line on stderr unless quiet, above the progress bar.
struct Log {
    quiet: bool,
    bar: ProgressBar,
}

impl Log {
    fn line(&self, text: &str) {
        if !self.quiet {
            self.bar.suspend(|| eprintln!("{text}"));
        }
    }
}

/// The scene (with its input's first view in place) and every view to render.
fn load(args: &RenderArgs, log: &Log) -> Result<(Scene, Vec<View>)> {
    let (scene, cameras, lights_follow) = if let Some(path) = &args.scene {
        let loaded = fiatlux::scene::file::load_scene_views(path)?;
        for w in &loaded.warnings {
            log.line(&format!("warning: {w}"));
        }
        (loaded.scene, loaded.cameras, false)
    } else if let Some(path) = &args.mesh {
        let aspect = args.width.max(1) as f32 / args.height.max(1) as f32;
        let gltf = fiatlux::scene::gltf::is_gltf(path);
        if !gltf && (args.gltf_scene.is_some() || args.camera.is_some()) {
            bail!(
                "--gltf-scene and --camera apply to glTF files; {} is read as OBJ",
                path.display()
            );
        }
        // The light rig a framed mesh gets turns with an orbit; a file's own lights stay.
        let (scene, warnings, rig) = if gltf {
            let options = fiatlux::scene::gltf::GltfOptions {
                scene: args.gltf_scene,
                ..Default::default()
            };
            Scene::from_gltf(path, aspect, &options, args.camera)?
        } else {
            let (scene, warnings) = Scene::from_obj(path, aspect)?;
            (scene, warnings, true)
        };
        for w in &warnings {
            log.line(&format!("warning: {w}"));
        }
        let camera = scene.camera.clone();
        (scene, vec![camera], rig)
    } else {
        let scene = Scene::default_scene();
        let camera = scene.camera.clone();
        (scene, vec![camera], false)
    };
    let views = match args.orbit {
        Some(n) if cameras.len() > 1 => bail!(
            "--orbit {n} needs a scene with one camera; {} lists {}",
            args.scene
                .as_deref()
                .unwrap_or(Path::new("the scene"))
                .display(),
            cameras.len()
        ),
        Some(n) => views::orbit(&scene, n, lights_follow),
        None => cameras.into_iter().map(View::of).collect(),
    };
    Ok((scene, views))
}

/// Applies --shading, --wire-width and --wire-color.
fn override_shading(args: &RenderArgs, scene: &mut Scene) {
    match args.shading.map(ShadingArg::surface) {
        Some(Some(model)) => {
            for m in &mut scene.materials {
                m.shading = model;
            }
        }
        Some(None) => {
            let w = scene.wireframe.get_or_insert_with(Default::default);
            w.alone = true;
        }
        None => {}
    }
    if args.wire_width.is_some() || args.wire_color.is_some() {
        let w = scene.wireframe.get_or_insert(Wireframe {
            alone: false,
            ..Default::default()
        });
        if let Some(width) = args.wire_width {
            w.width = width;
        }
        if let Some(c) = args.wire_color {
            w.color = c;
        }
    }
}

fn median(v: &[f64]) -> f64 {
    fiatlux::stats::median(v).unwrap_or(f64::NAN)
}

/// One view's frames: the last frame and the times of all.
struct Timed {
    frame: Frame,
    /// Wall time of each frame, ms.
    wall: Vec<f64>,
    /// Median GPU time per stage (compute path only).
    stages: Option<StageTimes>,
    /// Median GPU frame time.
    gpu_ms: Option<f64>,
}

impl Timed {
    fn wall_min(&self) -> f64 {
        self.wall.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    fn wall_max(&self) -> f64 {
        self.wall.iter().cloned().fold(0.0, f64::max)
    }

    /// The counter and timing lines of the report on stderr.
    fn lines(&self) -> [String; 2] {
        let s = &self.frame.stats;
        let mut gpu = String::new();
        if let Some(t) = &self.stages {
            gpu = String::from("; GPU timestamps:");
            for stage in fiatlux::Stage::ALL {
                gpu += &format!(" {stage} {:.2},", t[stage]);
            }
            gpu += &format!(" total {:.2} ms", t.total());
        }
        [
            format!(
                "counters: culled back-facing {}, frustum {}, degenerate {}; clipped {}; tiles non-empty {}; pixels shaded {}",
                s.culled_backface, s.culled_frustum, s.culled_degenerate, s.clipped, s.tiles_nonempty, s.pixels_shaded
            ),
            format!(
                "{} triangles in, {} drawn, {} bin entries; frame {:.1} ms (median of {}, min {:.1}, max {:.1}){gpu}",
                s.triangles_in,
                s.triangles_drawn,
                s.bin_entries,
                median(&self.wall),
                self.wall.len(),
                self.wall_min(),
                self.wall_max(),
            ),
        ]
    }

    /// The view's record in the JSON on stdout.
    fn json(&self, view: usize, out: &Path) -> serde_json::Value {
        json!({
            "view": view,
            "out": out.display().to_string(),
            "counters": &self.frame.stats,
            "stage_ms": &self.stages,
            "gpu_ms": self.gpu_ms,
            "wall_ms": median(&self.wall),
            "wall_ms_min": self.wall_min(),
            "wall_ms_max": self.wall_max(),
        })
    }
}

/// Renders `frames` times and keeps the last frame with the median times.
fn timed(frames: u32, mut render: impl FnMut() -> fiatlux::Result<Frame>) -> Result<Timed> {
    let mut wall = Vec::new();
    let mut stages = Vec::new();
    let mut gpu = Vec::new();
    let mut last = None;
    for _ in 0..frames.max(1) {
        let t = Instant::now();
        let frame = render()?;
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        if let Some(s) = &frame.stats.stage_ms {
            stages.push(s.clone());
        }
        gpu.extend(frame.stats.gpu_ms);
        last = Some(frame);
    }
    let frame = last.context("no frame rendered")?;
    let stages = (!stages.is_empty()).then(|| {
        StageTimes::from_fn(|stage| median(&stages.iter().map(|t| t[stage]).collect::<Vec<_>>()))
    });
    Ok(Timed {
        frame,
        wall,
        stages,
        gpu_ms: fiatlux::stats::median(&gpu),
    })
}

/// A renderer set up once for every view: the GPU renderer keeps its pipelines and the
/// scene's geometry between views.
enum Renderer {
    Cpu,
    Gpu(Box<fiatlux::gpu::GpuRenderer>),
}

impl Renderer {
    fn render(&mut self, scene: &Scene, width: u32, height: u32) -> fiatlux::Result<Frame> {
        match self {
            Renderer::Cpu => fiatlux::render(scene, width, height, Backend::Cpu),
            Renderer::Gpu(gpu) => gpu.render(scene, width, height),
        }
    }
}

/// Samples per pixel where neither the command line nor the scene file says: smooth edges,
/// for about 1.35 times the GPU time of one sample (the default scene with its shadows at
/// 1280x720 and 1920x1080 on lavapipe; 1.5 times without shadows): fill works per sample,
/// while shading stays once per pixel where one surface covers it.
const DEFAULT_SAMPLES: u32 = 4;

/// Whether the scene file at `path` (if any) sets "samples" itself: then its count, 1
/// included, is the user's choice and [`DEFAULT_SAMPLES`] does not apply.  The loaded scene
/// cannot tell (a count of 1 is also the model's default), so the file's top-level keys are
/// read again, without its whole-line `//` comments as the loader reads it.
fn scene_file_names_samples(path: Option<&Path>) -> Result<bool> {
    let Some(path) = path else {
        return Ok(false);
    };
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let json: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let value: serde_json::Value = serde_json::from_str(&json)
        .with_context(|| format!("{} is not a scene file", path.display()))?;
    Ok(value.get("samples").is_some())
}

/// `fiatlux render`.
pub fn run(args: RenderArgs) -> Result<()> {
    let log = Log {
        quiet: args.quiet,
        bar: ProgressBar::hidden(),
    };
    let (mut scene, views) = load(&args, &log)?;
    // Every output is checked before anything is rendered.
    check_output("image", &args.out, views.len(), true)?;
    let aovs = args.aovs();
    for (aov, path) in &aovs {
        check_output(aov.name(), path, views.len(), false)?;
    }
    override_shading(&args, &mut scene);
    if let Some(f) = args.texture_filter {
        scene.texture_filter = f.filter();
    }
    scene.antialias.samples = match args.samples {
        Some(n) => n,
        None if scene_file_names_samples(args.scene.as_deref())? => scene.antialias.samples,
        None if aovs.is_empty() => DEFAULT_SAMPLES,
        None => 1,
    };
    scene.antialias.per_sample |= args.sample_shading;
    fiatlux::limits::check_samples(scene.antialias.samples)?;
    if scene.antialias.samples > 1 && !aovs.is_empty() {
        bail!("the outputs beside colour are written at one sample per pixel: render them without --samples (or \"samples\")");
    }
    if args.shadows || args.no_shadows {
        scene.shadows.set_all(scene.lights.len(), args.shadows);
    }
    if let Some(n) = args.shadow_map_size {
        scene.shadows.map_size = n;
    }
    if let Some(k) = args.shadow_pcf {
        scene.shadows.pcf = k;
    }
    let (width, height) = (args.width, args.height);
    let mut device = None;
    let mut compile_ms = None;
    let mut renderer = match args.backend {
        BackendArg::Cpu => Renderer::Cpu,
        BackendArg::Gpu => {
            let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
            let d = gpu.device();
            log.line(&format!("device: {} ({})", d.name, d.device_type));
            device = Some(d.name.clone());
            if args.frames > 1 {
                // The default scene's pipelines, then this scene's specialised ones (and its
                // geometry upload), in a tiny frame.
                let t = Instant::now();
                gpu.warm_up()?;
                if let Some(view) = views.first() {
                    view.apply(&mut scene);
                }
                gpu.render(&scene, 64, 48)?;
                let ms = t.elapsed().as_secs_f64() * 1e3;
                log.line(&format!(
                    "shader compile and upload (warm-up frames): {ms:.1} ms"
                ));
                compile_ms = Some(ms);
            }
            Renderer::Gpu(Box::new(gpu))
        }
    };
    let bar = if views.len() > 1 && !args.quiet {
        let bar =
            ProgressBar::with_draw_target(Some(views.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) =
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} views")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar
    } else {
        ProgressBar::hidden()
    };
    let log = Log { bar, ..log };
    let start = Instant::now();
    let mut records = Vec::new();
    let mut view_ms = Vec::new();
    for (i, view) in views.iter().enumerate() {
        view.apply(&mut scene);
        let timed = timed(args.frames, || renderer.render(&scene, width, height))?;
        view_ms.push(median(&timed.wall));
        let out = view_path(&args.out, i);
        timed
            .frame
            .color
            .save_with_format(&out, image::ImageFormat::Png)
            .with_context(|| format!("writing {}", out.display()))?;
        for (aov, template) in &aovs {
            fiatlux::aov::write(*aov, &scene, &timed.frame, &view_path(template, i))?;
        }
        if views.len() == 1 {
            for line in timed.lines() {
                log.line(&line);
            }
            let mut files = vec![out.display().to_string()];
            files.extend(
                aovs.iter()
                    .map(|(_, p)| view_path(p, i).display().to_string()),
            );
            log.line(&format!("wrote {}", files.join(", ")));
        }
        if args.json {
            records.push(timed.json(i, &out));
        }
        log.bar.inc(1);
    }
    log.bar.finish_and_clear();
    let total_ms = start.elapsed().as_secs_f64() * 1e3;
    let per_second = views.len() as f64 / (total_ms / 1e3);
    if views.len() > 1 {
        log.line(&format!(
            "{} views in {:.0} ms ({per_second:.2} views/s, outputs included); median frame {:.1} ms",
            views.len(),
            total_ms,
            median(&view_ms),
        ));
        let mut files = vec![args.out.display().to_string()];
        files.extend(aovs.iter().map(|(_, p)| p.display().to_string()));
        log.line(&format!("wrote {}", files.join(", ")));
    }
    if args.json {
        let report = json!({
            "backend": args.backend.name(),
            "device": device,
            "width": width,
            "height": height,
            "frames": args.frames.max(1),
            "compile_ms": compile_ms,
            "views": records,
            "total_ms": total_ms,
            "views_per_second": per_second,
        });
        println!("{}", serde_json::to_string_pretty(&report)?);
    }
    Ok(())
}
