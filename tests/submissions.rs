//! How a frame reaches the device and comes back: one submission per band with its shadow maps
//! inside it, no shadow map through the host, and outputs read in place or through one copy
//! into host-visible memory, with the same bytes either way.

mod common;

use fiatlux::abi::Counters;
use fiatlux::scene::{Light, Scene};
use fiatlux::{Frame, Outputs};

/// `scene` with its key light moved by `dx`: its maps must be rendered again.
fn moved_from(scene: &Scene, dx: f32) -> Scene {
    let mut s = scene.clone();
    match &mut s.lights[0] {
        Light::Point { position, .. } | Light::Spot { position, .. } => position.x += dx,
        Light::Directional { direction, .. } => direction.x += dx,
    }
    s
}

/// Asserts that two frames hold the same colours and triangle ids, and with `depth` the same
/// depth bits (frames in different bands may differ there: each band's planes are anchored in
/// it), naming the first difference.
fn same(a: &Frame, b: &Frame, what: &str, depth: bool) {
    fn first_difference<T: PartialEq>(a: &[T], b: &[T]) -> Option<usize> {
        (a.len() != b.len())
            .then_some(a.len().min(b.len()))
            .or_else(|| a.iter().zip(b).position(|(x, y)| x != y))
    }
    let bits = |f: &Frame| f.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
    let differences = [
        (
            "colour",
            first_difference(a.color.as_raw(), b.color.as_raw()),
        ),
        ("triangle ids", first_difference(&a.triangle, &b.triangle)),
        (
            "depth",
            first_difference(&bits(a), &bits(b)).filter(|_| depth),
        ),
    ];
    for (name, at) in differences {
        assert_eq!(at, None, "{what}: {name} differ first at index {at:?}");
    }
}

#[test]
fn a_frame_with_shadows_is_one_submission_and_reads_back_no_map() {
    let mut gpu = common::gpu();
    let (w, h) = (160, 96);
    let scene = Scene::default_scene();
    assert!(scene.shadows.any(&scene), "the default scene casts shadows");
    // The first frame also uploads the geometry (its own submission, through staging).
    let first = gpu.render_with(&scene, w, h, Outputs::COLOR).unwrap();
    assert!(first.stats.shadow_maps > 0 && first.stats.submissions >= 2);

    // The same meshes, the key light moved: its maps are rendered again, in the frame's one
    // submission.
    let light_moved = moved_from(&scene, 0.25);
    let fresh = gpu.render_with(&light_moved, w, h, Outputs::COLOR).unwrap();
    assert!(
        fresh.stats.shadow_maps > 0,
        "the moved light's maps are rendered"
    );
    assert_eq!(
        fresh.stats.submissions, 1,
        "maps and frame in one submission"
    );
    assert!(fresh.stats.shadow_ms.is_some() || !gpu.device().timestamps);

    // Maps reused: no shadow pass at all.
    let cached = gpu.render_with(&light_moved, w, h, Outputs::COLOR).unwrap();
    assert_eq!((cached.stats.shadow_maps, cached.stats.submissions), (0, 1));
    assert_eq!(fresh.color.as_raw(), cached.color.as_raw());

    // What the host read: the colour and one Counters per pass (one pass a map and one for
    // the camera, none of them chunked); not one texel of a map.
    let counters = std::mem::size_of::<Counters>() as u64;
    let colour = (w * h * 4) as u64;
    assert_eq!(cached.stats.read_back_bytes, colour + counters);
    assert_eq!(
        fresh.stats.read_back_bytes,
        colour + counters * (1 + fresh.stats.shadow_maps)
    );
    let map = scene.shadows.map_size as u64;
    assert!(fresh.stats.read_back_bytes < colour + map * map * 4);
}

#[test]
fn banded_and_chunked_frames_with_shadows_are_one_submission_per_band() {
    let mut gpu = common::gpu();
    let (w, h) = (96, 80);
    let mut base = Scene::default_scene();
    // Small maps: each is rendered in bands too, 128 / 16 of them.
    base.shadows.map_size = 128;
    let whole = gpu.render(&moved_from(&base, 0.1), w, h).unwrap();
    // Bands of one tile row, and chunks of one block, shadows rendered each frame.
    gpu.set_band_rows(Some(16));
    gpu.set_max_chunk_triangles(Some(1));
    let banded = gpu.render(&moved_from(&base, 0.1), w, h).unwrap();
    same(&whole, &banded, "banded and chunked", false);
    // The same meshes (no geometry upload), the light moved: maps rendered in the first band.
    let fresh = gpu.render(&moved_from(&base, -0.1), w, h).unwrap();
    assert!(fresh.stats.shadow_maps > 0);
    assert_eq!(fresh.stats.submissions, h.div_ceil(16) as u64);
    let reference = {
        let mut g = common::gpu();
        g.render(&moved_from(&base, -0.1), w, h).unwrap()
    };
    same(
        &reference,
        &fresh,
        "maps rendered in bands and chunks",
        false,
    );
}

#[test]
fn outputs_copied_to_host_memory_equal_those_read_in_place() {
    let mut gpu = common::gpu();
    let mut scene = Scene::default_scene();
    for samples in [1, 4] {
        scene.antialias.samples = samples;
        let in_place = gpu.render(&scene, 120, 72).unwrap();
        gpu.set_copy_outputs(true);
        let copied = gpu.render(&scene, 120, 72).unwrap();
        gpu.set_band_rows(Some(32));
        let banded = gpu.render(&scene, 120, 72).unwrap();
        gpu.set_band_rows(None);
        let colour_only = gpu.render_with(&scene, 120, 72, Outputs::COLOR).unwrap();
        gpu.set_copy_outputs(false);
        let what = format!("{samples} samples");
        same(&in_place, &copied, &what, true);
        same(&in_place, &banded, &what, false);
        assert_eq!(
            in_place.color.as_raw(),
            colour_only.color.as_raw(),
            "{what}"
        );
        assert!(colour_only.depth.is_empty() && colour_only.triangle.is_empty());
    }
}
