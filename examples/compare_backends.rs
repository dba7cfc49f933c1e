//! Renders one scene with the compute path and with the CPU reference and prints how far they
//! agree: coverage (must be exact), visibility (may differ only at depth ties), and colour.
//!
//! ```sh
//! cargo run --release --example compare_backends -- [MESH.obj | SCENE.json] [WIDTH HEIGHT]
//! ```
//!
//! Without a file it uses the built-in default scene.  On disagreement beyond the bounds it
//! writes want.png, got.png and diff.png into `compare-out/` and exits with status 1.

use fiatlux::compare;
use fiatlux::reference::Reference;
use fiatlux::scene::Scene;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (width, height) = match args.get(1..3) {
        Some([w, h]) => (w.parse()?, h.parse()?),
        _ => (480u32, 270u32),
    };
    let scene = match args.first().map(Path::new) {
        None => Scene::default_scene(),
        Some(p) if p.extension().is_some_and(|e| e == "json") => {
            fiatlux::scene::file::load_scene(p)?.0
        }
        Some(p) => Scene::from_obj(p, width as f32 / height as f32)?.0,
    };

    let reference = Reference::new(&scene, width, height)?;
    let want = reference.render();
    let got = fiatlux::gpu::GpuRenderer::new()?.render(&scene, width, height)?;
    let a = compare::compare(&reference, &want, &got)?;
    let covered = want.covered_pixels();
    println!("{width}x{height}, {covered} pixels covered by the reference");
    println!("coverage differs at   {} px (bound: 0)", a.coverage_px);
    println!(
        "visibility differs at {} px beyond depth ties (bound: 0)",
        a.visibility_px
    );
    println!("depth ties            {} px", a.tie_px);
    println!(
        "colour: max {}/255, RMSE {:.3}/255, PSNR {:.1} dB (bound: max 1/255)",
        a.max_abs, a.rmse, a.psnr
    );
    if !a.within(1) {
        compare::write_images(Path::new("compare-out"), &reference, &want, &got)?;
        eprintln!("disagreement beyond the bounds: images in compare-out/");
        std::process::exit(1);
    }
    Ok(())
}
