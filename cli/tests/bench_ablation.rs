//! The benchmark's ablation on a tiny frame: every configuration renders the image of every
//! skip on, and the away scene gives the culling skips work to do.

#[path = "support/common.rs"]
mod common;

use fiatlux::scene::presets::away_scene;
use fiatlux_cli::bench::{ablate, ablation_configs, ablation_table};

#[test]
fn away_scene_ablation_is_identical_and_culls() {
    let mut gpu = common::gpu();
    let scene = away_scene();
    let records = ablate(&mut gpu, "away", &scene, (64, 48), 1, 1).unwrap();

    let names: Vec<&str> = records.iter().map(|r| r.skip.as_str()).collect();
    let want: Vec<&str> = ablation_configs().iter().map(|c| c.0).collect();
    assert_eq!(names, want);
    assert_eq!(gpu.skips(), fiatlux::gpu::Skips::DEFAULT, "skips restored");
    for r in &records {
        assert!(
            r.identical,
            "the image changes with the {} skip off: {} px",
            r.skip, r.differing_px
        );
        assert_eq!((r.frames, r.wall_ms.len()), (1, 1));
        assert!(r.wall_ms_median > 0.0 && r.vs_all_on > 0.0);
        assert_eq!(r.counters.pixels_shaded, records[0].counters.pixels_shaded);
    }
    assert_eq!(records[0].vs_all_on, 1.0);

    // Every skip on: well over half the triangles are culled as outside the frustum (most of
    // them with their objects, whole), and about half of the rest face away.
    let on = &records[0].counters;
    assert!(on.meshes_culled > 0, "{on:?}");
    assert!(on.culled_frustum * 3 > on.triangles_in * 2, "{on:?}");
    let left = on.triangles_in - on.culled_frustum;
    assert!(
        on.culled_backface * 3 > left && on.culled_backface * 3 < left * 2,
        "{on:?}"
    );
    // Every skip off culls no object whole.
    assert_eq!(records.last().unwrap().counters.meshes_culled, 0);

    let v = serde_json::to_value(&records[0]).unwrap();
    for key in [
        "scene",
        "skip",
        "wall_ms_median",
        "gpu_ms_median",
        "vs_all_on",
        "stage_ms",
        "counters",
        "identical",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v["counters"].get("meshes_culled").is_some());
    let table = ablation_table(&records);
    for name in &want {
        assert!(
            table.contains(&format!("| {name}")),
            "{name} missing: {table}"
        );
    }
}

#[test]
fn textured_ablation_is_identical() {
    // Every skip off (the general shader variant among them) leaves the textured image alone.
    let mut gpu = common::gpu();
    let scene =
        fiatlux::scene::presets::checker_floor(fiatlux::scene::TextureFilter::Trilinear, true);
    let records = ablate(&mut gpu, "textured floor", &scene, (64, 48), 1, 1).unwrap();
    for r in &records {
        assert!(
            r.identical,
            "the textured image changes with {} off",
            r.skip
        );
    }
}
