//! The sweep's time-against-error plot (`--plot`), drawn with plotters into an RGB buffer
//! and saved as a PNG through `image`.

use super::records::Record;
use super::report::io_error;
use fiatlux::Result;
use std::path::{Path, PathBuf};

/// Draws a `w` x `h` plot with `draw` into an RGB buffer and saves it as a PNG at `path`
/// (through `image`, so that plotters' own, older image encoder stays out).
pub(super) fn draw_png(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(
        &plotters::drawing::DrawingArea<
            plotters::backend::BitMapBackend<'_>,
            plotters::coord::Shift,
        >,
    ) -> Result<()>,
) -> Result<()> {
    use plotters::drawing::IntoDrawingArea as _;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root =
            plotters::backend::BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root)?;
        root.present()
            .map_err(|e| io_error(path, format!("drawing the plot: {e}")))?;
    }
    let image = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| io_error(path, "plot buffer of the wrong size"))?;
    image.save(path).map_err(|e| io_error(path, e))
}

/// Draws the series legend of `chart` at `position`, in the one style of the bench's plots.
pub(super) fn legend<'a, DB, CT>(
    chart: &mut plotters::chart::ChartContext<'a, DB, CT>,
    position: plotters::chart::SeriesLabelPosition,
) -> std::result::Result<(), String>
where
    DB: plotters::backend::DrawingBackend + 'a,
    CT: plotters::coord::CoordTranslate,
{
    use plotters::style::{Color as _, BLACK, WHITE};
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}

/// Finds a TrueType sans-serif font for the plot's labels and registers it with plotters, once.
///
/// plotters draws text only through a font backend; with none it panics.  The font is looked
/// up where the XDG Base Directory specification keeps shared data (`$XDG_DATA_DIRS`, by
/// default /usr/local/share and /usr/share, each with `fonts/` below); Debian's
/// fonts-dejavu-core installs DejaVuSans.ttf there.  Without one the plot has no text.
pub(super) fn plot_font() -> bool {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        let dirs = std::env::var("XDG_DATA_DIRS")
            .ok()
            .filter(|d| !d.is_empty())
            .unwrap_or_else(|| "/usr/local/share:/usr/share".into());
        const NAMES: [&str; 4] = [
            "DejaVuSans.ttf",
            "LiberationSans-Regular.ttf",
            "NotoSans-Regular.ttf",
            "FreeSans.ttf",
        ];
        fn find(dir: &Path, depth: u32) -> Option<PathBuf> {
            let entries = std::fs::read_dir(dir).ok()?;
            let mut subdirs = Vec::new();
            for e in entries.flatten() {
                let p = e.path();
                if p.is_dir() {
                    subdirs.push(p);
                } else if p
                    .file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| NAMES.contains(&n))
                {
                    return Some(p);
                }
            }
            subdirs.sort();
            (depth > 0)
                .then(|| subdirs.iter().find_map(|d| find(d, depth - 1)))
                .flatten()
        }
        let found = dirs
            .split(':')
            .find_map(|d| find(&Path::new(d).join("fonts"), 4));
        let Some(bytes) = found.and_then(|p| std::fs::read(p).ok()) else {
            return false;
        };
        // plotters keeps fonts for the life of the process; this happens once.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, bytes)
            .is_ok()
    })
}

/// Draws the sweep records as a PNG: frame time against the area-weighted silhouette error
/// (left) and against shading error (right), one series per backend, shading model and
/// sample count, both error axes logarithmic (zero errors are drawn at the axis floor).
pub fn plot(records: &[Record], path: &Path) -> Result<()> {
    let text = plot_font();
    draw_plot(records, path, text)
}

/// [`plot`], with the labels and the mesh when `text` (a font is registered).
fn draw_plot(records: &[Record], path: &Path, text: bool) -> Result<()> {
    use plotters::prelude::*;
    let err = |e: String| io_error(path, format!("drawing the plot: {e}"));
    // (label, colour, points (ms, silhouette, rmse, level)).
    type Series = (String, RGBColor, Vec<(f64, f64, f64, u32)>);
    let mut series: Vec<Series> = Vec::new();
    let palette = [
        RGBColor(200, 60, 40),
        RGBColor(40, 110, 200),
        RGBColor(60, 160, 70),
        RGBColor(150, 80, 170),
        RGBColor(200, 140, 20),
        RGBColor(20, 160, 160),
        RGBColor(230, 90, 160),
        RGBColor(110, 110, 110),
    ];
    for r in records {
        let Some(f) = &r.sweep else { continue };
        let label = match f.samples {
            0 | 1 => format!("{} {}", r.backend, r.shading),
            n => format!("{} {} {n}x", r.backend, r.shading),
        };
        let idx = match series.iter().position(|s| s.0 == label) {
            Some(i) => i,
            None => {
                let colour = palette[series.len() % palette.len()];
                series.push((label, colour, Vec::new()));
                series.len() - 1
            }
        };
        series[idx]
            .2
            .push((r.ms_median, f.area_error_px, f.shading_rmse, f.level));
    }
    if series.is_empty() {
        return Err(io_error(path, "no sweep records to plot (run the sweep)"));
    }
    let all = || series.iter().flat_map(|s| s.2.iter());
    let x_max = all().map(|p| p.0).fold(0.0, f64::max) * 1.1 + 1e-3;
    // Log axes from half the smallest non-zero error to twice the largest; a zero error is
    // drawn at the floor.
    let range = |values: Vec<f64>, zero_floor: f64| {
        let lo = values
            .iter()
            .copied()
            .filter(|&v| v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(0.0, f64::max);
        let lo = if lo.is_finite() { lo * 0.5 } else { zero_floor };
        (lo, (hi * 2.0).max(lo * 10.0))
    };
    let ranges = [
        range(all().map(|p| p.1).collect(), 0.5),
        range(all().map(|p| p.2).collect(), 0.01),
    ];
    draw_png(path, (1400, 560), |root| {
        let panels = root.split_evenly((1, 2));
        for (k, panel) in panels.iter().enumerate() {
            let (y_floor, y_top) = ranges[k];
            let what = if k == 0 {
                "silhouette error (area-weighted, pixels)"
            } else {
                "shading error (RMSE, 1/255)"
            };
            let mut b = ChartBuilder::on(panel);
            b.margin(14)
                .x_label_area_size(if text { 44 } else { 8 })
                .y_label_area_size(if text { 70 } else { 8 });
            if text {
                b.caption(
                    format!("icosphere levels vs the analytic sphere: {what}"),
                    ("sans-serif", 17),
                );
            }
            let mut chart = b
                .build_cartesian_2d(0.0..x_max, (y_floor..y_top).log_scale())
                .map_err(|e| err(e.to_string()))?;
            // Without a font there is no mesh either: plotters lays out its labels even when
            // asked for none.
            if text {
                let mut mesh = chart.configure_mesh();
                mesh.x_desc("frame time (ms, GPU timestamps; cpu: wall time)")
                    .y_desc(what)
                    .y_label_formatter(&|v| {
                        if *v >= 10.0 {
                            format!("{v:.0}")
                        } else {
                            // Log ticks such as 0.3 carry binary noise: three decimals at most.
                            format!("{}", (v * 1000.0).round() / 1000.0)
                        }
                    });
                mesh.draw().map_err(|e| err(e.to_string()))?;
            }
            for (label, colour, points) in &series {
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .map(|p| (p.0, if k == 0 { p.1 } else { p.2 }.max(y_floor)))
                    .collect();
                let line = chart
                    .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                    .map_err(|e| err(e.to_string()))?;
                if text {
                    let c = *colour;
                    line.label(label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                }
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                    .map_err(|e| err(e.to_string()))?;
                if text && (label.ends_with("phong") || label.ends_with('x')) {
                    chart
                        .draw_series(
                            points.iter().zip(&pts).map(|(p, &xy)| {
                                Text::new(format!("L{}", p.3), xy, ("sans-serif", 13))
                            }),
                        )
                        .map_err(|e| err(e.to_string()))?;
                }
            }
            if text {
                legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(err)?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::SweepFigures;

    #[test]
    fn plot_draws_with_and_without_a_font() {
        let dir = std::env::temp_dir().join(format!("fiatlux-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let records: Vec<Record> = (0..3)
            .flat_map(|level| {
                ["flat", "phong"].map(|shading| Record {
                    scene: format!("icosphere-L{level}"),
                    backend: "gpu".into(),
                    shading: shading.into(),
                    ms_median: 1.0 + level as f64,
                    sweep: Some(SweepFigures {
                        level,
                        samples: 1 + 3 * (shading == "phong") as u32,
                        area_error_px: 100.0 / (1 + level) as f64,
                        silhouette_px: 1000 >> (3 * level),
                        shading_rmse: 4.0 / (1 + level) as f64,
                        ..Default::default()
                    }),
                    ..Default::default()
                })
            })
            .collect();
        let bare = dir.join("bare.png");
        draw_plot(&records, &bare, false).unwrap();
        assert_eq!(image::open(&bare).unwrap().width(), 1400);
        let labelled = dir.join("labelled.png");
        plot(&records, &labelled).unwrap();
        assert!(labelled.exists());
        assert!(draw_plot(&[], &bare, false).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
