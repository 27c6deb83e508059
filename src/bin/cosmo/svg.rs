//! Top views of plans as SVG, drawn with plotters: the area in units, visited coverage cells,
//! obstacles, the tree's edges coloured by primitive or control, the path, start and goal.

use anyhow::{anyhow, Result};
use plotters::prelude::*;

/// What a top view shows.
pub struct TopView<'a> {
    /// Title above the plot.
    pub title: String,
    /// Lower corner and side of the square area, units.
    pub origin: [f64; 2],
    /// Side of the area (units); the plot shows `[origin, origin + size]` on both axes.
    pub size: [f64; 2],
    /// Visited cells (row-major from the origin), cells per side and a cell's side (units),
    /// if coverage is drawn.
    pub cells: Option<(&'a [bool], usize, f64)>,
    /// Obstacle polygons.
    pub obstacles: Vec<Vec<[f64; 2]>>,
    /// Edges: from, to, and a colour index (primitive or control).
    pub edges: Vec<([f64; 2], [f64; 2], usize)>,
    /// Names of the colour indices, for the legend.
    pub legend: Vec<String>,
    /// The path, start first.
    pub path: Vec<[f64; 2]>,
    /// What the legend calls the path.
    pub path_label: &'a str,
    /// The start.
    pub start: [f64; 2],
    /// The goal point and the half-side of its square, if any.
    pub goal: Option<([f64; 2], f64)>,
    /// Whether the goal is a disc of that radius instead (a route's).
    pub goal_disc: bool,
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Draw the view as an SVG document.
pub fn top_view(v: &TopView<'_>) -> Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (720, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let [x0, y0] = v.origin;
        let mut chart = ChartBuilder::on(&root)
            .caption(&v.title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(x0..x0 + v.size[0], y0..y0 + v.size[1])
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc("x (units)")
            .y_desc("y (units)")
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        if let Some((cells, n, side)) = v.cells {
            let (cw, ch) = (side, side);
            let visited = cells.iter().enumerate().filter(|(_, &c)| c).map(|(i, _)| {
                let (c, r) = ((i % n) as f64, (i / n) as f64);
                Rectangle::new(
                    [
                        (x0 + c * cw, y0 + r * ch),
                        (x0 + (c + 1.0) * cw, y0 + (r + 1.0) * ch),
                    ],
                    RGBColor(255, 236, 179).filled(),
                )
            });
            chart.draw_series(visited).map_err(|e| anyhow!("{e}"))?;
        }
        for o in &v.obstacles {
            let pts: Vec<(f64, f64)> = o.iter().map(|p| (p[0], p[1])).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts,
                    RGBColor(90, 90, 90).filled(),
                )))
                .map_err(|e| anyhow!("{e}"))?;
        }
        for (k, name) in v.legend.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(v.edges.iter().filter(|e| e.2 == k).map(|(a, b, _)| {
                    PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], colour.stroke_width(1))
                }))
                .map_err(|e| anyhow!("{e}"))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
        }
        if v.path.len() > 1 {
            let pts: Vec<(f64, f64)> = v.path.iter().map(|p| (p[0], p[1])).collect();
            chart
                .draw_series(std::iter::once(PathElement::new(
                    pts,
                    BLACK.stroke_width(3),
                )))
                .map_err(|e| anyhow!("{e}"))?
                .label(v.path_label)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(3))
                });
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (v.start[0], v.start[1]),
                6,
                RGBColor(0, 0, 0).filled(),
            )))
            .map_err(|e| anyhow!("{e}"))?;
        if let Some((g, h)) = v.goal {
            let green = RGBColor(0, 150, 0).stroke_width(3);
            if v.goal_disc {
                let rim: Vec<(f64, f64)> = (0..=64)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 64.0;
                        (g[0] + h * a.cos(), g[1] + h * a.sin())
                    })
                    .collect();
                chart
                    .draw_series(std::iter::once(PathElement::new(rim, green)))
                    .map_err(|e| anyhow!("{e}"))?;
            } else {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(g[0] - h, g[1] - h), (g[0] + h, g[1] + h)],
                        green,
                    )))
                    .map_err(|e| anyhow!("{e}"))?;
            }
        }
        if !v.legend.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
        }
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(buf)
}

/// One box-plot group: a label and its values (before detaching, or the healthy runs) and,
/// beside them, the values after detaching.
pub struct BoxGroup {
    pub label: String,
    pub values: Vec<f64>,
    pub after: Vec<f64>,
}

/// method §9's box plot: coverage per case, healthy first, before and after detaching side by
/// side, the threshold as a line. Boxes span the quartiles, whiskers the whole range.
pub fn box_plot(title: &str, groups: &[BoxGroup], threshold: f64) -> Result<String> {
    let mut buf = String::new();
    {
        let width = (140 + 90 * groups.len() as u32).max(480);
        let root = SVGBackend::with_string(&mut buf, (width, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let n = groups.len();
        // Ten above the next ten over the data and the threshold, room for the legend: reduced
        // budgets cover little of the area.
        let top = groups
            .iter()
            .flat_map(|g| g.values.iter().chain(&g.after))
            .fold(threshold, |a, &b| a.max(b));
        let y_max = ((top / 10.0).floor() * 10.0 + 20.0).clamp(10.0, 100.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(60)
            .y_label_area_size(50)
            .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0f64..y_max)
            .map_err(|e| anyhow!("{e}"))?;
        let label_of = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                groups
                    .get(i as usize)
                    .map_or(String::new(), |g| g.label.clone())
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_labels(n)
            .x_label_formatter(&label_of)
            .disable_x_mesh()
            .y_desc("coverage (% of cells)")
            .light_line_style(RGBColor(238, 238, 238))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        let before_style = RGBColor(31, 119, 180);
        let after_style = RGBColor(214, 39, 40);
        // One box: whiskers, the quartile box and the median, centred at x.
        let boxes = |values: &[f64], x: f64, colour: RGBColor| -> Vec<PathElement<(f64, f64)>> {
            let Some([min, q1, med, q3, max]) = cosmo::study::five_numbers(values) else {
                return Vec::new();
            };
            let (w, cap) = (0.1, 0.05);
            let style = colour.stroke_width(2);
            vec![
                PathElement::new(vec![(x, min), (x, q1)], style),
                PathElement::new(vec![(x, q3), (x, max)], style),
                PathElement::new(vec![(x - cap, min), (x + cap, min)], style),
                PathElement::new(vec![(x - cap, max), (x + cap, max)], style),
                PathElement::new(
                    vec![
                        (x - w, q1),
                        (x + w, q1),
                        (x + w, q3),
                        (x - w, q3),
                        (x - w, q1),
                    ],
                    style,
                ),
                PathElement::new(vec![(x - w, med), (x + w, med)], colour.stroke_width(3)),
            ]
        };
        // A file of healthy runs alone has nothing broken to keep or detach: its legend says so.
        let cases = groups.len() > 1;
        let befores: Vec<_> = groups
            .iter()
            .enumerate()
            .flat_map(|(i, g)| {
                let off = if g.after.is_empty() { 0.0 } else { -0.13 };
                boxes(&g.values, i as f64 + off, before_style)
            })
            .collect();
        chart
            .draw_series(befores)
            .map_err(|e| anyhow!("{e}"))?
            .label(if cases {
                "keeping the broken modules (healthy: as is)"
            } else {
                "healthy runs"
            })
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 14, y + 5)], before_style.stroke_width(2))
            });
        let afters: Vec<_> = groups
            .iter()
            .enumerate()
            .flat_map(|(i, g)| boxes(&g.after, i as f64 + 0.13, after_style))
            .collect();
        if !afters.is_empty() {
            chart
                .draw_series(afters)
                .map_err(|e| anyhow!("{e}"))?
                .label("after detaching them")
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], after_style.stroke_width(2))
                });
        }
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, threshold), (n as f64 - 0.5, threshold)],
                RGBColor(0, 150, 0).stroke_width(2),
            )))
            .map_err(|e| anyhow!("{e}"))?
            // As the files and the captions give it (65.25, 11.5), not rounded to one decimal.
            .label(format!(
                "threshold {} %",
                format!("{threshold:.2}")
                    .trim_end_matches('0')
                    .trim_end_matches('.')
            ))
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 14, y)],
                    RGBColor(0, 150, 0).stroke_width(2),
                )
            });
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    Ok(buf)
}
