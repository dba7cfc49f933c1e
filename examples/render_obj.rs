//! Loads an OBJ file (with its MTL materials), frames it, renders it with the compute path and
//! saves a PNG.
//!
//! ```sh
//! cargo run --release --example render_obj -- [MESH.obj] [OUT.png] [WIDTH HEIGHT]
//! ```
//!
//! Without arguments it renders `scenes/pyramid.obj` to `pyramid.png` at 640x480.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mesh = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/pyramid.obj"));
    let out = args.next().unwrap_or_else(|| "pyramid.png".into());
    let width: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(640);
    let height: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(480);

    // The camera frames the mesh's bounding sphere; a key, a fill and a rim light light it.
    let (scene, warnings) = fiatlux::scene::Scene::from_obj(&mesh, width as f32 / height as f32)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let mut gpu = fiatlux::gpu::GpuRenderer::new()?;
    let frame = gpu.render(&scene, width, height)?;
    frame.color.save(&out)?;
    println!(
        "{}: {} triangles, {} drawn, {} pixels shaded -> {out}",
        mesh.display(),
        frame.stats.triangles_in,
        frame.stats.triangles_drawn,
        frame.stats.pixels_shaded
    );
    Ok(())
}
