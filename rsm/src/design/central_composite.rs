//! Central composite designs (Box, G.E.P. & Wilson, K.B. 1951, "On the experimental attainment of
//! optimum conditions", J. R. Stat. Soc. B 13, 1–45), with the rotatable axial distance of Box &
//! Hunter (1957).
//!
//! A two-level factorial (2^k, or for five and more factors the resolution V half fraction 2^(k−1)
//! with the last factor the product of the others, I = AB…K), 2k axial points on the factor axes and
//! centre points. The factorial estimates the linear and interaction terms, the axial points the
//! quadratic ones.

use super::{CcdVariant, Design, DesignKind, PointType, rotatable_alpha};
use crate::error::{Result, RsmError};
use crate::factor::{Factor, check_factors};

/// Fewest and most factors a central composite design is built for.
const MIN_FACTORS: usize = 2;
const MAX_FACTORS: usize = 7;

/// Fewest factors for the half fraction: below five it aliases two-factor interactions with main
/// effects (k = 3, resolution III) or with each other (k = 4, resolution IV).
const MIN_FACTORS_HALF: usize = 5;

/// Number of factorial points: 2^k, or 2^(k−1) for the half fraction.
pub(crate) fn factorial_count(k: usize, half_fraction: bool) -> usize {
    if half_fraction { 1 << (k - 1) } else { 1 << k }
}

/// Factorial points at ±1 in standard order (first factor fastest). With `half = Some(sign)` the
/// last factor is `sign` times the product of the others (sign +1 is Design-Expert's fraction).
pub(crate) fn factorial_pattern(k: usize, half: Option<i8>) -> Vec<Vec<i8>> {
    let free = if half.is_some() { k - 1 } else { k };
    (0..1usize << free)
        .map(|combo| {
            let mut run: Vec<i8> = (0..free).map(|bit| if combo >> bit & 1 == 1 { 1 } else { -1 }).collect();
            if let Some(sign) = half {
                run.push(sign * run.iter().product::<i8>());
            }
            run
        })
        .collect()
}

/// Axial points in standard order, −α then +α for each factor in turn, as symbols ±2 (so that they
/// differ from the factorial ±1 whatever α is).
pub(crate) fn axial_pattern(k: usize) -> Vec<Vec<i8>> {
    (0..k)
        .flat_map(|j| {
            [-2i8, 2].map(|s| {
                let mut run = vec![0i8; k];
                run[j] = s;
                run
            })
        })
        .collect()
}

/// Default number of centre points, Design-Expert's defaults: 5 for two factors (13 runs), 6 for
/// three and more.
pub(crate) fn default_center_points(k: usize) -> usize {
    if k == 2 { 5 } else { 6 }
}

/// A central composite design for 2 to 7 factors, in standard order (factorial, axial, centre).
///
/// - `variant`: [`CcdVariant::Circumscribed`] puts the factorial at ±1 and the axial points at ±α
///   (outside the factor ranges); [`CcdVariant::FaceCentred`] uses α = 1, whatever `alpha` says;
///   [`CcdVariant::Inscribed`] puts the axial points at ±1 and the factorial at ±1/α, so that every
///   run stays inside the ranges.
/// - `alpha`: axial distance in units of the factorial half-width; `None` is the rotatable value
///   (number of factorial points)^(1/4): 1.414, 1.682, 2, 2.378 for 2–5 factors. It must be finite
///   and positive, and at least 1 for an inscribed design (else its factorial leaves the ranges).
/// - `half_fraction`: the 2^(k−1) fraction, allowed from five factors.
/// - `center_points`: `None` takes Design-Expert's default (5 for two factors, 6 otherwise).
///
/// Errors: [`RsmError::FactorCount`] outside 2..=7 factors, [`RsmError::Factor`] for a duplicated
/// name, [`RsmError::Invalid`] for `alpha` or `half_fraction`.
pub fn central_composite(
    factors: Vec<Factor>,
    variant: CcdVariant,
    alpha: Option<f64>,
    half_fraction: bool,
    center_points: Option<usize>,
) -> Result<Design> {
    check_factors("Central composite", &factors, MIN_FACTORS, MAX_FACTORS)?;
    let k = factors.len();
    if half_fraction && k < MIN_FACTORS_HALF {
        return Err(RsmError::invalid(
            "half_fraction",
            format!(
                "a half fraction needs {MIN_FACTORS_HALF} or more factors, got {k}: with fewer, two-factor \
                 interactions are aliased with main effects or with each other"
            ),
        ));
    }
    if let Some(a) = alpha
        && !(a.is_finite() && a > 0.0)
    {
        return Err(RsmError::invalid("alpha", format!("must be a finite number above 0, got {a}")));
    }
    let n_factorial = factorial_count(k, half_fraction);
    let alpha = match variant {
        CcdVariant::FaceCentred => 1.0,
        _ => alpha.unwrap_or_else(|| rotatable_alpha(n_factorial)),
    };
    if variant == CcdVariant::Inscribed && alpha < 1.0 {
        return Err(RsmError::invalid(
            "alpha",
            format!("an inscribed design needs α ≥ 1 so that its factorial points stay inside the ranges, got {alpha}"),
        ));
    }
    // Coded position of the factorial corners and of the axial points.
    let (corner, axial) = match variant {
        CcdVariant::Circumscribed => (1.0, alpha),
        CcdVariant::FaceCentred => (1.0, 1.0),
        CcdVariant::Inscribed => (1.0 / alpha, 1.0),
    };
    let n_center = center_points.unwrap_or_else(|| default_center_points(k));
    let half = half_fraction.then_some(1i8);
    let mut coded: Vec<(PointType, Vec<f64>)> = factorial_pattern(k, half)
        .into_iter()
        .map(|run| (PointType::Factorial, run.into_iter().map(|s| f64::from(s) * corner).collect()))
        .collect();
    coded.extend(
        axial_pattern(k)
            .into_iter()
            .map(|run| (PointType::Axial, run.into_iter().map(|s| f64::from(s) / 2.0 * axial).collect())),
    );
    coded.extend((0..n_center).map(|_| (PointType::Center, vec![0.0; k])));
    let kind = DesignKind::CentralComposite { variant, alpha, half_fraction };
    Ok(Design::from_coded(kind, factors, coded))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn abstract_factors(k: usize) -> Vec<Factor> {
        (0..k).map(|i| Factor::new(crate::factor::letter(i).to_string(), -1.0, 1.0).unwrap()).collect()
    }

    fn alpha_of(d: &Design) -> f64 {
        match d.kind {
            DesignKind::CentralComposite { alpha, .. } => alpha,
            _ => panic!("not a CCD: {:?}", d.kind),
        }
    }

    #[test]
    fn run_counts_are_factorial_plus_axial_plus_centre() {
        for k in 2..=7 {
            let d = central_composite(abstract_factors(k), CcdVariant::Circumscribed, None, false, None).unwrap();
            assert_eq!(d.count(PointType::Factorial), 1 << k);
            assert_eq!(d.count(PointType::Axial), 2 * k);
            assert_eq!(d.center_points(), if k == 2 { 5 } else { 6 });
        }
        for k in 5..=7 {
            let d = central_composite(abstract_factors(k), CcdVariant::Circumscribed, None, true, Some(2)).unwrap();
            assert_eq!(d.len(), (1 << (k - 1)) + 2 * k + 2);
        }
        assert_eq!(
            central_composite(abstract_factors(3), CcdVariant::Circumscribed, None, false, None).unwrap().name(),
            "Central composite (circumscribed, rotatable α = 1.682), 3 factors, 8 factorial + 6 axial + 6 centre = 20 runs"
        );
    }

    #[test]
    fn rotatable_alpha_is_the_fourth_root_of_the_factorial_size() {
        // The published values are rounded to three decimals.
        for (k, want) in [(2, 1.414), (3, 1.682), (4, 2.0), (5, 2.378)] {
            let d = central_composite(abstract_factors(k), CcdVariant::Circumscribed, None, false, None).unwrap();
            assert_relative_eq!(alpha_of(&d), want, epsilon = 5e-4);
            let axial_max = d.points.iter().flat_map(|p| p.coded.iter()).fold(0.0f64, |m, c| m.max(c.abs()));
            assert_relative_eq!(axial_max, alpha_of(&d));
        }
        let d = central_composite(abstract_factors(5), CcdVariant::Circumscribed, None, true, None).unwrap();
        assert_relative_eq!(alpha_of(&d), 2.0, epsilon = 1e-12);
    }

    #[test]
    fn half_fraction_sets_the_last_factor_to_the_product_of_the_others() {
        let d = central_composite(abstract_factors(5), CcdVariant::Circumscribed, None, true, None).unwrap();
        for p in d.points.iter().filter(|p| p.point_type == PointType::Factorial) {
            assert_eq!(p.coded[4], p.coded[..4].iter().product::<f64>());
        }
    }

    #[test]
    fn half_fraction_below_five_factors_is_refused() {
        let e = central_composite(abstract_factors(4), CcdVariant::Circumscribed, None, true, None).unwrap_err();
        assert!(e.to_string().starts_with("half_fraction: a half fraction needs 5 or more factors, got 4"), "{e}");
    }

    #[test]
    fn inscribed_design_stays_within_plus_minus_one_with_axial_points_at_the_limits() {
        for k in 2..=7 {
            for half in [false, true] {
                if half && k < 5 {
                    continue;
                }
                let d = central_composite(abstract_factors(k), CcdVariant::Inscribed, None, half, None).unwrap();
                let max = d.points.iter().flat_map(|p| p.coded.iter()).fold(0.0f64, |m, c| m.max(c.abs()));
                assert_eq!(max, 1.0, "{k} factors, half {half}");
                for p in d.points.iter().filter(|p| p.point_type == PointType::Factorial) {
                    assert!(p.coded.iter().all(|c| (c.abs() - 1.0 / alpha_of(&d)).abs() < 1e-15));
                }
            }
        }
    }

    #[test]
    fn face_centred_design_has_alpha_one_whatever_is_asked() {
        let d = central_composite(abstract_factors(3), CcdVariant::FaceCentred, Some(1.7), false, None).unwrap();
        assert_eq!(alpha_of(&d), 1.0);
        assert!(d.points.iter().flat_map(|p| p.coded.iter()).all(|&c| c == -1.0 || c == 0.0 || c == 1.0));
    }

    #[test]
    fn user_alpha_must_be_finite_and_positive() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e =
                central_composite(abstract_factors(3), CcdVariant::Circumscribed, Some(bad), false, None).unwrap_err();
            assert!(e.to_string().starts_with("alpha: "), "{e}");
        }
        assert!(central_composite(abstract_factors(3), CcdVariant::Inscribed, Some(0.5), false, None).is_err());
        let d = central_composite(abstract_factors(3), CcdVariant::Circumscribed, Some(1.5), false, None).unwrap();
        assert_eq!(alpha_of(&d), 1.5);
    }

    #[test]
    fn every_column_is_balanced_for_every_variant_and_size() {
        for k in 2..=7 {
            for variant in [CcdVariant::Circumscribed, CcdVariant::FaceCentred, CcdVariant::Inscribed] {
                for half in [false, true] {
                    if half && k < 5 {
                        continue;
                    }
                    let d = central_composite(abstract_factors(k), variant, None, half, None).unwrap();
                    for j in 0..k {
                        let sum: f64 = d.points.iter().map(|p| p.coded[j]).sum();
                        // Sums of ±1/α and ±α terms that cancel pairwise, up to rounding.
                        assert!(sum.abs() < 1e-12, "{k} factors, {variant:?}, half {half}, column {j}: {sum}");
                    }
                }
            }
        }
    }

    #[test]
    fn fewer_than_2_or_more_than_7_factors_are_refused() {
        for k in [1, 8] {
            let e = central_composite(abstract_factors(k), CcdVariant::Circumscribed, None, false, None).unwrap_err();
            assert_eq!(e.to_string(), format!("Central composite needs 2 to 7 factors, got {k}"));
        }
    }
}
