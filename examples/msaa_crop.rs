//! The anti-aliasing comparison of docs/antialiasing.md: a crop of the default scene's red
//! sphere, where its silhouette meets the dark background and the floor's horizon, at 1, 4 and
//! 16 samples per pixel, each magnified 8x by nearest neighbour, side by side (left to right) with a white
//! gap.  Rendered with the CPU reference, or with `--gpu` through the compute path.
//!
//! ```sh
//! cargo run --release --example msaa_crop -- [--gpu] [OUT.png]   # default docs/msaa-crop.png
//! ```

use fiatlux::scene::Scene;
use fiatlux::Backend;
use image::{imageops, Rgba, RgbaImage};

/// The frame rendered, and the crop of it shown: x, y, width, height in pixels.
const SIZE: (u32, u32) = (320, 180);
const CROP: (u32, u32, u32, u32) = (66, 62, 32, 24);
/// Magnification and the gap between panels, in output pixels.
const ZOOM: u32 = 8;
const GAP: u32 = 6;
const COUNTS: [u32; 3] = [1, 4, 16];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut backend = Backend::Cpu;
    let mut out = "docs/msaa-crop.png".to_string();
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--gpu" => backend = Backend::Gpu,
            _ => out = arg,
        }
    }
    let (x, y, w, h) = CROP;
    let (pw, ph) = (w * ZOOM, h * ZOOM);
    let n = COUNTS.len() as u32;
    let mut sheet = RgbaImage::from_pixel(n * pw + (n - 1) * GAP, ph, Rgba([255; 4]));
    for (i, &samples) in COUNTS.iter().enumerate() {
        let mut scene = Scene::default_scene();
        scene.antialias.samples = samples;
        let frame = fiatlux::render(&scene, SIZE.0, SIZE.1, backend)?;
        let crop = imageops::crop_imm(&frame.color, x, y, w, h).to_image();
        let big = imageops::resize(&crop, pw, ph, imageops::FilterType::Nearest);
        imageops::replace(&mut sheet, &big, (i as u32 * (pw + GAP)) as i64, 0);
    }
    sheet.save(&out)?;
    println!(
        "wrote {out}: {}x{} px of a {}x{} frame at {COUNTS:?} samples, {ZOOM}x",
        w, h, SIZE.0, SIZE.1
    );
    Ok(())
}
