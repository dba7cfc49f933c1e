//! The shadow-map method against exact ray-cast shadows ([`shadow_error`]): the reference's
//! maps (which the GPU's match within the differential bound, tests/shadows.rs of the library
//! in the same scenes) misclassify few pixels, reach the contact of a sphere on the floor, and
//! show acne without a bias and light leaking with too large a one.

#[path = "../../tests/common/shadow_scenes.rs"]
mod shadow_scenes;

use fiatlux::reference::Reference;
use fiatlux::scene::Scene;
use fiatlux_cli::bench::{shadow_error, ShadowError};
use shadow_scenes::{directional, floor_and_sphere, point_and_cube, spot, two_sided_sheet, H, W};

/// The error of light 0's map in the reference's frame of `scene`.
fn error(scene: &Scene) -> ShadowError {
    let r = Reference::new(scene, W, H).unwrap();
    shadow_error(&r, &r.render(), 0)
}

#[test]
fn spot_shadows_are_close_to_exact() {
    let e = error(&floor_and_sphere(spot(), 0.4));
    assert!(
        e.shadowed_exact > 200,
        "the sphere shadows the floor: {e:?}"
    );
    assert!(e.misclassified * 50 <= e.pixels, "{e:?}");
}

#[test]
fn directional_shadows_are_close_to_exact() {
    let e = error(&floor_and_sphere(directional(), 0.4));
    assert!(e.shadowed_exact > 200, "{e:?}");
    assert!(e.misclassified * 50 <= e.pixels, "{e:?}");
}

#[test]
fn point_shadows_are_close_to_exact() {
    let e = error(&point_and_cube());
    assert!(e.shadowed_exact > 200, "{e:?}");
    assert!(e.misclassified * 50 <= e.pixels, "{e:?}");
}

#[test]
fn two_sided_materials_cast_and_receive_close_to_exact() {
    let e = error(&two_sided_sheet());
    assert!(e.shadowed_exact > 200, "{e:?}");
    assert!(e.misclassified * 50 <= e.pixels, "{e:?}");
}

#[test]
fn contact_shadow_without_leak_or_acne() {
    // The sphere touches the floor: its shadow must reach the contact (no light leaking under
    // it) and the lit floor must not shadow itself (no acne).  Against exact shadows, the only
    // misclassified pixels are along the shadow's edge, a few texels wide.
    for (name, light) in [("spot", spot()), ("directional", directional())] {
        let e = error(&floor_and_sphere(light, 0.0));
        eprintln!("contact {name}: {e:?}");
        assert!(e.shadowed_exact > 200, "{name}: {e:?}");
        assert!(
            e.leaked * 10 <= e.shadowed_exact,
            "{name}: light leaks: {e:?}"
        );
        assert!(
            e.acne * 100 <= e.pixels - e.shadowed_exact,
            "{name}: acne: {e:?}"
        );
    }
}

#[test]
fn without_bias_the_floor_shows_acne() {
    // The check above would see acne: with no bias and no normal offset the lit floor
    // shadows itself.
    let mut s = floor_and_sphere(directional(), 0.0);
    s.shadows.bias = 0.0;
    s.shadows.normal_offset = 0.0;
    let e = error(&s);
    assert!(e.acne * 100 > e.pixels - e.shadowed_exact, "{e:?}");
}

#[test]
fn with_a_large_bias_light_leaks_under_the_sphere() {
    // ... and would see peter-panning: a bias of 40 texels detaches the shadow from the
    // contact.
    let mut s = floor_and_sphere(spot(), 0.0);
    s.shadows.bias = 40.0;
    let e = error(&s);
    assert!(e.leaked * 10 > e.shadowed_exact, "{e:?}");
}
