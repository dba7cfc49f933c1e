//! The benchmark's output as text and JSON: the tables of [`table`] and the JSON file of a
//! run or an ablation.

use super::loader::LoaderRecord;
use super::records::Record;
use super::scaling::ScalingRecord;
use super::AblationRecord;
use fiatlux::{Error, Result, Stage};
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

/// A column of a text table: its cells left- or right-aligned in a width; or a `|` between
/// columns.
#[derive(Clone, Copy)]
enum Col {
    Left(usize),
    Right(usize),
    Bar,
}

/// One table of [`table`]: the layout of its columns, their titles and a line of cells per
/// row.  The header and the rows share the layout.
struct Table {
    layout: Vec<Col>,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// The table with `layout` and `header`, and a row for each of `records` that `cells`
    /// gives cells for.
    fn new<'r>(
        layout: Vec<Col>,
        header: &[&str],
        records: &[&'r Record],
        cells: impl Fn(&'r Record) -> Option<Vec<String>>,
    ) -> Self {
        Table {
            layout,
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: records.iter().filter_map(|r| cells(r)).collect(),
        }
    }

    /// Writes one line: `cells` in the columns of the layout, one space apart.
    fn line(&self, s: &mut String, cells: &[String]) {
        let mut cells = cells.iter();
        let mut cell = || cells.next().expect("a cell for every column");
        let text: Vec<String> = self
            .layout
            .iter()
            .map(|col| match *col {
                Col::Left(w) => format!("{:<w$}", cell()),
                Col::Right(w) => format!("{:>w$}", cell()),
                Col::Bar => "|".to_string(),
            })
            .collect();
        let _ = writeln!(s, "{}", text.join(" "));
    }
}

/// The records as readable tables: frame times, error, counters and the sweep, each with a
/// blank line before it but the first, each left out without rows.
pub fn table(records: &[Record]) -> String {
    let (runs, sweep): (Vec<&Record>, Vec<&Record>) =
        records.iter().partition(|r| r.sweep.is_none());
    // The scene column is as wide as the longest name.
    let n = records
        .iter()
        .map(|r| r.scene.chars().count())
        .chain([16])
        .max()
        .unwrap_or(16);
    let tables = [
        times_table(&runs, n),
        error_table(&runs, n),
        counters_table(&runs, n),
        units_table(&runs, n),
        sweep_table(&sweep, n),
    ];
    let mut s = String::new();
    for (i, t) in tables.iter().enumerate() {
        if t.rows.is_empty() {
            continue;
        }
        if i > 0 {
            let _ = writeln!(s);
        }
        t.line(&mut s, &t.header);
        for row in &t.rows {
            t.line(&mut s, row);
        }
    }
    s
}

/// "WxH", and " Nx" with N samples per pixel.
fn size(r: &Record) -> String {
    match r.samples {
        0 | 1 => format!("{}x{}", r.width, r.height),
        n => format!("{}x{} {n}x", r.width, r.height),
    }
}

/// Milliseconds with two decimals.
fn ms(v: f64) -> String {
    format!("{v:.2}")
}

/// The titles of [`times_table`] before the stages'.
const TIMES: [&str; 11] = [
    "scene", "backend", "size", "lts", "tris", "drawn", "median", "min", "max", "wall", "compile",
];

/// Frame times, and the stage times of the compute path.
fn times_table(runs: &[&Record], n: usize) -> Table {
    use Col::{Bar, Left, Right};
    let mut layout = vec![Left(n), Left(7), Right(10), Right(3), Right(9), Right(9)];
    layout.extend([Right(8); 5]);
    layout.push(Bar);
    layout.extend(Stage::ALL.map(|_| Right(7)));
    let mut header = TIMES.to_vec();
    header.extend(Stage::ALL.map(Stage::name));
    Table::new(layout, &header, runs, |r| {
        let st = r.stage_ms.as_ref();
        let mut cells = vec![
            r.scene.clone(),
            r.backend.clone(),
            size(r),
            r.lights.to_string(),
            r.triangles.to_string(),
            r.triangles_drawn.map_or("-".into(), |d| d.to_string()),
        ];
        cells.extend([r.ms_median, r.ms_min, r.ms_max, r.wall_ms_median].map(ms));
        cells.push(opt(r.compile_ms, 1));
        cells.extend(Stage::ALL.map(|stage| opt(st.map(|t| t[stage]), 2)));
        Some(cells)
    })
}

/// The titles of [`error_table`].
const ERROR: [&str; 10] = [
    "error vs cpu",
    "backend",
    "size",
    "coverage",
    "visib.",
    "ties",
    "max",
    "rmse",
    "psnr dB",
    "native vs gpu cov/id",
];

/// Error against the reference, and the native pipeline's differences from the compute path.
fn error_table(runs: &[&Record], n: usize) -> Table {
    use Col::{Bar, Left, Right};
    let mut layout = vec![Left(n), Left(7), Right(10), Bar, Right(9), Right(9)];
    layout.extend([Right(7), Right(7), Right(7), Right(8), Bar, Right(19)]);
    Table::new(layout, &ERROR, runs, |r| {
        let e = r.error.as_ref()?;
        let native = match (r.native_coverage_diff_px, r.native_triangle_diff_px) {
            (Some(c), Some(t)) => format!("{c} px / {t} px"),
            (Some(c), None) => format!("{c} px"),
            _ => "-".into(),
        };
        Some(vec![
            r.scene.clone(),
            r.backend.clone(),
            size(r),
            e.coverage_px.to_string(),
            e.visibility_px.to_string(),
            e.tie_px.to_string(),
            e.max_abs.to_string(),
            format!("{:.3}", e.rmse),
            e.psnr.map_or("inf".into(), |p| format!("{p:.1}")),
            native,
        ])
    })
}

/// The titles of [`counters_table`].
const COUNTERS: [&str; 11] = [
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
    "shaded px",
];

/// The frame counters.
fn counters_table(runs: &[&Record], n: usize) -> Table {
    use Col::{Left, Right};
    let mut layout = vec![Left(n), Left(7), Right(9), Right(7), Right(9), Right(9)];
    layout.extend([Right(7), Right(7), Right(8), Right(7), Right(9)]);
    Table::new(layout, &COUNTERS, runs, |r| {
        let c = r.counters.as_ref()?;
        let counts = [
            c.triangles_in,
            c.meshes_culled,
            c.culled_backface,
            c.culled_frustum,
            c.culled_degenerate,
            c.clipped,
            c.bin_entries,
            c.tiles_nonempty,
            c.pixels_shaded,
        ];
        let mut cells = vec![r.scene.clone(), r.backend.clone()];
        cells.extend(counts.map(|count| count.to_string()));
        Some(cells)
    })
}

/// The titles of [`units_table`].
const UNITS: [&str; 11] = [
    "ns per unit",
    "backend",
    "size",
    "vert/tri",
    "setup/tri",
    "bin/tri",
    "fill/bin",
    "fill/px",
    "shade/px",
    "/px/light",
    "wall/gpu",
];

/// Each stage's cost per unit of its work (compute path), and the wall time over the GPU time.
fn units_table(runs: &[&Record], n: usize) -> Table {
    use Col::{Bar, Left, Right};
    let mut layout = vec![Left(n), Left(7), Right(10), Bar];
    layout.extend([Right(9); 7]);
    layout.extend([Bar, Right(8)]);
    Table::new(layout, &UNITS, runs, |r| {
        let u = r.unit_ns.as_ref()?;
        let mut cells = vec![r.scene.clone(), r.backend.clone(), size(r)];
        cells.extend(
            [
                u.vertex_per_triangle,
                u.setup_per_triangle,
                u.binning_per_triangle,
                u.fill_per_bin_entry,
                u.fill_per_pixel,
                u.shade_per_pixel,
                u.shade_per_pixel_light,
            ]
            .map(|v| opt(v, 2)),
        );
        cells.push(format!("{:.2}", r.wall_ms_median / r.ms_median));
        Some(cells)
    })
}

/// The titles of [`sweep_table`].
const SWEEP: [&str; 13] = [
    "sweep",
    "backend",
    "shading",
    "spp",
    "tris",
    "median",
    "wall",
    "silhouette",
    "area err",
    "bnd mean",
    "disc",
    "shade max",
    "shade rmse",
];

/// The sweep's times and its error against the analytic sphere.
fn sweep_table(sweep: &[&Record], n: usize) -> Table {
    use Col::{Bar, Left, Right};
    let mut layout = vec![
        Left(n),
        Left(7),
        Left(8),
        Right(3),
        Right(9),
        Right(8),
        Right(8),
    ];
    layout.extend([
        Bar,
        Right(10),
        Right(9),
        Right(8),
        Right(8),
        Bar,
        Right(9),
        Right(10),
    ]);
    Table::new(layout, &SWEEP, sweep, |r| {
        let f = r.sweep.as_ref()?;
        Some(vec![
            r.scene.clone(),
            r.backend.clone(),
            r.shading.clone(),
            f.samples.to_string(),
            r.triangles.to_string(),
            ms(r.ms_median),
            ms(r.wall_ms_median),
            f.silhouette_px.to_string(),
            format!("{:.1}", f.area_error_px),
            format!("{:.3}", f.area_error_boundary_mean),
            f.disc_px.to_string(),
            f.shading_max_abs.to_string(),
            format!("{:.3}", f.shading_rmse),
        ])
    })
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
    /// The scaling run's records (`bench --scaling`); left out of the other files.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    scaling: &'a [ScalingRecord],
    /// The OBJ loader's loads (`bench --scaling`); left out of the other files.
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    loader: &'a [LoaderRecord],
}

/// The records a JSON file holds: a normal run's, an ablation's or a scaling run's.
#[derive(Default)]
pub(super) struct Sections<'a> {
    /// One record per scene and backend.
    pub records: &'a [Record],
    /// The ablation's configurations.
    pub ablation: &'a [AblationRecord],
    /// The scaling run's sizes.
    pub scaling: &'a [ScalingRecord],
    /// The scaling run's OBJ loads.
    pub loader: &'a [LoaderRecord],
}

/// An I/O error about `path`.
pub(super) fn io_error(path: &Path, message: impl ToString) -> Error {
    Error::io(path, message.to_string())
}

/// Writes the JSON file of a run, an ablation or a scaling run to `path`, with the device, the
/// environment and `(frames, warmup)`, and says so on stderr.
pub(super) fn write_json(
    path: &Path,
    device: &str,
    (frames, warmup): (u32, u32),
    sections: Sections,
) -> Result<()> {
    let Sections {
        records,
        ablation,
        scaling,
        loader,
    } = sections;
    let out = JsonOut {
        device,
        lp_num_threads: std::env::var("LP_NUM_THREADS").ok(),
        mesa_shader_cache_disable: std::env::var("MESA_SHADER_CACHE_DISABLE").ok(),
        frames,
        warmup,
        records,
        ablation,
        scaling,
        loader,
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
            "samples",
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
            "unit_ns",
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
