//! What a job asks for, as the trials library takes it: the trial, the preset, the parameters.
//!
//! A job the worker cannot read (an unknown trial, preset or parameter, a value out of range) is
//! refused for good: every worker would refuse it again, so it is reported as a non-retryable
//! failure rather than given back.

use trials::{Preset, SoilParams, TrialError, TrialKind};
use wire::Job;

/// One trial run, ready for `trials::run_trial`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TrialSpec {
    /// Which trial.
    pub(crate) kind: TrialKind,
    /// At which scale.
    pub(crate) preset: Preset,
    /// The paper's calibrated set with the job's parameters applied.
    pub(crate) params: SoilParams,
    /// Seed of the particle factory.
    pub(crate) seed: u64,
}

/// Reads a job; the error is the message for the server's `Failure`.
pub(crate) fn trial_spec(job: &Job) -> Result<TrialSpec, String> {
    let kind = TrialKind::parse(&job.trial)
        .ok_or_else(|| format!("unknown trial {:?} (known: repose, slide, field)", job.trial))?;
    let preset = Preset::parse(&job.preset)
        .ok_or_else(|| format!("unknown preset {:?} (known: paper, quick, tiny)", job.preset))?;
    let mut params = SoilParams::default();
    // The map is ordered by name, so a job with two bad parameters always names the same one.
    for (name, value) in &job.parameters {
        params.set(name, *value).map_err(|e| e.to_string())?;
    }
    Ok(TrialSpec { kind, preset, params, seed: job.seed })
}

/// Whether another attempt at a trial that returned this error may succeed: not for a bad
/// parameter (every worker would refuse it), but for a failed part or a full disk.
pub(crate) fn is_retryable(err: &TrialError) -> bool {
    !matches!(err, TrialError::Parameter { .. })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;
    use uuid::Uuid;

    fn job(trial: &str, preset: &str, parameters: &[(&str, f64)]) -> Job {
        Job {
            run_id: Uuid::now_v7(),
            campaign_id: Uuid::now_v7(),
            attempt: 1,
            trial: trial.into(),
            preset: preset.into(),
            parameters: parameters.iter().map(|(n, v)| (n.to_string(), *v)).collect::<BTreeMap<_, _>>(),
            seed: 42,
            lease_s: 60.0,
            heartbeat_s: 10.0,
        }
    }

    #[test]
    fn job_parameters_override_the_calibrated_set_and_the_rest_keep_it() {
        let spec = trial_spec(&job("slide", "tiny", &[("soil_steel.static_friction", 0.61)])).unwrap();
        assert_eq!(spec.kind, TrialKind::Slide);
        assert_eq!(spec.preset, Preset::Tiny);
        assert_eq!(spec.seed, 42);
        assert_eq!(spec.params.get("soil_steel.static_friction").unwrap(), 0.61);
        let defaults = SoilParams::default();
        assert_eq!(
            spec.params.get("soil_soil.rolling_friction").unwrap(),
            defaults.get("soil_soil.rolling_friction").unwrap()
        );
    }

    #[test]
    fn unknown_parameter_is_refused_naming_it() {
        let err = trial_spec(&job("repose", "quick", &[("soil_soil.stickiness", 1.0)])).unwrap_err();
        assert!(err.contains("soil_soil.stickiness"), "{err}");
    }

    #[test]
    fn out_of_range_parameter_is_refused_naming_it() {
        let err = trial_spec(&job("repose", "quick", &[("soil_soil.restitution", 1.5)])).unwrap_err();
        assert!(err.contains("soil_soil.restitution"), "{err}");
    }

    #[test]
    fn unknown_trial_or_preset_is_refused_naming_it() {
        assert!(trial_spec(&job("shear", "quick", &[])).unwrap_err().contains("\"shear\""));
        assert!(trial_spec(&job("repose", "huge", &[])).unwrap_err().contains("\"huge\""));
    }

    #[test]
    fn bad_parameters_are_final_and_other_trial_errors_are_retryable() {
        let bad = TrialError::Parameter { name: "soil.density".into(), reason: "must be positive".into() };
        let disk = TrialError::Io { path: "out/final.vtk".into(), reason: "no space left on device".into() };
        assert!(!is_retryable(&bad));
        assert!(is_retryable(&disk));
    }
}
