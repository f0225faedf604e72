//! From a campaign request to its run points: every field checked (each bad one named with the
//! reason), the design built by the rsm crate, the run order randomised as Design-Expert does.

use crate::store::{NewCampaign, NewRun};
use rsm::design::{CcdVariant, Design, box_behnken, central_composite, factorial3};
use rsm::factor::Factor;
use std::collections::BTreeMap;
use trials::{Preset, SoilParams, TrialKind};
use wire::{CampaignSpec, DesignSpec, FieldError};

/// Most centre points a design may ask for: beyond a few dozen they only burn compute.
pub const MAX_CENTER_POINTS: usize = 50;
/// Most replicates per design point.
pub const MAX_REPLICATES: u32 = 20;
/// Most runs in one campaign.
pub const MAX_RUNS: usize = 5000;
/// Most seeds of a verification.
pub const MAX_VERIFICATION_SEEDS: u32 = 100;

/// Checks a spec and builds its runs; `inherited` are the fixed parameters a staged campaign
/// takes from its parent's optimum (the spec's own `fixed` wins over them).
pub fn plan(spec: &CampaignSpec, inherited: &BTreeMap<String, f64>) -> Result<NewCampaign, Vec<FieldError>> {
    let mut errors = Vec::new();
    let mut bad = |field: &str, reason: String| errors.push(FieldError::new(field, reason));
    let name = spec.name.trim();
    if name.is_empty() || name.chars().count() > 200 {
        bad("name", format!("must be 1–200 characters, got {}", name.chars().count()));
    }
    if TrialKind::parse(&spec.trial).is_none() {
        bad("trial", format!("unknown trial {:?} (known: repose, slide, field)", spec.trial));
    }
    if Preset::parse(&spec.preset).is_none() {
        bad("preset", format!("unknown preset {:?} (known: paper, quick, tiny)", spec.preset));
    }
    let mut fixed = inherited.clone();
    for (k, v) in &spec.fixed {
        match check_value(k, *v) {
            Ok(()) => {
                fixed.insert(k.clone(), *v);
            }
            Err(reason) => bad(&format!("fixed.{k}"), reason),
        }
    }
    let mut factors = Vec::new();
    for (i, f) in spec.factors.iter().enumerate() {
        let at = |what: &str| format!("factors[{i}].{what}");
        let mut ok = true;
        if let Err(e) = SoilParams::default().get(&f.name) {
            bad(&at("name"), e.to_string());
            ok = false;
        } else {
            for (what, v) in [("low", f.low), ("high", f.high)] {
                if let Err(reason) = check_value(&f.name, v) {
                    bad(&at(what), reason);
                    ok = false;
                }
            }
        }
        if ok && f.low >= f.high {
            bad(&at("high"), format!("must be above low ({} ≥ {})", f.low, f.high));
            ok = false;
        }
        if spec.factors[..i].iter().any(|g| g.name == f.name) {
            bad(&at("name"), format!("{} is a factor twice", f.name));
            ok = false;
        }
        if spec.fixed.contains_key(&f.name) {
            bad(&at("name"), format!("{} is also fixed", f.name));
            ok = false;
        }
        if ok {
            factors.push(Factor::new(f.name.clone(), f.low, f.high).expect("checked above"));
        }
    }
    if !(1..=MAX_REPLICATES).contains(&spec.replicates) {
        bad("replicates", format!("must be 1–{MAX_REPLICATES}, got {}", spec.replicates));
    }
    if spec.targets.len() > 1 {
        bad("targets", format!("a trial has one response: at most one target, got {}", spec.targets.len()));
    }
    for (i, t) in spec.targets.iter().enumerate() {
        if !t.value.is_finite() {
            bad(&format!("targets[{i}].value"), format!("must be finite, got {}", t.value));
        }
        if let Some(s) = t.spread
            && !(s.is_finite() && s >= 0.0)
        {
            bad(&format!("targets[{i}].spread"), format!("must be finite and ≥ 0, got {s}"));
        }
    }
    let factor_errors = spec.factors.len() != factors.len();
    let design = match &spec.design {
        DesignSpec::Verification { seeds } => {
            if !spec.factors.is_empty() {
                bad("factors", "a verification varies nothing: give the parameter set in fixed".into());
            }
            if !(1..=MAX_VERIFICATION_SEEDS).contains(seeds) {
                bad("design.seeds", format!("must be 1–{MAX_VERIFICATION_SEEDS}, got {seeds}"));
            }
            None
        }
        _ if spec.factors.is_empty() => {
            bad("factors", "at least one factor is needed".into());
            None
        }
        _ if factor_errors => None,
        d => match build(d, factors.clone(), spec.seed) {
            Ok(design) => Some(design),
            Err((field, reason)) => {
                bad(&field, reason);
                None
            }
        },
    };
    if !errors.is_empty() {
        return Err(errors);
    }
    let points: Vec<(u32, String, Vec<f64>)> = match (&spec.design, &design) {
        (DesignSpec::Verification { seeds }, _) => (0..*seeds).map(|k| (k + 1, "replicate".into(), vec![])).collect(),
        (DesignSpec::Points { .. }, Some(d)) => {
            d.points.iter().map(|p| (p.std_order as u32, "point".into(), p.natural.clone())).collect()
        }
        (_, Some(d)) => d
            .in_run_order()
            .iter()
            .map(|p| (p.std_order as u32, p.point_type.as_str().to_string(), p.natural.clone()))
            .collect(),
        (_, None) => unreachable!("a design was built or an error reported"),
    };
    let total = points.len() * spec.replicates as usize;
    if total > MAX_RUNS {
        return Err(vec![FieldError::new("design", format!("{total} runs, more than the {MAX_RUNS} allowed"))]);
    }
    if spec.seed > (i64::MAX as u64) - total as u64 {
        return Err(vec![FieldError::new("seed", format!("must be at most {}", i64::MAX as u64 - total as u64))]);
    }
    let mut runs = Vec::with_capacity(total);
    for (std_order, point_type, natural) in &points {
        for _ in 0..spec.replicates {
            let k = runs.len();
            let factors: BTreeMap<String, f64> =
                spec.factors.iter().zip(natural).map(|(f, v)| (f.name.clone(), *v)).collect();
            let mut parameters = fixed.clone();
            parameters.extend(factors.clone());
            runs.push(NewRun {
                run_order: k as u32 + 1,
                std_order: *std_order,
                point_type: point_type.clone(),
                factors,
                parameters,
                seed: spec.seed + k as u64,
            });
        }
    }
    let mut spec = spec.clone();
    spec.name = name.to_string();
    spec.fixed = fixed;
    Ok(NewCampaign { spec, stage_of: None, verifies: None, runs })
}

/// Checks a parameter's name and value as a trial would take them.
fn check_value(name: &str, v: f64) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("must be finite, got {v}"));
    }
    let mut p = SoilParams::default();
    p.set(name, v).map_err(|e| e.to_string())
}

/// Builds the design; an error names the field.
fn build(d: &DesignSpec, factors: Vec<Factor>, seed: u64) -> Result<Design, (String, String)> {
    let center = |c: &Option<usize>| -> Result<(), (String, String)> {
        match c {
            Some(n) if *n > MAX_CENTER_POINTS => Err((
                "design.center_points".into(),
                format!("{n} centre points is absurd (at most {MAX_CENTER_POINTS})"),
            )),
            _ => Ok(()),
        }
    };
    let rsm_err = |e: rsm::RsmError| match e {
        rsm::RsmError::FactorCount { .. } => ("factors".to_string(), e.to_string()),
        other => ("design".to_string(), other.to_string()),
    };
    let mut design = match d {
        DesignSpec::BoxBehnken { center_points } => {
            center(center_points)?;
            box_behnken(factors, *center_points).map_err(rsm_err)?
        }
        DesignSpec::CentralComposite { variant, center_points, half_fraction } => {
            center(center_points)?;
            let variant = match variant.as_deref().unwrap_or("face_centred") {
                "face_centred" | "face_centered" => CcdVariant::FaceCentred,
                "circumscribed" => CcdVariant::Circumscribed,
                "inscribed" => CcdVariant::Inscribed,
                other => {
                    return Err((
                        "design.variant".into(),
                        format!("unknown variant {other:?} (known: face_centred, circumscribed, inscribed)"),
                    ));
                }
            };
            central_composite(factors, variant, None, *half_fraction, *center_points).map_err(rsm_err)?
        }
        DesignSpec::Factorial { center_points } => {
            center(center_points)?;
            factorial3(factors, *center_points).map_err(rsm_err)?
        }
        DesignSpec::Points { points } => {
            if points.is_empty() || points.len() > MAX_RUNS {
                return Err(("design.points".into(), format!("must hold 1–{MAX_RUNS} points, got {}", points.len())));
            }
            let k = factors.len();
            for (i, p) in points.iter().enumerate() {
                if p.len() != k {
                    return Err((format!("design.points[{i}]"), format!("has {} values for {k} factors", p.len())));
                }
                if let Some(j) = p.iter().position(|v| !v.is_finite()) {
                    return Err((format!("design.points[{i}][{j}]"), format!("must be finite, got {}", p[j])));
                }
                for (j, (v, f)) in p.iter().zip(&factors).enumerate() {
                    check_value(&f.name, *v).map_err(|r| (format!("design.points[{i}][{j}]"), r))?;
                }
            }
            let points = points
                .iter()
                .enumerate()
                .map(|(i, p)| rsm::design::DesignPoint {
                    std_order: i + 1,
                    run_order: i + 1,
                    point_type: rsm::design::PointType::Factorial,
                    coded: p.iter().zip(&factors).map(|(v, f)| f.to_coded(*v)).collect(),
                    natural: p.clone(),
                })
                .collect();
            return Ok(Design { kind: rsm::design::DesignKind::Factorial3, factors, points });
        }
        DesignSpec::Verification { .. } => unreachable!("verifications have no design"),
    };
    design.randomize(seed);
    Ok(design)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::{FactorSpec, Target};

    fn paper_repose() -> CampaignSpec {
        CampaignSpec {
            name: "repose".into(),
            trial: "repose".into(),
            preset: "quick".into(),
            fixed: BTreeMap::new(),
            fixed_from: None,
            factors: vec![
                FactorSpec { name: "soil_soil.surface_energy".into(), low: 0.1, high: 0.3 },
                FactorSpec { name: "soil_soil.static_friction".into(), low: 0.3, high: 0.9 },
                FactorSpec { name: "soil_soil.rolling_friction".into(), low: 0.01, high: 0.3 },
                FactorSpec { name: "soil_soil.restitution".into(), low: 0.1, high: 0.5 },
            ],
            design: DesignSpec::BoxBehnken { center_points: Some(5) },
            replicates: 1,
            seed: 1,
            targets: vec![Target { value: 35.5, spread: None }],
        }
    }

    #[test]
    fn the_papers_repose_campaign_has_29_runs_with_their_own_seeds() {
        let c = plan(&paper_repose(), &BTreeMap::new()).unwrap();
        assert_eq!(c.runs.len(), 29);
        assert_eq!(c.runs.iter().filter(|r| r.point_type == "center").count(), 5);
        let seeds: std::collections::BTreeSet<u64> = c.runs.iter().map(|r| r.seed).collect();
        assert_eq!(seeds.len(), 29, "centre points need different seeds for pure error");
        let orders: Vec<u32> = c.runs.iter().map(|r| r.std_order).collect();
        assert_ne!(orders, (1..=29).collect::<Vec<_>>(), "run order is randomised");
        assert!(c.runs.iter().all(|r| r.parameters.len() == 4 && r.factors.len() == 4));
    }

    #[test]
    fn staged_parameters_are_inherited_and_the_specs_own_win() {
        let mut s = paper_repose();
        s.factors.truncate(3);
        s.factors[0].name = "soil_steel.static_friction".into();
        s.design = DesignSpec::BoxBehnken { center_points: None };
        s.fixed.insert("soil_soil.restitution".into(), 0.3);
        let inherited = BTreeMap::from([
            ("soil_soil.restitution".to_string(), 0.207),
            ("soil_soil.surface_energy".to_string(), 0.2),
        ]);
        let c = plan(&s, &inherited).unwrap();
        assert_eq!(c.runs.len(), 17, "three factors, five centre points");
        assert!(c.runs.iter().all(|r| r.parameters["soil_soil.restitution"] == 0.3));
        assert!(c.runs.iter().all(|r| r.parameters["soil_soil.surface_energy"] == 0.2));
    }

    #[test]
    fn every_bad_field_is_named_with_its_reason() {
        let mut s = paper_repose();
        s.trial = "drop".into();
        s.preset = "huge".into();
        s.factors[0].low = 0.5; // above high
        s.factors[1].name = "soil_soil.stickiness".into();
        s.factors[2].high = f64::NAN;
        s.replicates = 0;
        s.fixed.insert("soil_soil.restitution".into(), 2.0);
        let errors = plan(&s, &BTreeMap::new()).unwrap_err();
        let fields: Vec<&str> = errors.iter().map(|e| e.field.as_str()).collect();
        for want in [
            "trial",
            "preset",
            "factors[0].high",
            "factors[1].name",
            "factors[2].high",
            "replicates",
            "fixed.soil_soil.restitution",
        ] {
            assert!(fields.contains(&want), "{want} not named in {errors:?}");
        }
        assert!(errors.iter().find(|e| e.field == "factors[1].name").unwrap().reason.contains("stickiness"));
    }

    #[test]
    fn designs_refuse_impossible_factor_counts_and_absurd_centre_points() {
        let mut s = paper_repose();
        s.factors.truncate(2);
        let e = plan(&s, &BTreeMap::new()).unwrap_err();
        assert_eq!(e[0].field, "factors", "{e:?}");
        assert!(e[0].reason.contains("3 to 7"), "{e:?}");
        let mut s = paper_repose();
        s.design = DesignSpec::BoxBehnken { center_points: Some(1000) };
        assert_eq!(plan(&s, &BTreeMap::new()).unwrap_err()[0].field, "design.center_points");
        let mut s = paper_repose();
        s.factors.clear();
        assert_eq!(plan(&s, &BTreeMap::new()).unwrap_err()[0].field, "factors");
    }

    #[test]
    fn a_verification_runs_the_fixed_set_with_n_seeds() {
        let mut s = paper_repose();
        s.factors.clear();
        s.fixed.insert("soil_soil.rolling_friction".into(), 0.01);
        s.design = DesignSpec::Verification { seeds: 3 };
        let c = plan(&s, &BTreeMap::new()).unwrap();
        assert_eq!(c.runs.iter().map(|r| r.seed).collect::<Vec<_>>(), [1, 2, 3]);
        assert!(c.runs.iter().all(|r| r.parameters["soil_soil.rolling_friction"] == 0.01 && r.factors.is_empty()));
    }
}
