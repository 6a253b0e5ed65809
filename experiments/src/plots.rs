//! Plots with plotters, PNG and SVG, using a font compiled into the binary (no system font).
//!
//! - MDS maps: one colour per class, welded shapes as hollow markers (the paper's Figs. 10–13).
//! - ROC curves of all methods on one plot: FRR against FAR, with the EER diagonal.
//! - Heat maps of distance matrices with the classes in blocks, named on both axes, and a
//!   colour scale in the matrix's units.
//! - The joint distance's Pareto frontiers (Fig. 7) and morphs (Fig. 8), for `tisim pareto`.

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::store::write_atomic;
use eval::{DistanceMatrix, MdsEmbedding, RocCurve};

const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Ubuntu Light, shipped inside the epaint_default_fonts crate (Ubuntu Font Licence).
        if plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_err()
        {
            unreachable!("the bundled font is a valid TrueType font");
        }
    });
}

/// Distinguishable colours (Tableau 10).
const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Colour `k` of the palette, cycled (for classes; curves take a [`pen`]).
fn palette(k: usize) -> RGBColor {
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    RGBColor(r, g, b)
}

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plotting failed: {e}")
}

/// Something that can be drawn on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// Draws `figure` into each requested format: `stem.png` and/or `stem.svg`.
fn render(stem: &Path, formats: &[String], size: (u32, u32), figure: &impl Figure) -> Result<()> {
    register_font();
    for format in formats {
        // Appended, not `with_extension`: a stem may hold a dot ("heatmap-joint-lambda-0.01").
        let mut path = stem.as_os_str().to_owned();
        path.push(format!(".{format}"));
        let path = std::path::PathBuf::from(path);
        let present = |r: Result<(), String>| r.map_err(|e| anyhow!("{}: {e}", path.display()));
        match format.as_str() {
            "png" => {
                let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
                {
                    let area = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                    figure.draw(&area)?;
                    present(area.present().map_err(|e| e.to_string()))?;
                }
                write_atomic(&path, &png_bytes(&rgb, size).map_err(err)?)?;
            }
            "svg" => {
                let area = SVGBackend::new(&path, size).into_drawing_area();
                figure.draw(&area)?;
                present(area.present().map_err(|e| e.to_string()))?;
            }
            other => return Err(anyhow!("unknown plot format {other}")),
        }
    }
    Ok(())
}

/// An RGB image as PNG bytes, by the `png` crate (plotters' own encoder would bring in the
/// whole `image` crate for this one format). The adaptive row filter is `image`'s choice: the
/// `png` crate's default (every row `Sub`) makes plots about three times larger.
fn png_bytes(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>, png::EncodingError> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(bytes)
}

/// How curve `k` of `n` is drawn: its own colour (the palette's ten, or `n` evenly spread
/// hues for more than forty curves) and, past ten, its own dash, so that every legend entry
/// names one curve (a plot of twelve methods had six colours twice before).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pen {
    color: RGBColor,
    /// Dash and gap lengths in pixels; `None` for a solid line.
    dash: Option<(u32, u32)>,
}

/// The dashes after solid, for curves past the palette's ten.
const DASHES: [(u32, u32); 3] = [(10, 5), (2, 4), (18, 6)];

fn pen(k: usize, n: usize) -> Pen {
    let per_dash = PALETTE.len();
    if n > per_dash * (1 + DASHES.len()) {
        // Too many for the palette's colours and dashes: one hue each, dashes alternating.
        let hue = HSLColor(k as f64 / n as f64, 0.75, 0.42)
            .to_backend_color()
            .rgb;
        let dash = (k % 2 == 1).then_some(DASHES[0]);
        return Pen {
            color: RGBColor(hue.0, hue.1, hue.2),
            dash,
        };
    }
    Pen {
        color: palette(k),
        dash: (k >= per_dash).then(|| DASHES[k / per_dash - 1]),
    }
}

impl Pen {
    fn style(self) -> ShapeStyle {
        self.color.stroke_width(2)
    }

    /// The polyline through `points` in this pen.
    fn draw<'a, DB: DrawingBackend + 'a>(
        self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        points: Vec<(f64, f64)>,
    ) -> Result<()> {
        match self.dash {
            None => chart.draw_series(LineSeries::new(points, self.style())),
            Some((dash, gap)) => {
                chart.draw_series(DashedLineSeries::new(points, dash, gap, self.style()))
            }
        }
        .map_err(err)?;
        Ok(())
    }
}

/// What a legend entry shows before its label.
#[derive(Debug, Clone, Copy)]
enum Key {
    /// A filled marker (a class's shapes).
    Dot(RGBColor),
    /// A hollow marker (welded shapes).
    Ring(RGBColor),
    /// A line (a curve).
    Line(Pen),
}

/// Draws the legend in a column at the right of `area`, as wide as its longest label, and
/// returns the area left for the chart: outside the plot, a legend hides no data.
fn legend_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Key)],
) -> Result<DrawingArea<DB, Shift>> {
    if entries.is_empty() {
        return Ok(area.clone());
    }
    let font = TextStyle::from((FONT, 14).into_font());
    let widest = entries
        .iter()
        .map(|(label, _)| area.estimate_text_size(label, &font).map_or(0, |(w, _)| w))
        .max()
        .unwrap_or(0);
    let (width, _) = area.dim_in_pixel();
    let column = (widest + 52).min(width / 2);
    let (chart, legend) = area.split_horizontally(width - column);
    let row = 22;
    for (k, (label, key)) in entries.iter().enumerate() {
        let y = 56 + row * k as i32;
        let (x0, x1) = (6, 34);
        match *key {
            Key::Dot(color) => legend.draw(&Circle::new((20, y), 5, color.filled())),
            Key::Ring(color) => legend.draw(&Circle::new((20, y), 5, color.stroke_width(2))),
            Key::Line(pen) => match pen.dash {
                None => legend.draw(&PathElement::new(vec![(x0, y), (x1, y)], pen.style())),
                Some((dash, gap)) => legend.draw(&DashedPathElement::new(
                    vec![(x0, y), (x1, y)],
                    dash,
                    gap,
                    pen.style(),
                )),
            },
        }
        .map_err(err)?;
        let style = font
            .clone()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        legend
            .draw(&Text::new(label.clone(), (x1 + 8, y), style))
            .map_err(err)?;
    }
    Ok(chart)
}

fn sorted_classes(matrix: &DistanceMatrix) -> Vec<String> {
    let mut classes: Vec<String> = matrix.classes().to_vec();
    classes.sort();
    classes.dedup();
    classes
}

fn padded_range(values: &[f64]) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let pad = 0.08 * (hi - lo).max(1e-9);
    (lo - pad)..(hi + pad)
}

struct MdsMap<'a> {
    title: String,
    matrix: &'a DistanceMatrix,
    embedding: &'a MdsEmbedding,
}

impl Figure for MdsMap<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        let coordinate =
            |i: usize, k: usize| self.embedding.coordinates[i].get(k).copied().unwrap_or(0.0);
        let n = self.matrix.len();
        let xs: Vec<f64> = (0..n).map(|i| coordinate(i, 0)).collect();
        let ys: Vec<f64> = (0..n).map(|i| coordinate(i, 1)).collect();
        let classes = sorted_classes(self.matrix);
        let mut entries: Vec<(String, Key)> = classes
            .iter()
            .enumerate()
            .map(|(k, class)| (class.clone(), Key::Dot(palette(k))))
            .collect();
        if self.matrix.welded().iter().any(|&w| w) {
            entries.push(("welded".into(), Key::Ring(BLACK)));
        }
        let plot = legend_column(area, &entries)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, (FONT, 20))
            .margin(12)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(padded_range(&xs), padded_range(&ys))
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style((FONT, 13))
            .draw()
            .map_err(err)?;
        for (k, class) in classes.iter().enumerate() {
            let color = palette(k);
            let members: Vec<usize> = (0..n)
                .filter(|&i| &self.matrix.classes()[i] == class)
                .collect();
            let solid = members
                .iter()
                .filter(|&&i| !self.matrix.welded()[i])
                .map(|&i| Circle::new((xs[i], ys[i]), 6, color.filled()));
            chart.draw_series(solid).map_err(err)?;
            let hollow = members
                .iter()
                .filter(|&&i| self.matrix.welded()[i])
                .map(|&i| Circle::new((xs[i], ys[i]), 6, color.stroke_width(2)));
            chart.draw_series(hollow).map_err(err)?;
        }
        Ok(())
    }
}

/// The 2-D classical MDS map of one method's distances.
pub fn mds_map(
    stem: &Path,
    formats: &[String],
    method: &str,
    matrix: &DistanceMatrix,
    embedding: &MdsEmbedding,
) -> Result<()> {
    let title = format!(
        "{method}: classical MDS, {:.0}% of variance (hollow: welded)",
        100.0 * embedding.explained
    );
    render(
        stem,
        formats,
        (950, 700),
        &MdsMap {
            title,
            matrix,
            embedding,
        },
    )
}

struct RocPlot<'a> {
    curves: &'a [(String, RocCurve)],
    log_far: bool,
}

impl Figure for RocPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        // On the log axis FAR runs from one false acceptance (1 / different-class pairs) to 1;
        // a point with no false acceptance sits at that floor.
        let n_different = self
            .curves
            .iter()
            .map(|(_, c)| c.n_different)
            .max()
            .unwrap_or(1)
            .max(2);
        let floor = (1.0 / n_different as f64).log10();
        let far = |x: f64| {
            if self.log_far {
                x.max(1.0 / n_different as f64).log10()
            } else {
                x
            }
        };
        let (x_range, x_desc) = if self.log_far {
            (floor..0.0, "log10 FAR")
        } else {
            (0.0..1.0, "FAR")
        };
        let n = self.curves.len();
        let entries: Vec<(String, Key)> = self
            .curves
            .iter()
            .enumerate()
            .map(|(k, (name, curve))| {
                let label = format!("{name} (EER {:.2}%)", 100.0 * curve.eer);
                (label, Key::Line(pen(k, n)))
            })
            .collect();
        let plot = legend_column(area, &entries)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption("ROC: false rejection against false acceptance", (FONT, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x_range, 0.0..1.0)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("FRR")
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(BLACK.mix(0.05))
            .draw()
            .map_err(err)?;
        // The line FAR = FRR: each curve crosses it at its EER.
        let diagonal: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let t = if self.log_far {
                    10f64.powf(floor * (1.0 - k as f64 / 200.0))
                } else {
                    k as f64 / 200.0
                };
                (far(t), t)
            })
            .collect();
        chart
            .draw_series(LineSeries::new(diagonal, BLACK.mix(0.3)))
            .map_err(err)?;
        for (k, (_, curve)) in self.curves.iter().enumerate() {
            let points: Vec<(f64, f64)> =
                curve.points.iter().map(|p| (far(p.far), p.frr)).collect();
            pen(k, n).draw(&mut chart, points)?;
        }
        Ok(())
    }
}

/// The ROC curves of all methods on one plot, FAR on a linear or (`log_far`) a log axis.
pub fn roc_plot(
    stem: &Path,
    formats: &[String],
    curves: &[(String, RocCurve)],
    log_far: bool,
) -> Result<()> {
    render(stem, formats, (1000, 700), &RocPlot { curves, log_far })
}

struct HeatMap<'a> {
    title: String,
    matrix: &'a DistanceMatrix,
}

/// A perceptually ordered colour ramp from dark blue (0) to yellow (1).
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let ((t0, c0), (t1, c1)) = (STOPS[k - 1], STOPS[k]);
    let s = (t - t0) / (t1 - t0);
    let mix = |a: f64, b: f64| (a + s * (b - a)).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

impl Figure for HeatMap<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        let n = self.matrix.len();
        // Order by class, then name: classes form blocks on the diagonal.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            (&self.matrix.classes()[a], &self.matrix.names()[a])
                .cmp(&(&self.matrix.classes()[b], &self.matrix.names()[b]))
        });
        let max = self
            .matrix
            .values()
            .iter()
            .cloned()
            .fold(0.0, f64::max)
            .max(1e-300);
        let (width, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(width.saturating_sub(110));
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, (FONT, 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..n as f64, 0.0..n as f64)
            .map_err(err)?;
        chart
            .draw_series(
                (0..n)
                    .flat_map(|r| (0..n).map(move |c| (r, c)))
                    .map(|(r, c)| {
                        let value = self.matrix.get(order[r], order[c]) / max;
                        let y = (n - 1 - r) as f64;
                        Rectangle::new(
                            [(c as f64, y), (c as f64 + 1.0, y + 1.0)],
                            ramp(value).filled(),
                        )
                    }),
            )
            .map_err(err)?;
        // Block borders between classes, and each class's name beside its block on both axes.
        let mut boundaries = vec![0usize];
        for r in 1..n {
            if self.matrix.classes()[order[r]] != self.matrix.classes()[order[r - 1]] {
                boundaries.push(r);
            }
        }
        boundaries.push(n);
        let base = main.get_base_pixel();
        let label = |text: &str, (x, y): (i32, i32), anchor| {
            let style = TextStyle::from((FONT, 13).into_font())
                .color(&BLACK)
                .pos(anchor);
            main.draw(&Text::new(
                text.to_string(),
                (x - base.0, y - base.1),
                style,
            ))
            .map_err(err)
        };
        for w in boundaries.windows(2) {
            let (lo, hi) = (w[0] as f64, w[1] as f64);
            let (top, bottom) = (n as f64 - lo, n as f64 - hi);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(lo, bottom), (hi, top)],
                    WHITE.stroke_width(2),
                )))
                .map_err(err)?;
            let class = &self.matrix.classes()[order[w[0]]];
            let middle = 0.5 * (lo + hi);
            let (x, y) = chart.backend_coord(&(middle, 0.0));
            label(class, (x, y + 6), Pos::new(HPos::Center, VPos::Top))?;
            let (x, y) = chart.backend_coord(&(0.0, n as f64 - middle));
            label(class, (x - 6, y), Pos::new(HPos::Right, VPos::Center))?;
        }
        // The colour scale, in the matrix's units.
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(60)
            .margin_bottom(52)
            .margin_right(12)
            .y_label_area_size(62)
            .build_cartesian_2d(0.0..1.0, 0.0..max)
            .map_err(err)?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .y_label_formatter(&|v| {
                // Joint distances are squared relative lengths (10⁻⁵…); others are near 1.
                if !(1e-2..1e4).contains(&max) {
                    format!("{v:.2e}")
                } else {
                    format!("{v:.3}")
                }
            })
            .label_style((FONT, 12))
            .draw()
            .map_err(err)?;
        let steps = 100;
        scale
            .draw_series((0..steps).map(|k| {
                let (lo, hi) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
                Rectangle::new(
                    [(0.0, lo * max), (1.0, hi * max)],
                    ramp(0.5 * (lo + hi)).filled(),
                )
            }))
            .map_err(err)?;
        Ok(())
    }
}

/// A heat map of one distance matrix, classes in blocks named on both axes (dark: near,
/// yellow: far), with its colour scale.
pub fn heat_map(
    stem: &Path,
    formats: &[String],
    method: &str,
    matrix: &DistanceMatrix,
) -> Result<()> {
    let title = format!("{method}: distances, classes in blocks (dark = near)");
    render(stem, formats, (880, 800), &HeatMap { title, matrix })
}

struct FrontierPlot<'a> {
    method: &'a str,
    curves: &'a [(String, Vec<(f64, f64)>)],
}

impl Figure for FrontierPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        // Log-log: the terms span orders of magnitude along a sweep. Zeros (an exact fit) are
        // left out.
        let logs: Vec<Vec<(f64, f64)>> = self
            .curves
            .iter()
            .map(|(_, points)| {
                points
                    .iter()
                    .filter(|p| p.0 > 0.0 && p.1 > 0.0)
                    .map(|p| (p.0.log10(), p.1.log10()))
                    .collect()
            })
            .collect();
        let xs: Vec<f64> = logs.iter().flatten().map(|p| p.0).collect();
        let ys: Vec<f64> = logs.iter().flatten().map(|p| p.1).collect();
        let n = self.curves.len();
        let entries: Vec<(String, Key)> = (self.curves.iter().enumerate())
            .map(|(k, (name, _))| (name.clone(), Key::Line(pen(k, n))))
            .collect();
        let plot = legend_column(area, &entries)?;
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!(
                    "{}: Pareto frontiers (terms / probe diameter²)",
                    self.method
                ),
                (FONT, 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(padded_range(&xs), padded_range(&ys))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("log10 intrinsic distortion d_int")
            .y_desc("log10 extrinsic misfit d_ext")
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 15))
            .light_line_style(BLACK.mix(0.05))
            .draw()
            .map_err(err)?;
        for (k, points) in logs.iter().enumerate() {
            let pen = pen(k, n);
            pen.draw(&mut chart, points.clone())?;
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&p| Circle::new(p, 3, pen.color.filled())),
                )
                .map_err(err)?;
        }
        Ok(())
    }
}

/// The frontiers of named pairs on one plot (the paper's Fig. 7), log-log.
pub fn frontier_plot(
    stem: &Path,
    formats: &[String],
    method: &str,
    curves: &[(String, Vec<(f64, f64)>)],
) -> Result<()> {
    render(stem, formats, (1000, 650), &FrontierPlot { method, curves })
}

struct MorphPicture<'a> {
    label: &'a str,
    morph: &'a crate::methods::Morph,
}

impl Figure for MorphPicture<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        let points = &self.morph.frontier.points;
        let shown: Vec<usize> = if points.len() <= 5 {
            (0..points.len()).collect()
        } else {
            (0..5).map(|k| k * (points.len() - 1) / 4).collect()
        };
        // Seen along the model's least principal axis: its two widest directions in the plane.
        let (centre, axes) = icp::principal_frame(&self.morph.model_points);
        let project = |p: [f64; 3]| {
            let d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
            let along = |a: [f64; 3]| d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
            (along(axes[1]), along(axes[0]))
        };
        let model: Vec<(f64, f64)> = self
            .morph
            .model_points
            .iter()
            .map(|&p| project(p))
            .collect();
        let mut all = model.clone();
        for &k in &shown {
            all.extend(points[k].z.iter().map(|&p| project(p)));
        }
        let xs: Vec<f64> = all.iter().map(|p| p.0).collect();
        let ys: Vec<f64> = all.iter().map(|p| p.1).collect();
        let (x_range, y_range) = (padded_range(&xs), padded_range(&ys));
        let (title, panels) = area.split_vertically(40);
        title
            .titled(
                &format!(
                    "{}: the probe (blue) deformed towards the model's samples (red) as λ grows",
                    self.label
                ),
                (FONT, 18),
            )
            .map_err(err)?;
        let panels = panels.split_evenly((1, shown.len()));
        for (panel, &k) in panels.iter().zip(&shown) {
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("λ = {:.3}", points[k].lambda), (FONT, 15))
                .margin(6)
                .build_cartesian_2d(x_range.clone(), y_range.clone())
                .map_err(err)?;
            chart
                .draw_series(
                    model
                        .iter()
                        .map(|&p| Circle::new(p, 2, RGBColor(214, 39, 40).mix(0.6).filled())),
                )
                .map_err(err)?;
            let z: Vec<(f64, f64)> = points[k].z.iter().map(|&p| project(p)).collect();
            let edges = self
                .morph
                .probe_triangles
                .iter()
                .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]);
            chart
                .draw_series(edges.map(|(a, b)| {
                    PathElement::new(
                        vec![z[a as usize], z[b as usize]],
                        RGBColor(31, 119, 180).stroke_width(1),
                    )
                }))
                .map_err(err)?;
        }
        Ok(())
    }
}

/// The deformed probe at five λ values over the model (the paper's Fig. 8).
pub fn morph_picture(
    stem: &Path,
    formats: &[String],
    label: &str,
    morph: &crate::methods::Morph,
) -> Result<()> {
    render(stem, formats, (1500, 520), &MorphPicture { label, morph })
}

/// One row of a sweep: the swept value's label and position on the x axis, and its figures.
pub struct SweepPoint {
    /// The value as written in the config.
    pub label: String,
    /// Its x position: the value (log10 of it on a log axis) or, for names, its index.
    pub x: f64,
    /// EER in %, over all shapes.
    pub eer: f64,
    /// EER in % without the welded variants, if there are any.
    pub eer_unwelded: Option<f64>,
    /// What the time panel shows: the method's cost a pair in core-seconds, or the describe
    /// and compare seconds of this run (the sweep's `cost_desc` says which).
    pub cost: f64,
}

struct SweepPlot<'a> {
    title: String,
    x_desc: String,
    /// The time panel's axis: what the points' `cost` is.
    cost_desc: String,
    /// Whether x is an index into the labels (names, not numbers).
    categorical: bool,
    points: &'a [SweepPoint],
}

impl Figure for SweepPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        area.fill(&WHITE).map_err(err)?;
        let titled = area.titled(&self.title, (FONT, 20)).map_err(err)?;
        let (left, right) = titled.split_horizontally(titled.dim_in_pixel().0 / 2);
        let xs: Vec<f64> = self.points.iter().map(|p| p.x).collect();
        let x_range = if self.categorical {
            -0.5..self.points.len() as f64 - 0.5
        } else {
            padded_range(&xs)
        };
        let labels: Vec<(f64, String)> =
            self.points.iter().map(|p| (p.x, p.label.clone())).collect();
        let categorical = self.categorical;
        let x_label = move |x: &f64| -> String {
            if categorical {
                labels
                    .iter()
                    .find(|(at, _)| (at - x).abs() < 1e-9)
                    .map(|(_, l)| l.clone())
                    .unwrap_or_default()
            } else {
                format!("{x:.2}")
            }
        };
        let panels: [(&DrawingArea<DB, Shift>, &str); 2] =
            [(&left, "EER %"), (&right, self.cost_desc.as_str())];
        for (panel, (side, y_desc)) in panels.into_iter().enumerate() {
            let series: Vec<(String, Vec<(f64, f64)>)> = if panel == 0 {
                let mut series = vec![(
                    "EER".to_string(),
                    self.points.iter().map(|p| (p.x, p.eer)).collect(),
                )];
                let unwelded: Vec<(f64, f64)> = self
                    .points
                    .iter()
                    .filter_map(|p| p.eer_unwelded.map(|e| (p.x, e)))
                    .collect();
                if !unwelded.is_empty() {
                    series.push(("EER without welded".to_string(), unwelded));
                }
                series
            } else {
                vec![(
                    self.cost_desc.clone(),
                    self.points.iter().map(|p| (p.x, p.cost)).collect(),
                )]
            };
            let ys: Vec<f64> = series
                .iter()
                .flat_map(|(_, s)| s.iter().map(|p| p.1))
                .collect();
            let top = ys.iter().cloned().fold(0.0, f64::max).max(1e-9) * 1.1;
            let n = series.len();
            let entries: Vec<(String, Key)> = (series.iter().enumerate())
                .map(|(k, (name, _))| (name.clone(), Key::Line(pen(k, n))))
                .collect();
            let plot = legend_column(side, &entries)?;
            let mut chart = ChartBuilder::on(&plot)
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(x_range.clone(), 0.0..top)
                .map_err(err)?;
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(self.x_desc.as_str())
                .y_desc(y_desc)
                .x_label_formatter(&x_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .light_line_style(BLACK.mix(0.05));
            if categorical {
                mesh.x_labels(self.points.len() * 2 + 1);
            }
            mesh.draw().map_err(err)?;
            for (k, (_, points)) in series.into_iter().enumerate() {
                let pen = pen(k, n);
                pen.draw(&mut chart, points.clone())?;
                chart
                    .draw_series(
                        points
                            .iter()
                            .map(|&p| Circle::new(p, 4, pen.color.filled())),
                    )
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

/// EER (and without welded variants) and cost (or time) against a swept parameter, in two
/// panels.
pub fn sweep_plot(
    stem: &Path,
    formats: &[String],
    title: &str,
    x_desc: &str,
    cost_desc: &str,
    categorical: bool,
    points: &[SweepPoint],
) -> Result<()> {
    let figure = SweepPlot {
        title: title.to_string(),
        x_desc: x_desc.to_string(),
        cost_desc: cost_desc.to_string(),
        categorical,
        points,
    };
    render(stem, formats, (1400, 500), &figure)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_curve_has_its_own_pen() {
        for n in [1, 6, 10, 12, 28, 40, 41, 100] {
            let pens: Vec<Pen> = (0..n).map(|k| pen(k, n)).collect();
            for (a, first) in pens.iter().enumerate() {
                for second in &pens[a + 1..] {
                    assert_ne!(first, second, "{n} curves");
                }
            }
        }
        assert_eq!(pen(3, 12).dash, None, "the first ten solid");
        assert!(pen(11, 12).dash.is_some());
    }

    #[test]
    fn the_legend_stands_beside_the_chart() {
        register_font();
        let size = (600u32, 300u32);
        let mut rgb = vec![255u8; 3 * (size.0 * size.1) as usize];
        let entries = [
            (
                "a much longer label than the others".to_string(),
                Key::Line(pen(0, 2)),
            ),
            ("b".to_string(), Key::Dot(palette(1))),
            ("welded".to_string(), Key::Ring(BLACK)),
        ];
        let chart_width;
        {
            let area = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
            let chart = legend_column(&area, &entries).unwrap();
            chart_width = chart.dim_in_pixel().0;
            area.present().unwrap();
        }
        assert!(
            chart_width > size.0 / 2 && chart_width < size.0,
            "{chart_width}"
        );
        // Everything the legend drew lies right of the chart's area.
        let drawn_x = (0..size.1 as usize).flat_map(|y| {
            let rgb = &rgb;
            (0..size.0 as usize).filter(move |&x| {
                let at = 3 * (y * size.0 as usize + x);
                rgb[at..at + 3] != [255, 255, 255]
            })
        });
        let leftmost = drawn_x.min().expect("the legend drew something");
        assert!(leftmost as u32 >= chart_width, "{leftmost} < {chart_width}");
    }
}
