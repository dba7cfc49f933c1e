//! The benchmark's scaling run on tiny sizes: every record complete and sane, the triangle
//! series increasing, the ratio of the two backends present, the table and the JSON keys.

use fiatlux_cli::bench::{run_scaling, scaling_table, BenchOptions, ScalingPlan};

#[test]
fn tiny_scaling_run_gives_complete_records() {
    let options = BenchOptions {
        frames: 1,
        warmup: 1,
        progress: false,
        scaling: ScalingPlan {
            triangles: vec![200, 800],
            triangle_size: (64, 36),
            sizes: vec![(32, 18), (64, 36)],
            loader_triangles: vec![3_000],
            objects_triangles: 800,
            objects: 8,
            object_materials: 3,
            ..Default::default()
        },
        json: Some(
            std::env::temp_dir().join(format!("fiatlux-scaling-{}.json", std::process::id())),
        ),
        ..Default::default()
    };
    let records = run_scaling(&options).unwrap();
    // Two triangle counts, one torus whole and cut into 8 objects, and two sizes, gpu and
    // native each.
    assert_eq!(records.len(), 12, "{records:#?}");
    let series: Vec<&str> = records.iter().map(|r| r.series.as_str()).collect();
    assert_eq!(series[..4], ["triangles"; 4]);
    assert_eq!(series[4..8], ["objects"; 4]);
    assert_eq!(series[8..], ["pixels"; 4]);
    let objects: Vec<&str> = records[4..8].iter().map(|r| r.scene.as_str()).collect();
    assert_eq!(objects, ["torus", "torus", "torus 8/3", "torus 8/3"]);
    assert!(records[4..8]
        .iter()
        .all(|r| r.triangles == records[4].triangles));

    for r in &records {
        assert_eq!(r.refused, None, "{r:?}");
        assert_eq!((r.frames, r.frame_ms.len()), (1, 1), "{r:?}");
        assert_eq!(r.pixels, r.width as u64 * r.height as u64);
        assert!(r.triangles > 0);
        let ms = r.ms_median.unwrap();
        assert!(ms > 0.0 && ms.is_finite(), "{r:?}");
        assert!(r.wall_ms_median.unwrap() > 0.0, "{r:?}");
        assert!(r.frame_ns_per_triangle.unwrap() > 0.0, "{r:?}");
        assert!(r.frame_ns_per_pixel.unwrap() > 0.0, "{r:?}");
        assert!(r.gpu_vs_native.unwrap() > 0.0, "{r:?}");
        if r.backend == "gpu" {
            let stages = r.stage_ms.as_ref().expect("stage times");
            assert!((stages.total() - ms).abs() < 1e-9, "{r:?}");
            assert!(r.vertex_setup_ns_per_triangle.unwrap() > 0.0, "{r:?}");
            assert!(r.fill_shade_ns_per_pixel.unwrap() > 0.0, "{r:?}");
            assert!(r.device_bytes.unwrap() > 0, "{r:?}");
            assert!(r.pixels_shaded.unwrap() > 0, "the scene is in view: {r:?}");
        } else {
            assert_eq!(r.backend, "native");
            assert_eq!((r.stage_ms.as_ref(), r.device_bytes), (None, None));
        }
    }
    // The triangle series grows at a fixed size; the pixel series at a fixed scene.
    let tris: Vec<u64> = records[..4].iter().map(|r| r.triangles).collect();
    assert_eq!((tris[0], tris[2]), (tris[1], tris[3]));
    assert!(tris[2] > tris[0], "{tris:?}");
    assert!(records[..4].iter().all(|r| (r.width, r.height) == (64, 36)));
    assert!(records[8].pixels < records[10].pixels);
    assert!(records[8..]
        .iter()
        .all(|r| r.triangles == records[8].triangles));

    let table = scaling_table(&records);
    assert_eq!(table.lines().count(), 1 + records.len(), "{table}");
    assert!(
        table.contains("gpu/nat") && table.contains("64x36"),
        "{table}"
    );
    let v = serde_json::to_value(&records[0]).unwrap();
    for key in [
        "series",
        "backend",
        "triangles",
        "width",
        "height",
        "ms_median",
        "stage_ms",
        "vertex_setup_ns_per_triangle",
        "frame_ns_per_triangle",
        "fill_shade_ns_per_pixel",
        "frame_ns_per_pixel",
        "gpu_vs_native",
        "device_bytes",
        "refused",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // The JSON file holds the scaling records and the OBJ loader's measurement.
    let path = options.json.as_ref().unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let _ = std::fs::remove_file(path);
    assert_eq!(file["scaling"].as_array().unwrap().len(), records.len());
    let load = &file["loader"][0];
    assert!(load["mb_per_s"].as_f64().unwrap() > 0.0, "{load}");
    assert!(load["triangles"].as_u64().unwrap() > 1_000, "{load}");
}
