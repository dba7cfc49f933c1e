//! The benchmark's output as text and JSON: the tables of [`table`] and the JSON file of a
//! run or an ablation.

use super::records::Record;
use super::AblationRecord;
use crate::{Error, Result, Stage};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// "LP_NUM_THREADS=N; " when it is set, for the header lines of the tables.
pub(super) fn threads_label() -> String {
    std::env::var("LP_NUM_THREADS")
        .map(|t| format!("LP_NUM_THREADS={t}; "))
        .unwrap_or_default()
}

/// `v` with `digits` decimals, or "-" when it is `None` or not finite.
pub(super) fn opt(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "-".into(),
    }
}

/// The records as readable tables: frame times, error, and the sweep.
pub fn table(records: &[Record]) -> String {
    let mut s = String::new();
    let (runs, sweep): (Vec<&Record>, Vec<&Record>) =
        records.iter().partition(|r| r.sweep.is_none());
    // The scene column is as wide as the longest name.
    let n = records
        .iter()
        .map(|r| r.scene.chars().count())
        .chain([16])
        .max()
        .unwrap_or(16);
    if !runs.is_empty() {
        let _ = write!(
            s,
            "{:<n$} {:<7} {:>10} {:>3} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} |",
            "scene",
            "backend",
            "size",
            "lts",
            "tris",
            "drawn",
            "median",
            "min",
            "max",
            "wall",
            "compile"
        );
        for stage in Stage::ALL {
            let _ = write!(s, " {:>7}", stage.name());
        }
        let _ = writeln!(s);
        for r in &runs {
            let st = r.stage_ms.as_ref();
            let _ = write!(
                s,
                "{:<n$} {:<7} {:>10} {:>3} {:>9} {:>9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>8} |",
                r.scene,
                r.backend,
                format!("{}x{}", r.width, r.height),
                r.lights,
                r.triangles,
                r.triangles_drawn.map_or("-".into(), |d| d.to_string()),
                r.ms_median,
                r.ms_min,
                r.ms_max,
                r.wall_ms_median,
                opt(r.compile_ms, 1),
            );
            for stage in Stage::ALL {
                let _ = write!(s, " {:>7}", opt(st.map(|t| t[stage]), 2));
            }
            let _ = writeln!(s);
        }
    }
    if runs.iter().any(|r| r.error.is_some()) {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:>10} | {:>9} {:>9} {:>7} {:>7} {:>7} {:>8} | {:>19}",
            "error vs cpu",
            "backend",
            "size",
            "coverage",
            "visib.",
            "ties",
            "max",
            "rmse",
            "psnr dB",
            "native vs gpu cov/id"
        );
        for r in runs.iter().filter(|r| r.error.is_some()) {
            let e = r.error.as_ref().expect("filtered");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:>10} | {:>9} {:>9} {:>7} {:>7} {:>7.3} {:>8} | {:>19}",
                r.scene,
                r.backend,
                format!("{}x{}", r.width, r.height),
                e.coverage_px,
                e.visibility_px,
                e.tie_px,
                e.max_abs,
                e.rmse,
                e.psnr.map_or("inf".into(), |p| format!("{p:.1}")),
                match (r.native_coverage_diff_px, r.native_triangle_diff_px) {
                    (Some(c), Some(t)) => format!("{c} px / {t} px"),
                    (Some(c), None) => format!("{c} px"),
                    _ => "-".into(),
                },
            );
        }
    }
    if runs.iter().any(|r| r.counters.is_some()) {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:>9} {:>7} {:>9} {:>9} {:>7} {:>7} {:>8} {:>7} {:>9}",
            "counters",
            "backend",
            "tris in",
            "meshes",
            "backface",
            "frustum",
            "degen.",
            "clipped",
            "bins",
            "tiles",
            "shaded px"
        );
        for r in runs.iter().filter(|r| r.counters.is_some()) {
            let c = r.counters.as_ref().expect("filtered");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:>9} {:>7} {:>9} {:>9} {:>7} {:>7} {:>8} {:>7} {:>9}",
                r.scene,
                r.backend,
                c.triangles_in,
                c.meshes_culled,
                c.culled_backface,
                c.culled_frustum,
                c.culled_degenerate,
                c.clipped,
                c.bin_entries,
                c.tiles_nonempty,
                c.pixels_shaded
            );
        }
    }
    if !sweep.is_empty() {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<n$} {:<7} {:<8} {:>9} {:>8} {:>8} | {:>10} {:>8} | {:>9} {:>10}",
            "sweep",
            "backend",
            "shading",
            "tris",
            "median",
            "wall",
            "silhouette",
            "disc",
            "shade max",
            "shade rmse"
        );
        for r in &sweep {
            let f = r.sweep.as_ref().expect("partitioned");
            let _ = writeln!(
                s,
                "{:<n$} {:<7} {:<8} {:>9} {:>8.2} {:>8.2} | {:>10} {:>8} | {:>9} {:>10.3}",
                r.scene,
                r.backend,
                r.shading,
                r.triangles,
                r.ms_median,
                r.wall_ms_median,
                f.silhouette_px,
                f.disc_px,
                f.shading_max_abs,
                f.shading_rmse
            );
        }
    }
    s
}

/// The JSON file: the device and environment, and the records.
#[derive(Serialize)]
struct JsonOut<'a> {
    device: &'a str,
    lp_num_threads: Option<String>,
    mesa_shader_cache_disable: Option<String>,
    frames: u32,
    warmup: u32,
    records: &'a [Record],
    /// The ablation's records ([`run_ablation`](super::run_ablation)); left out of the normal
    /// benchmark's file.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    ablation: &'a [AblationRecord],
}

/// An I/O error about `path`.
pub(super) fn io_error(path: &Path, message: impl ToString) -> Error {
    Error::io(path, message.to_string())
}

/// Writes the JSON file of a run (`records`) or an ablation (`ablation`) to `path`, with the
/// device, the environment and `(frames, warmup)`, and says so on stderr.
pub(super) fn write_json(
    path: &Path,
    device: &str,
    (frames, warmup): (u32, u32),
    records: &[Record],
    ablation: &[AblationRecord],
) -> Result<()> {
    let out = JsonOut {
        device,
        lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
        mesa_shader_cache_disable: std::env::var("MESA_SHADER_CACHE_DISABLE").ok(),
        frames,
        warmup,
        records,
        ablation,
    };
    let text = serde_json::to_string_pretty(&out).map_err(|e| io_error(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| io_error(path, e))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::ErrorFigures;

    #[test]
    fn table_and_json_have_every_key() {
        let r = Record {
            scene: "s".into(),
            backend: "native".into(),
            width: 2,
            height: 1,
            shading: "phong".into(),
            lights: 4,
            triangles: 3,
            frames: 5,
            ms_median: 1.0,
            ms_min: 0.5,
            ms_max: 2.0,
            wall_ms_median: 3.0,
            compile_ms: Some(9.0),
            error: Some(ErrorFigures::default()),
            native_coverage_diff_px: Some(1),
            ..Default::default()
        };
        let v = serde_json::to_value(&r).unwrap();
        for key in [
            "scene",
            "backend",
            "width",
            "height",
            "shading",
            "lights",
            "triangles",
            "frames",
            "ms_median",
            "ms_min",
            "ms_max",
            "compile_ms",
            "stage_ms",
            "error",
            "native_coverage_diff_px",
        ] {
            assert!(v.get(key).is_some(), "missing {key}");
        }
        for key in [
            "coverage_px",
            "visibility_px",
            "tie_px",
            "max_abs",
            "rmse",
            "psnr",
        ] {
            assert!(v["error"].get(key).is_some(), "missing error.{key}");
        }
        let t = table(&[r]);
        assert!(t.contains("native") && t.contains("1 px"), "{t}");
    }
}
