//! Keeping a job's lease: a heartbeat with the latest progress every `heartbeat_s`, until the
//! server says stop (campaign cancelled), the lease is lost, or the caller drops the future.

use crate::client::{CallError, Client};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;
use tokio::time::{Instant, MissedTickBehavior};
use wire::Job;

/// Used when a job's heartbeat period is missing or nonsense.
const DEFAULT_PERIOD: Duration = Duration::from_secs(10);

/// Why the lease ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum LeaseEnd {
    /// The campaign was cancelled (`proceed: false`).
    Cancelled,
    /// 409: another attempt holds the job.
    Lost,
    /// The server refused the heartbeat for another reason (the status and its error).
    Refused(String),
}

/// Most reports kept between two heartbeats: past it every other one is dropped (the latest
/// kept), so a long gap between beats still sends its whole span, at a coarser step.
pub(crate) const MAX_PENDING: usize = 500;

/// The progress of the running trial, shared between the trial's thread (which writes it) and
/// the heartbeat (which reads it): the latest report, and those since the last heartbeat for the
/// server's time series.
#[derive(Debug, Clone)]
pub(crate) struct Latest {
    state: Arc<Mutex<Reports>>,
    started: Instant,
}

#[derive(Debug, Default)]
struct Reports {
    latest: Option<trials::Progress>,
    pending: Vec<wire::ProgressSample>,
}

fn sample(p: &trials::Progress) -> wire::ProgressSample {
    wire::ProgressSample {
        fraction: p.fraction,
        sim_time_s: p.time_s,
        kinetic_energy_j: p.kinetic_energy_j,
        angle_deg: p.angle_deg,
        elapsed_s: p.elapsed_s,
    }
}

/// Halves `pending`, keeping its last report.
fn thin(pending: &mut Vec<wire::ProgressSample>) {
    let n = pending.len();
    let mut k = 0;
    pending.retain(|_| {
        k += 1;
        k % 2 == 0 || k == n
    });
}

impl Latest {
    /// No progress yet; the wall clock of the run starts now.
    pub(crate) fn new() -> Latest {
        Latest { state: Arc::new(Mutex::new(Reports::default())), started: Instant::now() }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Reports> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Records a progress report.
    pub(crate) fn set(&self, p: &trials::Progress) {
        let mut r = self.lock();
        r.latest = Some(*p);
        r.pending.push(sample(p));
        if r.pending.len() > MAX_PENDING {
            thin(&mut r.pending);
        }
    }

    /// What the next heartbeat says: the latest progress (fraction 0 before the first) with the
    /// reports since the previous heartbeat, which it takes.
    pub(crate) fn to_wire(&self, attempt: u32) -> wire::Progress {
        let mut r = self.lock();
        let samples = std::mem::take(&mut r.pending);
        match r.latest {
            Some(p) => wire::Progress {
                attempt,
                fraction: p.fraction,
                sim_time_s: p.time_s,
                kinetic_energy_j: p.kinetic_energy_j,
                angle_deg: p.angle_deg,
                elapsed_s: p.elapsed_s,
                samples,
            },
            None => wire::Progress {
                attempt,
                fraction: 0.0,
                sim_time_s: 0.0,
                kinetic_energy_j: 0.0,
                angle_deg: None,
                elapsed_s: self.started.elapsed().as_secs_f64(),
                samples,
            },
        }
    }

    /// Puts back the reports of a heartbeat that got no answer, before any that came since, so
    /// the next one sends them.
    pub(crate) fn restore(&self, mut samples: Vec<wire::ProgressSample>) {
        let mut r = self.lock();
        samples.append(&mut r.pending);
        r.pending = samples;
        while r.pending.len() > MAX_PENDING {
            thin(&mut r.pending);
        }
    }
}

/// The heartbeat period for a job: its `heartbeat_s`, but at most half the lease so one lost
/// heartbeat never costs the lease, and at least 0.1 s so a bad job cannot make the worker spin.
pub(crate) fn period(job: &Job) -> Duration {
    let mut s = if job.heartbeat_s.is_finite() && job.heartbeat_s > 0.0 {
        job.heartbeat_s
    } else {
        DEFAULT_PERIOD.as_secs_f64()
    };
    if job.lease_s.is_finite() && job.lease_s > 0.0 {
        s = s.min(job.lease_s / 2.0);
    }
    Duration::from_secs_f64(s.max(0.1))
}

/// Heartbeats until the lease ends. A heartbeat that gets no answer is logged and the next one
/// is sent on time: the lease outlasts a few missed beats.
pub(crate) async fn keep(client: &Client, job: &Job, latest: &Latest) -> LeaseEnd {
    let period = period(job);
    // One beat may take up to a period, so beats never pile up; 30 s at most.
    let timeout = period.clamp(Duration::from_secs(1), Duration::from_secs(30));
    let mut ticks = tokio::time::interval_at(Instant::now() + period, period);
    ticks.set_missed_tick_behavior(MissedTickBehavior::Delay);
    loop {
        ticks.tick().await;
        let beat = latest.to_wire(job.attempt);
        match client.heartbeat(job.run_id, &beat, timeout).await {
            Ok(reply) if !reply.proceed => return LeaseEnd::Cancelled,
            Ok(reply) => tracing::debug!(lease_s = reply.lease_s, "heartbeat"),
            Err(CallError::LeaseLost) => return LeaseEnd::Lost,
            Err(CallError::GaveUp(e)) => {
                tracing::warn!(error = %e, "heartbeat got no answer; trying again next beat");
                latest.restore(beat.samples);
            }
            Err(e) => return LeaseEnd::Refused(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uuid::Uuid;

    fn job(heartbeat_s: f64, lease_s: f64) -> Job {
        Job {
            run_id: Uuid::now_v7(),
            campaign_id: Uuid::now_v7(),
            attempt: 3,
            trial: "repose".into(),
            preset: "tiny".into(),
            parameters: Default::default(),
            seed: 1,
            lease_s,
            heartbeat_s,
        }
    }

    #[test]
    fn heartbeat_period_is_the_jobs_but_at_most_half_the_lease() {
        assert_eq!(period(&job(10.0, 60.0)), Duration::from_secs(10));
        assert_eq!(period(&job(10.0, 12.0)), Duration::from_secs(6));
        assert_eq!(period(&job(f64::NAN, 60.0)), DEFAULT_PERIOD);
        assert_eq!(period(&job(0.0, 0.0)), DEFAULT_PERIOD);
        assert_eq!(period(&job(0.001, 60.0)), Duration::from_millis(100));
    }

    #[test]
    fn progress_before_the_first_report_is_fraction_zero_then_the_latest() {
        let latest = Latest::new();
        let p = latest.to_wire(3);
        assert_eq!((p.attempt, p.fraction, p.angle_deg), (3, 0.0, None));
        latest.set(&trials::Progress {
            fraction: 0.4,
            time_s: 1.2,
            kinetic_energy_j: 0.5,
            angle_deg: Some(33.0),
            elapsed_s: 7.0,
        });
        let p = latest.to_wire(3);
        assert_eq!(
            (p.fraction, p.sim_time_s, p.kinetic_energy_j, p.angle_deg, p.elapsed_s),
            (0.4, 1.2, 0.5, Some(33.0), 7.0)
        );
        assert_eq!(p.samples.len(), 1, "the report since the last beat");
        assert!(latest.to_wire(3).samples.is_empty(), "a beat takes the reports it sends");
    }

    fn report(t: f64) -> trials::Progress {
        trials::Progress { fraction: t / 10.0, time_s: t, kinetic_energy_j: 1.0, angle_deg: None, elapsed_s: t }
    }

    #[test]
    fn reports_between_beats_are_bounded_and_keep_the_latest() {
        let latest = Latest::new();
        for k in 0..(3 * MAX_PENDING) {
            latest.set(&report(k as f64));
        }
        let p = latest.to_wire(1);
        assert!(p.samples.len() <= MAX_PENDING && p.samples.len() > MAX_PENDING / 4, "{}", p.samples.len());
        assert_eq!(p.samples.last().unwrap().sim_time_s, (3 * MAX_PENDING - 1) as f64);
        assert!(p.samples.windows(2).all(|w| w[0].sim_time_s < w[1].sim_time_s), "in order");
    }

    #[test]
    fn the_reports_of_an_unanswered_beat_go_with_the_next() {
        let latest = Latest::new();
        latest.set(&report(1.0));
        let lost = latest.to_wire(1);
        latest.set(&report(2.0));
        latest.restore(lost.samples);
        let times: Vec<f64> = latest.to_wire(1).samples.iter().map(|s| s.sim_time_s).collect();
        assert_eq!(times, [1.0, 2.0]);
    }
}
