//! Determinism across lavapipe's thread counts: LP_NUM_THREADS is read once per process, so
//! each count is a run of the command line.

#[path = "support/binary.rs"]
mod binary;
#[path = "support/common.rs"]
mod common;

use fiatlux::scene::Scene;
use std::time::Instant;

/// lavapipe's thread count changes how invocations interleave, never the image: the CLI run
/// with LP_NUM_THREADS = 1, 2 and 4 writes identical pixels, equal to this process's render.
#[test]
fn determinism_across_lp_num_threads() {
    let t = Instant::now();
    let dir = binary::tmp("determinism", "");
    let mut images = Vec::new();
    for threads in [1, 2, 4] {
        let out = dir.join(format!("default-{threads}.png"));
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_fiatlux"))
            .args([
                "render",
                "--samples",
                "1",
                "--backend",
                "gpu",
                "--width",
                "320",
                "--height",
                "240",
                "--out",
            ])
            .arg(&out)
            .env("LP_NUM_THREADS", threads.to_string())
            .env("FIATLUX_VALIDATE", "1")
            .output()
            .expect("run the fiatlux binary");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "LP_NUM_THREADS={threads}: {stderr}");
        images.push(image::open(&out).unwrap().to_rgba8());
    }
    let here = common::gpu()
        .render(&Scene::default_scene(), 320, 240)
        .unwrap();
    let same = images
        .iter()
        .filter(|i| i.as_raw() == images[0].as_raw())
        .count();
    let as_here = images[0].as_raw() == here.color.as_raw();
    eprintln!(
        "\ndeterminism LP_NUM_THREADS 1/2/4 ({:.1} s): CLI 320x240 default scene: {same}/3 \
         identical to LP_NUM_THREADS=1, {} to the in-process render",
        t.elapsed().as_secs_f64(),
        if as_here { "equal" } else { "NOT equal" }
    );
    assert_eq!(same, 3);
    assert!(as_here);
}
