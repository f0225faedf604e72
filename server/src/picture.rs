//! The final picture of a run, drawn from its stored final state (`final.vtk.gz`, the particles'
//! positions and radii): the spheres seen from the side, nearest in front, with what the trial
//! measured drawn over them — the fitted flank lines of a repose pile, the tilted plate of a
//! slide run. The trial's own picture (`pile.svg`) plots the measured profile; this one shows the
//! pile, as a screenshot of EDEM would.

use serde_json::Value;
use std::fmt::Write;
use svgplot::escape;

/// Most spheres drawn: past it every k-th one (in depth order) is, so a paper-scale run of a
/// hundred thousand spheres still gives a picture a browser opens at once.
pub const MAX_DRAWN: usize = 30_000;

/// The particles of a final snapshot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Sphere centres, m.
    pub position: Vec<[f64; 3]>,
    /// Sphere radii, m.
    pub radius: Vec<f64>,
    /// Each sphere's tag (the field trial's layers), when the file has them.
    pub tag: Vec<u32>,
    /// Simulated time of the snapshot, s, when the file says.
    pub time_s: Option<f64>,
}

/// Reads the legacy-VTK polydata the trials write (`POINTS n double`, then `SCALARS radius` and
/// `SCALARS tag` among the point data).
pub fn parse_vtk(text: &str) -> Result<Particles, String> {
    let time_s = text
        .lines()
        .nth(1)
        .and_then(|l| l.split_whitespace().find_map(|w| w.strip_prefix("t=")))
        .and_then(|t| t.parse().ok());
    let mut tokens = text.split_ascii_whitespace().peekable();
    let mut p = Particles { time_s, ..Particles::default() };
    let mut n = None;
    let numbers = |tokens: &mut std::iter::Peekable<std::str::SplitAsciiWhitespace<'_>>, count: usize, what: &str| {
        (0..count)
            .map(|_| {
                tokens.next().and_then(|t| t.parse::<f64>().ok()).ok_or_else(|| format!("{what}: too few numbers"))
            })
            .collect::<Result<Vec<f64>, String>>()
    };
    while let Some(t) = tokens.next() {
        match t {
            "POINTS" => {
                let count: usize =
                    tokens.next().and_then(|c| c.parse().ok()).ok_or("POINTS without a count".to_string())?;
                tokens.next(); // the number type
                let xyz = numbers(&mut tokens, 3 * count, "POINTS")?;
                p.position = xyz.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
                n = Some(count);
            }
            "SCALARS" => {
                let name = tokens.next().unwrap_or_default();
                // type, optional component count, then `LOOKUP_TABLE default`.
                while tokens.peek().is_some_and(|t| *t != "LOOKUP_TABLE") {
                    tokens.next();
                }
                tokens.next();
                tokens.next();
                let count = n.ok_or("point data before POINTS")?;
                match name {
                    "radius" => p.radius = numbers(&mut tokens, count, "radius")?,
                    "tag" => p.tag = numbers(&mut tokens, count, "tag")?.into_iter().map(|v| v as u32).collect(),
                    _ => {}
                }
            }
            _ => {}
        }
    }
    if p.position.is_empty() {
        return Err("no particles in the snapshot".into());
    }
    if p.radius.len() != p.position.len() {
        return Err("the snapshot has no radius for each sphere".into());
    }
    Ok(p)
}

/// One view: which axis runs across (0 = x, 1 = y) and which is depth.
#[derive(Debug, Clone, Copy)]
struct View {
    across: usize,
    depth: usize,
    title: &'static str,
}

/// Pixel frame of a panel: the scene box in metres mapped into a rectangle.
#[derive(Debug, Clone, Copy)]
struct Frame {
    x0: f64,
    y0: f64,
    scale: f64,
    u_min: f64,
    z_max: f64,
}

impl Frame {
    fn px(&self, u: f64, z: f64) -> (f64, f64) {
        (self.x0 + (u - self.u_min) * self.scale, self.y0 + (self.z_max - z) * self.scale)
    }
}

/// What to draw over the particles of a panel.
#[derive(Debug, Clone)]
enum Overlay {
    /// Fitted flank lines: (label, axis coordinate across, slope, intercept, radius range, sign).
    Flanks(Vec<(String, f64, f64, f64, [f64; 2], f64)>),
    /// The tilting plate, through the origin: half its side, m, and its angle, degrees.
    Plate { half: f64, angle_deg: f64 },
    /// Nothing.
    None,
}

const PANEL_W: f64 = 440.0;
const MIN_PANEL_H: f64 = 170.0;
const MAX_PANEL_H: f64 = 340.0;
const TITLE_H: f64 = 24.0;
const MARGIN: f64 = 24.0;
const TOP: f64 = 58.0;

/// The picture of a run's final state as SVG. `report` is the trial's `result.json`; `preset`
/// names the scale (the slide plate's size depends on it).
pub fn render(p: &Particles, report: Option<&Value>, trial: &str, preset: &str) -> String {
    let m = report.and_then(|r| r.get("measurement")).filter(|m| !m.is_null());
    let (views, overlays, title) = match trial {
        "repose" => {
            let flanks = |axis: usize| -> Overlay {
                let Some(m) = m else { return Overlay::None };
                let centre = m["axis"][axis].as_f64().unwrap_or(0.0);
                let names = if axis == 0 { ["+x", "-x"] } else { ["+y", "-y"] };
                let lines = m["flanks"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|f| {
                        let dir = f["direction"].as_str()?;
                        let sign = if dir == names[0] {
                            1.0
                        } else if dir == names[1] {
                            -1.0
                        } else {
                            return None;
                        };
                        let range = [f["radius_range_m"][0].as_f64()?, f["radius_range_m"][1].as_f64()?];
                        let label = format!("{dir} {:.1}°", f["angle_deg"].as_f64()?);
                        Some((label, centre, f["slope"].as_f64()?, f["intercept_m"].as_f64()?, range, sign))
                    })
                    .collect();
                Overlay::Flanks(lines)
            };
            let title = match m {
                Some(m) => format!(
                    "Final pile: {:.1}° ± {:.1}° (mean ± sd of 4 flanks), {:.1} mm high",
                    m["mean_deg"].as_f64().unwrap_or(f64::NAN),
                    m["spread_deg"].as_f64().unwrap_or(f64::NAN),
                    1e3 * m["height_m"].as_f64().unwrap_or(f64::NAN)
                ),
                None => "Final pile (not measured)".to_string(),
            };
            (
                vec![
                    View { across: 0, depth: 1, title: "front (x–z), ±x flanks" },
                    View { across: 1, depth: 0, title: "side (y–z), ±y flanks" },
                ],
                vec![flanks(0), flanks(1)],
                title,
            )
        }
        "slide" => {
            let half = 0.5 * slide_plate_size(preset);
            let angle = m.and_then(|m| m["max_angle_deg"].as_f64()).unwrap_or(0.0);
            let onset = m.and_then(|m| m["onset"]["angle_deg"].as_f64());
            let title = match onset {
                Some(o) => format!("Final state: plate at {angle:.1}°, sliding onset at {o:.1}°"),
                None => format!("Final state: plate at {angle:.1}°, no slide detected"),
            };
            (
                vec![View { across: 0, depth: 1, title: "side (x–z)" }],
                vec![Overlay::Plate { half, angle_deg: angle }],
                title,
            )
        }
        _ => (
            vec![View { across: 0, depth: 1, title: "side (x–z), coloured by layer" }],
            vec![Overlay::None],
            "Final state of the soil bin".to_string(),
        ),
    };
    // Spheres that slid off the plate fall away under it: the picture is of the plate.
    let kept;
    let mut off_plate = 0;
    let p = match overlays.first() {
        Some(Overlay::Plate { half, angle_deg }) => {
            (kept, off_plate) = on_plate(p, *half, *angle_deg);
            &kept
        }
        _ => p,
    };
    let n = p.position.len();
    let boxes: Vec<[f64; 4]> = views.iter().zip(&overlays).map(|(v, o)| bounds(p, *v, o)).collect();
    let panel_h = boxes.iter().map(|b| panel_height(*b)).fold(MIN_PANEL_H, f64::max);
    let width = MARGIN + views.len() as f64 * (PANEL_W + MARGIN);
    let height = TOP + panel_h + 40.0;
    let mut svg = String::new();
    let _ = write!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" width="{width}" height="{height}" font-family="system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif" font-size="12">"#
    );
    let _ = write!(svg, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
    let _ = write!(
        svg,
        r##"<text x="{MARGIN}" y="22" font-size="15" font-weight="600" fill="#1f2937">{}</text>"##,
        escape(&title)
    );
    let stride = n.div_ceil(MAX_DRAWN).max(1);
    let drawn = if stride > 1 { format!(", 1 in {stride} drawn") } else { String::new() };
    let time = p.time_s.map(|t| format!(" at t = {t:.2} s")).unwrap_or_default();
    let drawn = match off_plate {
        0 => drawn,
        k => format!("{drawn}; {k} that left the plate not shown"),
    };
    let _ = write!(
        svg,
        r##"<text x="{MARGIN}" y="40" fill="#6b7280">{n} spheres{time}{drawn}; nearer spheres darker</text>"##
    );
    for (k, ((view, overlay), b)) in views.iter().zip(&overlays).zip(&boxes).enumerate() {
        let x0 = MARGIN + k as f64 * (PANEL_W + MARGIN);
        panel(&mut svg, p, *view, overlay, *b, x0, panel_h, stride);
    }
    svg.push_str("</svg>");
    svg
}

/// The spheres on (or just above) the tilted plate through the origin, and how many are not:
/// a sphere's place along the plate and its height over it, in the plate's frame (+x tilts down).
fn on_plate(p: &Particles, half: f64, angle_deg: f64) -> (Particles, usize) {
    let (s, c) = angle_deg.to_radians().sin_cos();
    let keep: Vec<bool> = p
        .position
        .iter()
        .zip(&p.radius)
        .map(|(x, r)| {
            let along = x[0] * c - x[2] * s;
            let height = x[0] * s + x[2] * c;
            along.abs() <= half + 2.0 * r && x[1].abs() <= half + 2.0 * r && height >= -2.0 * r && height <= half
        })
        .collect();
    let pick = |v: &[f64]| -> Vec<f64> { v.iter().zip(&keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect() };
    let kept = Particles {
        position: p.position.iter().zip(&keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect(),
        radius: pick(&p.radius),
        tag: p.tag.iter().zip(&keep).filter(|(_, k)| **k).map(|(t, _)| *t).collect(),
        time_s: p.time_s,
    };
    let off = p.position.len() - kept.position.len();
    (kept, off)
}

/// Side of the slide trial's plate at a preset, m.
fn slide_plate_size(preset: &str) -> f64 {
    let preset = trials::Preset::parse(preset).unwrap_or_default();
    trials::trial::slide::SlideSetup::for_preset(preset).plate_size
}

/// The scene box of a view, m: across, then up.
fn bounds(p: &Particles, view: View, overlay: &Overlay) -> [f64; 4] {
    let a = view.across;
    let (mut u_min, mut u_max, mut z_min, mut z_max) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (c, r) in p.position.iter().zip(&p.radius) {
        u_min = u_min.min(c[a] - r);
        u_max = u_max.max(c[a] + r);
        z_min = z_min.min(c[2] - r);
        z_max = z_max.max(c[2] + r);
    }
    if let Overlay::Plate { half, angle_deg } = overlay {
        let (s, c) = angle_deg.to_radians().sin_cos();
        u_min = u_min.min(-half * c);
        u_max = u_max.max(half * c);
        z_min = z_min.min(-half * s);
        z_max = z_max.max(half * s);
    }
    // The floor of a repose pile is the plate at z = 0; keep it in view.
    if matches!(overlay, Overlay::Flanks(_)) {
        z_min = z_min.min(0.0);
    }
    let pad = 0.05 * (u_max - u_min).max(z_max - z_min);
    [u_min - pad, u_max + pad, z_min - pad, z_max + pad]
}

/// The height a view needs at the panel's width, px: as flat as the scene, within limits.
fn panel_height(b: [f64; 4]) -> f64 {
    let scale = PANEL_W / (b[1] - b[0]);
    ((b[3] - b[2]) * scale + TITLE_H).clamp(MIN_PANEL_H, MAX_PANEL_H)
}

#[allow(clippy::too_many_arguments)]
fn panel(
    svg: &mut String,
    p: &Particles,
    view: View,
    overlay: &Overlay,
    b: [f64; 4],
    x0: f64,
    h_px: f64,
    stride: usize,
) {
    let d = view.depth;
    let a = view.across;
    let [u_min, u_max, z_min, z_max] = b;
    // The panel's title keeps its own strip above the scene.
    let scene_h = h_px - TITLE_H;
    let scale = (PANEL_W / (u_max - u_min)).min(scene_h / (z_max - z_min));
    let (w, h) = ((u_max - u_min) * scale, (z_max - z_min) * scale);
    let frame = Frame { x0: x0 + 0.5 * (PANEL_W - w), y0: TOP + TITLE_H + 0.5 * (scene_h - h), scale, u_min, z_max };
    let _ = write!(
        svg,
        r##"<rect x="{x0}" y="{TOP}" width="{PANEL_W}" height="{h_px}" fill="#f8fafc" stroke="#e5e7eb"/>"##
    );
    let _ = write!(svg, r##"<text x="{}" y="{}" fill="#374151">{}</text>"##, x0 + 8.0, TOP + 16.0, escape(view.title));
    if matches!(overlay, Overlay::Flanks(_)) {
        let (l, y) = frame.px(u_min, 0.0);
        let (r, _) = frame.px(u_max, 0.0);
        let _ = write!(
            svg,
            r##"<line x1="{l:.1}" y1="{y:.1}" x2="{r:.1}" y2="{y:.1}" stroke="#6b7280" stroke-width="2"/>"##
        );
    }
    if let Overlay::Plate { half, angle_deg } = overlay {
        let (s, c) = angle_deg.to_radians().sin_cos();
        let (x1, y1) = frame.px(-half * c, half * s);
        let (x2, y2) = frame.px(half * c, -half * s);
        let _ = write!(
            svg,
            r##"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#6b7280" stroke-width="4" stroke-linecap="round"/>"##
        );
    }
    // Farthest first, so nearer spheres cover them.
    let mut order: Vec<usize> = (0..p.position.len()).collect();
    order.sort_by(|&i, &j| p.position[j][d].total_cmp(&p.position[i][d]));
    let (dmin, dmax) = order
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| (lo.min(p.position[i][d]), hi.max(p.position[i][d])));
    let tags: std::collections::BTreeSet<u32> = p.tag.iter().copied().collect();
    let _ = write!(svg, r##"<g stroke="#3b2a1a" stroke-width="0.4">"##);
    for &i in order.iter().step_by(stride) {
        let c = p.position[i];
        let (x, y) = frame.px(c[a], c[2]);
        let r = (p.radius[i] * frame.scale).max(0.6);
        // Near (0) to far (1).
        let t = if dmax > dmin { (c[d] - dmin) / (dmax - dmin) } else { 0.5 };
        let fill = if tags.len() > 1 {
            let k = tags.iter().position(|g| *g == p.tag[i]).unwrap_or(0);
            shade(LAYER_COLOURS[k % LAYER_COLOURS.len()], t)
        } else {
            shade([139, 94, 52], t)
        };
        let _ = write!(svg, r#"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.2}" fill="{fill}"/>"#);
    }
    svg.push_str("</g>");
    if let Overlay::Flanks(lines) = overlay {
        for (label, centre, slope, intercept, range, sign) in lines {
            let at = |radius: f64| frame.px(centre + sign * radius, intercept + slope * radius);
            let ((x1, y1), (x2, y2)) = (at(range[0]), at(range[1]));
            let _ = write!(
                svg,
                r##"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#dc2626" stroke-width="2.5" stroke-linecap="round"/>"##
            );
            let anchor = if *sign > 0.0 { "start" } else { "end" };
            let dx = if *sign > 0.0 { 6.0 } else { -6.0 };
            let _ = write!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" text-anchor="{anchor}" fill="#b91c1c" font-weight="600" paint-order="stroke" stroke="#ffffff" stroke-width="3">{}</text>"##,
                x1 + dx,
                y1 - 6.0,
                escape(label)
            );
        }
    }
    scale_bar(svg, &frame, x0, TOP + h_px, u_max - u_min);
}

/// Colours of the field trial's layers (shallow, middle, deep, untagged bin).
const LAYER_COLOURS: [[u8; 3]; 5] = [[139, 94, 52], [37, 99, 235], [22, 163, 74], [217, 119, 6], [147, 51, 234]];

/// `rgb` lightened towards white by up to 55 % with depth `t` (0 near, 1 far).
fn shade(rgb: [u8; 3], t: f64) -> String {
    let k = 0.55 * t.clamp(0.0, 1.0);
    let c = |v: u8| (v as f64 + (255.0 - v as f64) * k).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(rgb[0]), c(rgb[1]), c(rgb[2]))
}

/// A scale bar of a round length, about a fifth of the panel.
fn scale_bar(svg: &mut String, frame: &Frame, x0: f64, bottom: f64, span_m: f64) {
    let target = span_m / 5.0;
    let step = [1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2, 0.5, 1.0]
        .into_iter()
        .rev()
        .find(|s| *s <= target)
        .unwrap_or(1e-3);
    let len = step * frame.scale;
    let (x, y) = (x0 + 10.0, bottom + 18.0);
    let _ = write!(
        svg,
        r##"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#374151" stroke-width="2"/><text x="{:.1}" y="{:.1}" fill="#374151">{} mm</text>"##,
        x + len,
        x + len + 6.0,
        y + 4.0,
        (step * 1e3).round()
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vtk(points: &[[f64; 3]], radius: f64) -> String {
        let mut s =
            String::from("# vtk DataFile Version 3.0\ndemcal particles t=1.5 step=10\nASCII\nDATASET POLYDATA\n");
        s += &format!("POINTS {} double\n", points.len());
        for p in points {
            s += &format!("{} {} {}\n", p[0], p[1], p[2]);
        }
        s += &format!("POINT_DATA {}\nSCALARS id int 1\nLOOKUP_TABLE default\n", points.len());
        for k in 0..points.len() {
            s += &format!("{k}\n");
        }
        s += "SCALARS radius double 1\nLOOKUP_TABLE default\n";
        for _ in points {
            s += &format!("{radius}\n");
        }
        s
    }

    #[test]
    fn a_snapshot_is_read_with_positions_radii_and_time() {
        let p = parse_vtk(&vtk(&[[0.0, 0.0, 0.002], [0.01, -0.02, 0.004]], 0.002)).unwrap();
        assert_eq!(p.position, vec![[0.0, 0.0, 0.002], [0.01, -0.02, 0.004]]);
        assert_eq!(p.radius, vec![0.002, 0.002]);
        assert_eq!(p.time_s, Some(1.5));
        assert!(p.tag.is_empty());
    }

    #[test]
    fn a_snapshot_without_radii_or_points_is_refused() {
        assert!(parse_vtk("# vtk\nx\nASCII\nDATASET POLYDATA\n").is_err());
        assert!(parse_vtk("# vtk\nx\nASCII\nPOINTS 2 double\n0 0 0\n1 1\n").is_err(), "too few numbers");
    }

    #[test]
    fn a_repose_picture_draws_every_sphere_and_both_views_flank_lines() {
        let points: Vec<[f64; 3]> =
            (0..50).map(|k| [0.001 * k as f64 - 0.025, 0.0005 * k as f64, 0.002 + 0.0002 * k as f64]).collect();
        let p = parse_vtk(&vtk(&points, 0.002)).unwrap();
        let flank = |dir: &str| {
            serde_json::json!({"direction": dir, "angle_deg": 30.0, "slope": -0.577, "intercept_m": 0.02,
                               "radius_range_m": [0.005, 0.03]})
        };
        let report = serde_json::json!({"measurement": {"kind": "repose", "mean_deg": 30.0, "spread_deg": 1.0,
            "height_m": 0.02, "axis": [0.0, 0.0], "flanks": [flank("+x"), flank("-x"), flank("+y"), flank("-y")]}});
        let svg = render(&p, Some(&report), "repose", "tiny");
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("<circle").count(), 100, "50 spheres in each of two views");
        for label in ["+x 30.0°", "-x 30.0°", "+y 30.0°", "-y 30.0°"] {
            assert!(svg.contains(label), "{label} missing");
        }
        assert!(svg.contains("Final pile: 30.0°"));
    }

    #[test]
    fn a_slide_picture_shows_the_plate_at_its_final_angle() {
        let p = parse_vtk(&vtk(&[[0.0, 0.0, 0.003]], 0.002)).unwrap();
        let report = serde_json::json!({"measurement": {"kind": "slide", "max_angle_deg": 30.8,
            "onset": {"angle_deg": 29.3}}});
        let svg = render(&p, Some(&report), "slide", "tiny");
        assert!(svg.contains("plate at 30.8°, sliding onset at 29.3°"), "{svg}");
        assert!(svg.contains("stroke-width=\"4\""), "the plate line");
    }

    #[test]
    fn spheres_that_left_the_plate_are_counted_not_drawn() {
        // One sphere on the plate tilted 30°, one fallen half a metre below it.
        let (s, c) = 30f64.to_radians().sin_cos();
        let on = [0.01 * c + 0.003 * s, 0.0, -0.01 * s + 0.003 * c];
        let p = Particles { position: vec![on, [0.05, 0.0, -0.5]], radius: vec![0.002; 2], ..Particles::default() };
        let report = serde_json::json!({"measurement": {"kind": "slide", "max_angle_deg": 30.0, "onset": null}});
        let svg = render(&p, Some(&report), "slide", "tiny");
        assert_eq!(svg.matches("<circle").count(), 1);
        assert!(svg.contains("1 that left the plate not shown"), "{svg}");
    }

    #[test]
    fn a_huge_snapshot_is_thinned_to_the_drawing_limit() {
        let points: Vec<[f64; 3]> = (0..(MAX_DRAWN + 10)).map(|k| [k as f64 * 1e-5, 0.0, 0.0]).collect();
        let p = Particles { radius: vec![1e-3; points.len()], position: points, ..Particles::default() };
        let svg = render(&p, None, "field", "tiny");
        assert!(svg.matches("<circle").count() <= MAX_DRAWN);
        assert!(svg.contains("1 in 2 drawn"), "says it is thinned");
    }
}
