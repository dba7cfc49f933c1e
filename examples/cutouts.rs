//! A cut-out material: a leaf-green lattice whose holes (an alpha mask made in code) show the
//! screens and the floor behind it and let the light through to their shadows, rendered with
//! the compute path and checked against the CPU reference.
//!
//! ```sh
//! cargo run --release --example cutouts -- [OUT.png]
//! ```

use fiatlux::compare::compare;
use fiatlux::gpu::GpuRenderer;
use fiatlux::reference::Reference;
use fiatlux::scene::presets::{lattice_rows, lattice_texture, Screens};
use fiatlux::scene::{Cutout, MapKind, TextureMap};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "cutouts.png".into());
    // Six rows of upright screens; every screen's material is a cut-out of its lattice mask.
    let mut scene = lattice_rows(6, Screens::Opaque);
    let texture = lattice_texture(256, 8);
    for material in &mut scene.materials[1..] {
        // The alpha map: where its texel alpha is below 0.5 the screen has a hole.
        let map = TextureMap {
            scale: fiatlux::glam::Vec2::new(4.0, 2.0),
            ..TextureMap::new(texture.clone())
        };
        material.maps.set(MapKind::Alpha, Some(map));
        material.cutout = Some(Cutout::at(0.5));
    }
    let (w, h) = (640, 360);
    let frame = GpuRenderer::new()?.render(&scene, w, h)?;
    frame.color.save(&out)?;
    // The CPU reference keeps exactly the same samples (up to reported alpha ties).
    let reference = Reference::new(&scene, w, h)?;
    let agreement = compare(&reference, &reference.render(), &frame)?;
    println!("wrote {out}; against the CPU reference: {agreement}");
    if !agreement.within(1) {
        return Err(format!("the compute path and the reference disagree: {agreement}").into());
    }
    Ok(())
}
