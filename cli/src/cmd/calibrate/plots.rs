//! The report's plots, drawn as SVG by the program itself: response-surface contours of factor
//! pairs, predicted against actual, residuals against run order, verification runs against the
//! prediction interval.

use rsm::Fit;
use rsm::diagnostics::RunDiagnostic;
use server::analysis::VerificationRow;
use svgplot::{Plot, Style};

/// Contour lines of the fitted surface over factors `a` and `b` (natural units), the others held
/// at `held` (coded), with the target's level drawn thick and the chosen point marked.
pub fn contour(fit: &Fit, a: usize, b: usize, held: &[f64], target: f64, response: &str) -> String {
    let f = &fit.data.factors;
    let n = 41;
    let at = |i: usize| -1.0 + 2.0 * i as f64 / (n - 1) as f64;
    let mut grid = vec![vec![0.0; n]; n];
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (i, row) in grid.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let mut x = held.to_vec();
            x[a] = at(i);
            x[b] = at(j);
            *v = fit.predict(&x);
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    let ticks = svgplot::nice_ticks(lo, hi, 8);
    let natural = |k: usize, c: f64| f[k].to_natural(c);
    let mut plot = Plot::new(520, 400)
        .title(format!("{response}, others at the chosen solution"))
        .x_label(f[a].name.clone())
        .y_label(f[b].name.clone())
        .x_range(f[a].low, f[a].high)
        .y_range(f[b].low, f[b].high);
    let mut levels: Vec<(f64, Style)> = ticks.values.iter().map(|&l| (l, Style::new("#6b8fb5").width(1.0))).collect();
    if (lo..=hi).contains(&target) {
        levels.push((target, Style::new("#c0392b").width(2.5).named(format!("target {target}"))));
    }
    for (level, style) in levels {
        // Only the first segment of a level carries its legend name.
        let mut style = Some(style);
        let plain = style.as_ref().map(|s| Style::new(s.color.clone()).width(s.stroke_width)).expect("a style");
        for seg in marching_squares(&grid, level) {
            let p = |(i, j): (f64, f64)| {
                (natural(a, -1.0 + 2.0 * i / (n - 1) as f64), natural(b, -1.0 + 2.0 * j / (n - 1) as f64))
            };
            plot = plot.line(&[p(seg.0), p(seg.1)], style.take().unwrap_or_else(|| plain.clone()));
        }
        // Tick levels are labelled on the plot; the target is named in the legend.
        if let Some((i, j)) = label_point(&grid, level).filter(|_| ticks.values.contains(&level)) {
            plot = plot.text(natural(a, at(i)), natural(b, at(j)), svgplot::format_tick(level, ticks.step));
        }
    }
    plot =
        plot.scatter(&[(natural(a, held[a]), natural(b, held[b]))], Style::new("#c0392b").radius(5.0).named("chosen"));
    plot.to_svg()
}

/// Segments (in grid index coordinates) where the grid crosses `level`.
fn marching_squares(g: &[Vec<f64>], level: f64) -> Vec<((f64, f64), (f64, f64))> {
    let n = g.len();
    let mut out = Vec::new();
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: Vec<f64> = corners.iter().map(|&(x, y)| g[x][y]).collect();
            let mut cross = Vec::new();
            for k in 0..4 {
                let (p, q) = (k, (k + 1) % 4);
                if (v[p] < level) != (v[q] < level) {
                    let t = (level - v[p]) / (v[q] - v[p]);
                    let (a, b) = (corners[p], corners[q]);
                    cross
                        .push((a.0 as f64 + t * (b.0 as f64 - a.0 as f64), a.1 as f64 + t * (b.1 as f64 - a.1 as f64)));
                }
            }
            if cross.len() == 2 {
                out.push((cross[0], cross[1]));
            } else if cross.len() == 4 {
                out.push((cross[0], cross[1]));
                out.push((cross[2], cross[3]));
            }
        }
    }
    out
}

/// A grid point near the middle of a level's line, for its label.
fn label_point(g: &[Vec<f64>], level: f64) -> Option<(usize, usize)> {
    let n = g.len();
    let mid = n / 2;
    (0..n - 1).find(|&i| (g[i][mid] < level) != (g[i + 1][mid] < level)).map(|i| (i, mid))
}

/// Predicted against actual, with the line of equality.
pub fn predicted_vs_actual(d: &[RunDiagnostic], response: &str) -> String {
    let pts: Vec<(f64, f64)> = d.iter().map(|r| (r.actual, r.predicted)).collect();
    let (lo, hi) =
        pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.0).min(p.1), h.max(p.0).max(p.1)));
    Plot::new(420, 380)
        .title("predicted vs actual")
        .x_label(format!("actual {response}"))
        .y_label("predicted")
        .line(&[(lo, lo), (hi, hi)], Style::new("#999999").dashed("4 3"))
        .scatter(&pts, Style::palette(0).radius(4.0))
        .to_svg()
}

/// Residuals against run order.
pub fn residuals(d: &[RunDiagnostic], response: &str) -> String {
    let pts: Vec<(f64, f64)> =
        d.iter().map(|r| (r.run as f64, r.externally_studentized.unwrap_or(r.residual))).collect();
    let studentized = d.iter().all(|r| r.externally_studentized.is_some());
    Plot::new(460, 320)
        .title(format!("{response}: residuals"))
        .x_label("run (in order of the fitted runs)")
        .y_label(if studentized { "externally studentized residual" } else { "residual" })
        .hline(0.0, "", Style::new("#999999"))
        .line(&pts, Style::palette(0).width(1.0))
        .scatter(&pts, Style::palette(0).radius(4.0))
        .to_svg()
}

/// The verification runs against the model's prediction and 95 % prediction interval.
pub fn verification(row: &VerificationRow, response: &str) -> String {
    let pts: Vec<(f64, f64)> = row.simulated.responses.iter().enumerate().map(|(i, v)| (i as f64 + 1.0, *v)).collect();
    let n = pts.len().max(1) as f64;
    let mut plot = Plot::new(460, 320)
        .title("verification runs and the 95% prediction interval")
        .x_label("verification run")
        .y_label(response.to_string())
        .x_range(0.5, n + 0.5)
        .hline(row.predicted, "predicted", Style::new("#2c7fb8"))
        .hline(row.pi_low, "95% PI", Style::new("#2c7fb8").dashed("5 4"))
        .hline(row.pi_high, "", Style::new("#2c7fb8").dashed("5 4"));
    if let Some(m) = row.measured {
        plot = plot.hline(m, "measured", Style::new("#c0392b"));
    }
    plot.scatter(&pts, Style::palette(1).radius(5.0).named("simulated")).to_svg()
}
