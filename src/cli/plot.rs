//! Error-against-cost charts as SVG (plotters, pure Rust; text laid out with the bundled DejaVu
//! Sans Mono through ab_glyph, so no system font is needed), and writing a set of output files
//! whole or not at all.

use super::CliError;
use anyhow::{anyhow, Context};
use plotters::prelude::*;
use std::path::Path;

/// One point of a sweep.
#[derive(Clone, Debug)]
pub struct Point {
    pub method: &'static str,
    pub dt: f64,
    /// Cost (CPU s per simulated s, or ns per spring-step) and error (rad, or m); an error of
    /// infinity: the run blew up.
    pub cost: f64,
    pub error: f64,
}

/// The bundled font (DejaVu Sans Mono; its licence is `fonts/DejaVu-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("fonts/DejaVuSansMono.ttf");
const FAMILY: &str = "soft_skin-mono";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font (checked by the test below).
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// One method's points, in sweep order.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Runs that blew up (infinite error), at this cost.
    pub failed: Vec<f64>,
}

impl Series {
    /// The points grouped by method, in order of first appearance.
    pub fn by_method(points: &[Point]) -> Vec<Series> {
        let mut out: Vec<Series> = Vec::new();
        for p in points {
            let i = match out.iter().position(|s| s.name == p.method) {
                Some(i) => i,
                None => {
                    out.push(Series {
                        name: p.method.to_string(),
                        points: Vec::new(),
                        failed: Vec::new(),
                    });
                    out.len() - 1
                }
            };
            if p.error.is_finite() {
                out[i].points.push((p.cost, p.error));
            } else {
                out[i].failed.push(p.cost);
            }
        }
        out
    }
}

pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// The Pareto front, by increasing cost.
    pub front: Vec<(f64, f64)>,
    pub default: Option<(f64, f64)>,
}

impl Chart {
    /// A chart of `points` (by method), with the Pareto front (indices) and the default point.
    pub fn of(
        title: String,
        x_label: &str,
        y_label: &str,
        points: &[Point],
        front: &[usize],
        default: Option<usize>,
    ) -> Chart {
        let at = |i: usize| (points[i].cost, points[i].error);
        Chart {
            title,
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Series::by_method(points),
            front: front.iter().map(|&i| at(i)).collect(),
            default: default.map(at),
        }
    }
}

/// Decade bounds around every value (log axes).
fn decades(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite() && *x > 0.0) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let lo = 10f64.powf(lo.log10().floor());
    let hi = 10f64.powf(hi.log10().ceil());
    (lo, if hi > lo { hi } else { lo * 10.0 })
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Something drawn with plotters on any backend, at a fixed size.
pub trait Drawing {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String>;
}

/// The drawing as an SVG document.
pub fn svg(c: &impl Drawing) -> Result<String, String> {
    let mut out = String::new();
    c.draw(SVGBackend::with_string(&mut out, c.size()).into_drawing_area())?;
    Ok(out)
}

/// The same drawing as a PNG, into a temporary file in `dir` (renamed into place by
/// [`write_all`]).
pub fn png(c: &impl Drawing, dir: &Path) -> Result<tempfile::NamedTempFile, CliError> {
    let f = tempfile::Builder::new()
        .suffix(".png")
        .tempfile_in(dir)
        .with_context(|| format!("cannot write in {}", dir.display()))?;
    c.draw(BitMapBackend::new(f.path(), c.size()).into_drawing_area())
        .map_err(|e| anyhow!("cannot draw {}: {e}", f.path().display()))?;
    Ok(f)
}

/// The chart: log–log, one line with markers per method, the Pareto front dashed, the
/// default settings ringed, runs that blew up as crosses along the top.
impl Drawing for Chart {
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        draw(root, self)
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &Chart,
) -> Result<(), String> {
    register_font();
    {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let xs = c
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0).chain(s.failed.iter().copied()));
        let ys = c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1));
        let (x0, x1) = decades(xs);
        let (y0, y1) = decades(ys);
        let font = |size: u32| (FAMILY, size).into_font();
        let mut chart = ChartBuilder::on(&root)
            .caption(&c.title, font(18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(&c.x_label)
            .y_desc(&c.y_label)
            .label_style(font(13))
            .axis_desc_style(font(14))
            .x_label_formatter(&|x| format!("{x:.0e}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(|x| e(&x))?;
        for (k, s) in c.series.iter().enumerate() {
            let col = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().copied(),
                    col.stroke_width(2),
                ))
                .map_err(|x| e(&x))?
                .label(&s.name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2))
                });
            chart
                .draw_series(s.points.iter().map(|&p| Circle::new(p, 4, col.filled())))
                .map_err(|x| e(&x))?;
            chart
                .draw_series(
                    s.failed
                        .iter()
                        .map(|&x| Cross::new((x, y1), 6, col.stroke_width(2))),
                )
                .map_err(|x| e(&x))?;
        }
        if c.front.len() > 1 {
            chart
                .draw_series(DashedLineSeries::new(
                    c.front.iter().copied(),
                    8,
                    5,
                    BLACK.stroke_width(1),
                ))
                .map_err(|x| e(&x))?
                .label("Pareto front")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
        }
        if let Some(d) = c.default {
            chart
                .draw_series(std::iter::once(Circle::new(d, 10, BLACK.stroke_width(2))))
                .map_err(|x| e(&x))?
                .label("default")
                .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
        }
        if c.series.iter().any(|s| !s.failed.is_empty()) {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(|x| e(&x))?
                .label("× blew up (at its cost)")
                .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK));
        }
        chart
            .configure_series_labels()
            .label_font(font(13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    Ok(())
}

/// A grid of heat-map panels (rows × columns), each a log–log grid of cells coloured by
/// category, with an optional curve per row drawn over the row's panels.
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub rows: Vec<String>,
    pub cols: Vec<String>,
    /// Category per cell, indexed `((row × cols + col) × xs + x) × ys + y`.
    pub cells: Vec<u8>,
    /// Category names and colours.
    pub legend: Vec<(String, (u8, u8, u8))>,
    pub curve_label: String,
    pub curves: Vec<Option<Vec<(f64, f64)>>>,
}

/// Cell edges of a log grid: geometric midpoints, and half a step beyond each end (a decade
/// either side of a single value).
fn log_edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] / 10f64.sqrt(), v[0] * 10f64.sqrt()];
    }
    let mut e = vec![v[0] * (v[0] / v[1]).sqrt()];
    e.extend(v.windows(2).map(|w| (w[0] * w[1]).sqrt()));
    let n = v.len();
    e.push(v[n - 1] * (v[n - 1] / v[n - 2]).sqrt());
    e
}

const PANEL: (u32, u32) = (340, 260);
const HEAD: u32 = 70;

fn heat_map_size(h: &HeatMap) -> (u32, u32) {
    (
        PANEL.0 * h.cols.len().max(1) as u32,
        HEAD + PANEL.1 * h.rows.len().max(1) as u32,
    )
}

impl Drawing for HeatMap {
    fn size(&self) -> (u32, u32) {
        heat_map_size(self)
    }
    fn draw<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        draw_heat_map(root, self)
    }
}

fn draw_heat_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    h: &HeatMap,
) -> Result<(), String> {
    register_font();
    let e = |e: &dyn std::fmt::Display| e.to_string();
    let font = |size: u32| (FAMILY, size).into_font();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let (head, body) = root.split_vertically(HEAD);
    head.draw_text(&h.title, &font(18).into_text_style(&head), (15, 8))
        .map_err(|x| e(&x))?;
    let mut x = 15;
    for (name, (r, g, b)) in &h.legend {
        head.draw(&Rectangle::new(
            [(x, 40), (x + 16, 56)],
            RGBColor(*r, *g, *b).filled(),
        ))
        .map_err(|x| e(&x))?;
        head.draw_text(name, &font(14).into_text_style(&head), (x + 22, 40))
            .map_err(|x| e(&x))?;
        x += 30 + 9 * name.chars().count() as i32;
    }
    if h.curves.iter().any(|c| c.is_some()) {
        head.draw(&PathElement::new(
            vec![(x, 48), (x + 24, 48)],
            BLACK.stroke_width(2),
        ))
        .map_err(|x| e(&x))?;
        head.draw_text(
            &h.curve_label,
            &font(14).into_text_style(&head),
            (x + 30, 40),
        )
        .map_err(|x| e(&x))?;
    }
    let (xe, ye) = (log_edges(&h.xs), log_edges(&h.ys));
    let (nx, ny, nc) = (h.xs.len(), h.ys.len(), h.cols.len());
    let panels = body.split_evenly((h.rows.len().max(1), nc.max(1)));
    for (r, row) in h.rows.iter().enumerate() {
        for (c, col) in h.cols.iter().enumerate() {
            let area = &panels[r * nc + c];
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{row} · {col}"), font(13))
                .margin(6)
                .x_label_area_size(34)
                .y_label_area_size(52)
                .build_cartesian_2d((xe[0]..xe[nx]).log_scale(), (ye[0]..ye[ny]).log_scale())
                .map_err(|x| e(&x))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(&h.x_label)
                .y_desc(&h.y_label)
                .label_style(font(11))
                .axis_desc_style(font(11))
                .x_labels(4)
                .y_labels(4)
                .x_label_formatter(&|x| format!("{x:.0e}"))
                .y_label_formatter(&|y| format!("{y:.0e}"))
                .draw()
                .map_err(|x| e(&x))?;
            let base = (r * nc + c) * nx * ny;
            let (xe, ye) = (&xe, &ye);
            chart
                .draw_series((0..nx).flat_map(|i| {
                    (0..ny).map(move |j| {
                        let k = h.cells.get(base + i * ny + j).copied().unwrap_or(0) as usize;
                        let (cr, cg, cb) = h.legend.get(k).map_or((128, 128, 128), |l| l.1);
                        Rectangle::new(
                            [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                            RGBColor(cr, cg, cb).filled(),
                        )
                    })
                }))
                .map_err(|x| e(&x))?;
            if let Some(Some(curve)) = h.curves.get(r) {
                chart
                    .draw_series(LineSeries::new(
                        curve
                            .iter()
                            .copied()
                            .filter(|p| p.1 > 0.0 && p.1.is_finite())
                            .map(|(x, y)| (x, y.clamp(ye[0], ye[ny]))),
                        BLACK.stroke_width(2),
                    ))
                    .map_err(|x| e(&x))?;
            }
        }
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Writes every `(name, contents)` into `dir`: each goes to a temporary file there first, and
/// all are renamed into place only once all are written, so that a failure leaves none behind.
pub fn write_all(
    dir: &Path,
    files: &[(String, String)],
    drawn: Vec<(String, tempfile::NamedTempFile)>,
) -> Result<(), CliError> {
    let mut staged: Vec<(tempfile::NamedTempFile, std::path::PathBuf)> =
        drawn.into_iter().map(|(n, f)| (f, dir.join(n))).collect();
    for (name, text) in files {
        let mut f = tempfile::NamedTempFile::new_in(dir)
            .with_context(|| format!("cannot write in {}", dir.display()))?;
        use std::io::Write;
        f.write_all(text.as_bytes())
            .with_context(|| format!("cannot write {}", dir.join(name).display()))?;
        staged.push((f, dir.join(name)));
    }
    for (f, path) in staged {
        // Temporary files are made owner-only; an output file is for everyone to read.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = f
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        f.persist(&path)
            .map_err(|e| anyhow!("cannot write {}: {}", path.display(), e.error))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_font_loads_and_a_chart_has_its_parts() {
        assert!(plotters::style::register_font("check", FontStyle::Normal, FONT).is_ok());
        let c = Chart {
            title: "t".into(),
            x_label: "cost".into(),
            y_label: "error".into(),
            series: vec![Series {
                name: "rk4".into(),
                points: vec![(1e-3, 1e-6), (1e-2, 1e-9)],
                failed: vec![1e-4],
            }],
            front: vec![(1e-3, 1e-6), (1e-2, 1e-9)],
            default: Some((1e-3, 1e-6)),
        };
        let s = svg(&c).unwrap();
        assert!(s.starts_with("<svg"));
        for part in ["rk4", "Pareto front", "default", "blew up", "cost", "error"] {
            assert!(s.contains(part), "{part}");
        }
    }
}
