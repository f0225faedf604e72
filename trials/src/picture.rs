//! Pictures of the three measurements, as standalone SVG documents drawn with [`svgplot`]: a
//! trial leaves figures anyone can open in a browser (no ParaView needed), and the HTML report
//! can inline the same documents.
//!
//! - [`repose_svg`]: the pile in side view, its four flanks' surface points and fitted lines;
//! - [`slide_svg`]: the sample's down-slope displacement against the plate angle, with the onset;
//! - [`field_svg`]: per-layer displacement along and across the machine direction.
//!
//! The measurements keep SI units; the pictures show lengths in mm and angles in degrees, as the
//! paper does. Nothing here fails: a value that is not finite is left out of the picture (and
//! written as "n/a" in a title).

use svgplot::{Plot, Style};

use crate::measure::{
    FieldMeasurement, FlankDirection, FlankFit, LayerDisplacement, ReposeMeasurement, ReposeProfiles, SlideOnset,
};

/// Millimetres per metre.
const MM: f64 = 1000.0;
/// Colour of what is shown but not measured: surface points outside the band, the pile axis.
const GREY: &str = "#9a9a9a";
/// Colour of the floor and zero lines.
const DARK: &str = "#555555";
/// Size of every picture, in px.
const SIZE: (u32, u32) = (860, 480);

/// An angle for a title or label, `35.5°`; "n/a" when not finite.
fn deg(angle: f64) -> String {
    if angle.is_finite() { format!("{angle:.1}°") } else { "n/a".into() }
}

/// The horizontal coordinate of the side view, in mm, of a point `radius_m` from the pile axis on
/// flank `direction`: the +X and +Y flanks to the right of the axis, the −X and −Y flanks to the
/// left, so that each side of the picture shows two flanks seen from the same side.
fn side_view_mm(direction: FlankDirection, radius_m: f64) -> f64 {
    match direction {
        FlankDirection::PlusX | FlankDirection::PlusY => radius_m * MM,
        FlankDirection::MinusX | FlankDirection::MinusY => -radius_m * MM,
    }
}

/// The colour index of a flank: its place in [`FlankDirection::ALL`].
fn flank_colour(direction: FlankDirection) -> usize {
    FlankDirection::ALL.iter().position(|&d| d == direction).unwrap_or(0)
}

/// The fitted line z = intercept + slope · ρ of a flank over the radii it was fitted on, as two
/// side-view points (mm, mm above the floor at `z_floor` m).
fn fit_segment(fit: &FlankFit, z_floor: f64) -> [(f64, f64); 2] {
    fit.radius_range_m.map(|r| (side_view_mm(fit.direction, r), (fit.intercept_m + fit.slope * r - z_floor) * MM))
}

/// Smallest height of the pile picture, in px: room for the title, the legend and the axes.
const MIN_PILE_HEIGHT: u32 = 320;
/// Distance of a flank's angle label from its fitted line, in px: clear of the line for a label
/// of about 60 × 12 px centred there.
const LABEL_OFFSET_PX: f64 = 30.0;

/// The pile in side view; see [`repose_svg`]. The picture is as tall as the pile needs at the
/// scale its width sets (at least [`MIN_PILE_HEIGHT`]), with the floor near the bottom, instead of
/// a fixed height that the equal aspect would fill with empty space above and below.
fn repose_plot(profiles: &ReposeProfiles, m: Option<&ReposeMeasurement>) -> Plot {
    let mut plot = pile_side_view(profiles, m, SIZE.1);
    let height_mm = profiles.height_m * MM;
    if height_mm.is_finite() && height_mm > 0.0 {
        // The heights to show: a little under the floor to a little over the apex.
        let (lo, hi) = (-0.05 * height_mm, 1.1 * height_mm);
        let f = plot.frame();
        let spare_px = f.height - f.px_per_unit().1 * (hi - lo);
        if spare_px.is_finite() && spare_px > 1.0 {
            // `spare_px` < SIZE.1, so the cast cannot wrap.
            let height = (f64::from(SIZE.1) - spare_px.floor()).max(f64::from(MIN_PILE_HEIGHT));
            plot = pile_side_view(profiles, m, height as u32);
            // Same width and margins, so the same horizontal scale: fix both ranges at it, the
            // heights from just under the floor.
            let f = plot.frame();
            plot = plot.x_range(f.x.0, f.x.1).y_range(lo, lo + (f.y.1 - f.y.0));
        }
    }

    // Each fitted line labelled with its angle, offset from its middle along the line's normal:
    // the X flanks outside the pile and the Y flanks inside, so that the two labels on each side
    // stay apart and clear of the points.
    let (px_per_mm, _) = plot.frame().px_per_unit();
    let offset_mm =
        if px_per_mm.is_finite() && px_per_mm > 0.0 { LABEL_OFFSET_PX / px_per_mm } else { 0.1 * height_mm };
    for fit in m.iter().flat_map(|m| &m.flanks) {
        let [(x0, z0), (x1, z1)] = fit_segment(fit, profiles.z_floor);
        let (dx, dz) = (x1 - x0, z1 - z0);
        let length = dx.hypot(dz);
        if !(length.is_finite() && length > 0.0) {
            continue;
        }
        // The unit normal pointing up, away from the pile for a flank falling away from the axis.
        let (nx, nz) = if dx >= 0.0 { (-dz / length, dx / length) } else { (dz / length, -dx / length) };
        let outward = match fit.direction {
            FlankDirection::PlusX | FlankDirection::MinusX => offset_mm,
            FlankDirection::PlusY | FlankDirection::MinusY => -offset_mm,
        };
        let (x, z) = (0.5 * (x0 + x1) + outward * nx, 0.5 * (z0 + z1) + outward * nz);
        plot = plot.text(x, z, format!("{} {}", fit.direction, deg(fit.angle_deg)));
    }
    plot
}

/// The pile picture `height_px` tall without the flank labels: points, fitted lines, floor, axis
/// and band lines, equal aspect with automatic ranges.
fn pile_side_view(profiles: &ReposeProfiles, m: Option<&ReposeMeasurement>, height_px: u32) -> Plot {
    let z_floor = profiles.z_floor;
    let above_floor_mm = |z: f64| (z - z_floor) * MM;
    let title = match m {
        Some(m) => format!(
            "Angle of repose {} ± {} (mean ± sd of 4 flanks), pile {:.1} mm high",
            deg(m.mean_deg),
            deg(m.spread_deg),
            m.height_m * MM
        ),
        None => format!("Pile {:.1} mm high: not measured (see the result's error)", profiles.height_m * MM),
    };
    let mut plot = Plot::new(SIZE.0, height_px)
        .title(title)
        .x_label("distance from the pile axis (mm): -X and -Y flanks to the left, +X and +Y to the right")
        .y_label("height above the floor (mm)")
        .equal_aspect(true)
        .hline(0.0, "", Style::new(DARK).width(1.0))
        .vline(0.0, "", Style::new(GREY).width(1.0).dashed("2 3"));

    // Points outside the band under everything else, in one grey series.
    let outside: Vec<(f64, f64)> = profiles
        .flanks
        .iter()
        .flat_map(|f| {
            f.points
                .iter()
                .filter(|p| !p.in_band)
                .map(|p| (side_view_mm(f.direction, p.radius_m), above_floor_mm(p.z_m)))
        })
        .collect();
    plot = plot.scatter(&outside, Style::new(GREY).radius(2.5).hollow(true).named("outside the fitting band"));
    for flank in &profiles.flanks {
        let inside: Vec<(f64, f64)> = flank
            .points
            .iter()
            .filter(|p| p.in_band)
            .map(|p| (side_view_mm(flank.direction, p.radius_m), above_floor_mm(p.z_m)))
            .collect();
        let name = match m.and_then(|m| m.flanks.iter().find(|f| f.direction == flank.direction)) {
            Some(fit) => format!("{} flank {}", flank.direction, deg(fit.angle_deg)),
            None => format!("{} flank", flank.direction),
        };
        plot = plot.scatter(&inside, Style::palette(flank_colour(flank.direction)).radius(2.5).named(name));
    }
    for fit in m.iter().flat_map(|m| &m.flanks) {
        plot = plot.line(&fit_segment(fit, z_floor), Style::palette(flank_colour(fit.direction)).width(2.0));
    }

    // The band limits, labelled at the right end, short enough to stay clear of the flank there.
    let band_style = Style::new(DARK).width(1.0).dashed("6 4");
    for z in profiles.band_z_m {
        let share = 100.0 * (z - z_floor) / profiles.height_m;
        let label = if share.is_finite() { format!("band {share:.0}%") } else { "band".to_owned() };
        plot = plot.hline(above_floor_mm(z), label, band_style.clone());
    }
    plot
}

/// The pile in side view, to scale (equal aspect, so the angles look true): the free-surface
/// points of the four flanks at their signed distance from the pile axis (+X and +Y to the right,
/// −X and −Y to the left) and height above the floor, in mm; points inside the fitting band solid
/// in the flank's colour, outside it hollow grey; each flank's fitted line over the radii it was
/// fitted on, labelled with its angle; the band limits as dashed lines; the mean angle and spread
/// in the title. `profiles` and `m` come from [`crate::measure::surface_profiles`] and
/// [`crate::measure::measure_repose`] with the same parameters; without a measurement (the fit
/// refused the pile) the picture shows the surface points alone, so that one can see why.
pub fn repose_svg(profiles: &ReposeProfiles, m: Option<&ReposeMeasurement>) -> String {
    repose_plot(profiles, m).to_svg()
}

/// The tilting-plate run: the sample's down-slope displacement (mm) against the plate angle (°),
/// from `samples` of (time s, plate angle deg, down-slope displacement m); with the detected
/// onset, a vertical line at the onset angle ("onset 31.2°") and a dashed one at the trigger
/// angle, and the onset angle in the title (else "no slide detected"). Samples with a value that
/// is not finite are left out.
pub fn slide_svg(samples: &[(f64, f64, f64)], onset: Option<&SlideOnset>) -> String {
    let points: Vec<(f64, f64)> = samples.iter().map(|&(_, angle_deg, d)| (angle_deg, d * MM)).collect();
    let title = match onset {
        Some(o) => format!("Tilting plate: the sample starts to slide at {}", deg(o.angle_deg)),
        None => "Tilting plate: no slide detected".to_owned(),
    };
    let mut plot = Plot::new(SIZE.0, SIZE.1)
        .title(title)
        .x_label("plate angle (°)")
        .y_label("down-slope displacement of the sample (mm)")
        .hline(0.0, "", Style::new(DARK).width(1.0))
        .line(&points, Style::palette(0).width(1.8));
    // Markers too when the samples are few enough to tell apart.
    if points.len() <= 100 {
        plot = plot.scatter(&points, Style::palette(0).radius(2.0));
    }
    if let Some(o) = onset {
        let onset_style = Style::palette(1).width(1.5);
        let trigger_style = Style::palette(1).width(1.2).dashed("5 4");
        plot = plot.vline(o.angle_deg, format!("onset {}", deg(o.angle_deg)), onset_style);
        plot = plot.vline(o.trigger_angle_deg, format!("trigger {}", deg(o.trigger_angle_deg)), trigger_style);
    }
    plot.to_svg()
}

/// The soil-throwing run: per layer (named by its tag and mean initial depth), the mean
/// displacement along the machine direction and laterally, in mm, as grouped bars with ± one
/// standard deviation as error bars; the share of the strip's soil thrown in the title.
pub fn field_svg(m: &FieldMeasurement) -> String {
    let categories: Vec<String> =
        m.layers.iter().map(|l| format!("layer {} ({:.0} mm deep)", l.tag, l.mean_initial_depth_m * MM)).collect();
    let mm = |f: fn(&LayerDisplacement) -> f64| -> Vec<f64> { m.layers.iter().map(|l| f(l) * MM).collect() };
    let (forward, sd_forward) = (mm(|l| l.mean_forward_m), mm(|l| l.sd_forward_m));
    let (lateral, sd_lateral) = (mm(|l| l.mean_lateral_m), mm(|l| l.sd_lateral_m));
    let thrown = 100.0 * m.thrown_share;
    let title = if thrown.is_finite() {
        format!("Soil displacement per layer; {thrown:.1}% of the strip's soil thrown")
    } else {
        "Soil displacement per layer".to_owned()
    };
    Plot::new(SIZE.0, SIZE.1)
        .title(title)
        .x_label("layer (tag and mean initial depth below the surface)")
        .y_label("mean displacement ± sd (mm)")
        .bars(&categories, &forward, Some(&sd_forward), Style::palette(0).named("along the machine direction"))
        .bars(&categories, &lateral, Some(&sd_lateral), Style::palette(1).named("lateral"))
        .hline(0.0, "", Style::new(DARK).width(1.0))
        .to_svg()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::testutil::cone;
    use crate::measure::{ReposeParams, measure_repose, surface_profiles};

    /// A complete SVG document with nothing non-finite written.
    fn assert_document(svg: &str) {
        assert!(svg.starts_with("<svg"), "{svg}");
        assert!(svg.trim_end().ends_with("</svg>"), "{svg}");
        assert!(!svg.contains("NaN") && !svg.contains("inf"), "{svg}");
        assert_eq!(svg.matches("<svg").count(), svg.matches("</svg>").count());
    }

    /// The paper's particles (2 mm) on a 35.5° cone of base radius 40 d on a floor at 5 cm.
    fn pile() -> (ReposeProfiles, ReposeMeasurement) {
        let (d, z_floor) = (0.002, 0.05);
        let s = cone(7, d, 40.0 * d, 35.5, [0.0, 0.0], z_floor);
        let params = ReposeParams::on_floor(z_floor).with_axis(0.0, 0.0);
        let profiles = surface_profiles(&s.positions, &s.radii, &params).unwrap();
        let m = measure_repose(&s.positions, &s.radii, &params).unwrap();
        (profiles, m)
    }

    #[test]
    fn repose_picture_shows_the_mean_angle_and_every_flank() {
        let (profiles, m) = pile();
        let svg = repose_svg(&profiles, Some(&m));
        assert_document(&svg);
        assert!(svg.contains(&format!("Angle of repose {} ± {}", deg(m.mean_deg), deg(m.spread_deg))), "{svg}");
        for fit in &m.flanks {
            let label = format!("{} {}", fit.direction, deg(fit.angle_deg));
            assert!(svg.contains(&format!(">{label}<")), "no label {label}");
            assert!(svg.contains(&format!(">{} flank {}<", fit.direction, deg(fit.angle_deg))), "no legend {label}");
        }
        for s in [">band 20%<", ">band 80%<"] {
            assert!(svg.contains(s), "missing {s}");
        }
        // Solid points for the band and hollow ones outside it, four fitted lines.
        assert!(svg.contains(r##"fill="none" stroke="#9a9a9a""##));
        assert_eq!(svg.matches("<polyline").count(), 4);
        // To scale, and no taller than the pile needs, with the floor at the bottom.
        let f = repose_plot(&profiles, Some(&m)).frame();
        let (sx, sy) = f.px_per_unit();
        assert!((sx / sy - 1.0).abs() < 1e-9, "{sx} {sy}");
        let h = profiles.height_m * MM;
        assert!(f.y.0 < 0.0 && f.y.0 > -0.1 * h, "floor near the bottom: {f:?}");
        // At the fixed 480 px height the equal aspect would show over twice the pile's height.
        assert!(f.y.1 > 1.05 * h && f.y.1 < 1.5 * h, "little room above the apex: {f:?}");
    }

    #[test]
    fn a_refused_pile_is_drawn_without_lines_and_says_so() {
        let (profiles, _) = pile();
        let svg = repose_svg(&profiles, None);
        assert_document(&svg);
        assert!(svg.contains("not measured"), "{svg}");
        assert_eq!(svg.matches("<polyline").count(), 0);
        for direction in FlankDirection::ALL {
            assert!(svg.contains(&format!(">{direction} flank<")), "no legend for {direction}");
        }
    }

    #[test]
    fn minus_flanks_are_drawn_left_of_the_axis_and_plus_flanks_right() {
        assert_eq!(side_view_mm(FlankDirection::PlusX, 0.012), 12.0);
        assert_eq!(side_view_mm(FlankDirection::PlusY, 0.012), 12.0);
        assert_eq!(side_view_mm(FlankDirection::MinusX, 0.012), -12.0);
        assert_eq!(side_view_mm(FlankDirection::MinusY, 0.012), -12.0);
    }

    #[test]
    fn fitted_lines_run_along_their_flank_points_above_the_floor() {
        let (profiles, m) = pile();
        let d_mm = m.mean_diameter_m * MM;
        for (flank, fit) in profiles.flanks.iter().zip(&m.flanks) {
            let [(x0, z0), (x1, z1)] = fit_segment(fit, profiles.z_floor);
            // Each end sits at the first and last fitted point's side-view position and within a
            // diameter of its height above the floor (not its absolute height, 50 mm higher).
            let band: Vec<_> = flank.points.iter().filter(|p| p.in_band).collect();
            let (first, last) = (band[0], band[band.len() - 1]);
            assert_eq!(
                (x0, x1),
                (side_view_mm(fit.direction, first.radius_m), side_view_mm(fit.direction, last.radius_m))
            );
            assert!((z0 - (first.z_m - profiles.z_floor) * MM).abs() < d_mm, "{fit:?}: {z0} vs {first:?}");
            assert!((z1 - (last.z_m - profiles.z_floor) * MM).abs() < d_mm, "{fit:?}: {z1} vs {last:?}");
            // Falling away from the axis at the flank's angle, on both sides of the picture.
            let angle = ((z0 - z1) / (x1 - x0).abs()).atan().to_degrees();
            assert!((angle - fit.angle_deg).abs() < 1e-9, "{angle} vs {}", fit.angle_deg);
        }
    }

    #[test]
    fn slide_picture_marks_the_onset_and_trigger() {
        // 2°/s from 25° to 35°, sliding from 31.2° with displacement growing as the square.
        let samples: Vec<(f64, f64, f64)> = (0..=200)
            .map(|i| {
                let t = 0.025 * f64::from(i);
                let angle = 25.0 + 2.0 * t;
                let d = if angle > 31.2 { 0.004 * (angle - 31.2).powi(2) } else { 0.0 };
                (t, angle, d)
            })
            .collect();
        let onset = SlideOnset {
            angle_deg: 31.2,
            time_s: 3.1,
            trigger_angle_deg: 31.9,
            trigger_time_s: 3.45,
            displacement_m: 0.002,
        };
        let svg = slide_svg(&samples, Some(&onset));
        assert_document(&svg);
        for s in [
            ">onset 31.2°<",
            ">trigger 31.9°<",
            "starts to slide at 31.2°",
            "plate angle (°)",
            r#"stroke-dasharray="5 4""#,
        ] {
            assert!(svg.contains(s), "missing {s}");
        }
        // Too many samples for markers: the line only.
        assert_eq!(svg.matches("<circle").count(), 0);
    }

    #[test]
    fn slide_picture_without_onset_says_so_and_skips_bad_samples() {
        let samples = [(0.0, 0.0, 0.0), (0.5, 1.0, f64::NAN), (1.0, 2.0, 1e-5), (1.5, f64::INFINITY, 0.0)];
        let svg = slide_svg(&samples, None);
        assert_document(&svg);
        assert!(svg.contains("no slide detected") && !svg.contains("onset"), "{svg}");
        assert_eq!(svg.matches("<circle").count(), 2, "{svg}");
        assert_document(&slide_svg(&[], None));
    }

    fn layer(tag: u32, depth_mm: f64, forward_mm: f64, lateral_mm: f64) -> LayerDisplacement {
        LayerDisplacement {
            tag,
            count: 100,
            mean_initial_depth_m: depth_mm / MM,
            mean_forward_m: forward_mm / MM,
            sd_forward_m: 0.2 * forward_mm / MM,
            mean_abs_forward_m: forward_mm / MM,
            mean_lateral_m: lateral_mm / MM,
            sd_lateral_m: 5.0 / MM,
            mean_abs_lateral_m: lateral_mm.abs() / MM,
            mean_vertical_m: 0.01,
            sd_vertical_m: 0.005,
            share_displaced: 0.9,
            strip_count: 80,
            share_thrown: Some(0.5),
        }
    }

    fn field(thrown_share: f64) -> FieldMeasurement {
        FieldMeasurement {
            layers: vec![layer(0, 25.0, 151.0, 42.0), layer(1, 75.0, 232.0, -18.0), layer(2, 125.0, 310.0, 61.0)],
            particle_count: 1000,
            strip_count: 240,
            thrown_share,
            share_out_negative_side: 0.2,
            share_out_positive_side: 0.3,
            share_above_surface: 0.125,
        }
    }

    #[test]
    fn field_picture_has_a_bar_pair_per_layer_and_the_thrown_share() {
        let svg = field_svg(&field(0.625));
        assert_document(&svg);
        for s in [
            ">layer 0 (25 mm deep)<",
            ">layer 1 (75 mm deep)<",
            ">layer 2 (125 mm deep)<",
            ">along the machine direction<",
            ">lateral<",
            "62.5% of the strip&#39;s soil thrown",
        ] {
            assert!(svg.contains(s), "missing {s}: {svg}");
        }
        // One error bar per bar: three layers, two directions.
        assert_eq!(svg.matches("<path").count(), 6);
        // 300 mm forward needs a tick at 300.
        assert!(svg.contains(">300<"), "{svg}");
    }

    #[test]
    fn field_picture_without_a_share_or_layers_still_renders() {
        let svg = field_svg(&field(f64::NAN));
        assert_document(&svg);
        assert!(svg.contains(">Soil displacement per layer<"), "{svg}");
        let empty = FieldMeasurement { layers: Vec::new(), ..field(0.0) };
        assert_document(&field_svg(&empty));
    }
}
