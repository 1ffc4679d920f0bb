//! Monte Carlo robustness: many runs of a scenario, each with its own draw of disturbances
//! ([`Scenario::trial`]), every controller on every draw, in parallel on every core; the
//! success rate of each controller with its confidence interval, and the distributions of
//! tracking errors and slips.
//!
//! Trial `i`'s draw depends only on the seed and `i`, so any split of the trials (threads,
//! [`shard`], machines) gives the same results, and shards' outputs concatenate.

use std::ops::Range;

use rayon::prelude::*;

use super::controllers::{simulate_named, ControllerKind};
use super::metrics::SimResult;
use super::scenario::{Disturbances, Scenario};
use crate::error::{Error, Result};

/// One trial: its draw and each controller's run (their time series dropped).
#[derive(Clone, Debug)]
pub struct TrialResult {
    /// Trial index.
    pub trial: usize,
    /// The disturbances it drew (the scenario's own included).
    pub disturbances: Disturbances,
    /// Why the trial could not start (a displaced hold out of reach): no runs then.
    pub start_error: Option<String>,
    /// One run per controller, in the order asked.
    pub runs: Vec<SimResult>,
}

/// A run succeeds when it completes the plan without falling.
pub fn succeeded(r: &SimResult) -> bool {
    r.completed && !r.fell
}

/// One controller's figures over the trials.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerStats {
    /// The controller.
    pub controller: String,
    /// Trials run (started).
    pub trials: usize,
    /// Of which succeeded ([`succeeded`]).
    pub successes: usize,
    /// Trials that fell.
    pub fell: usize,
    /// Trials with at least one slip.
    pub with_slips: usize,
    /// Slips over all trials.
    pub slips: usize,
    /// Of which slid more than 1 mm and more than 5 mm ([`SlipRecord::slid`](super::SlipRecord);
    /// 5 mm is the rule the MuJoCo comparison counts by).
    pub slips_over: [usize; 2],
    /// Max tracking error of each trial, sorted (m).
    pub max_errors: Vec<f64>,
}

impl ControllerStats {
    /// Success rate.
    pub fn rate(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.successes as f64 / self.trials as f64
        }
    }

    /// The 95 % Wilson score interval of the success rate (exact at the ends: 0 of n has
    /// an upper bound above 0).
    pub fn interval(&self) -> (f64, f64) {
        wilson(self.successes, self.trials, 1.959_963_984_540_054)
    }

    /// The `p`-quantile (0 to 1) of the max tracking errors (nearest rank).
    pub fn error_quantile(&self, p: f64) -> f64 {
        let n = self.max_errors.len();
        if n == 0 {
            return f64::NAN;
        }
        let k = ((p * n as f64).ceil() as usize).clamp(1, n) - 1;
        self.max_errors[k]
    }
}

/// The Wilson score interval of `s` successes in `n` at `z` standard deviations.
pub fn wilson(s: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (nf, p) = (n as f64, s as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / (1.0 + z2 / nf);
    // At the ends the bound is exactly 0 or 1 (not a round-off away).
    let lo = if s == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if s == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

/// Summary of a batch of trials.
#[derive(Clone, Debug, PartialEq)]
pub struct TrialSummary {
    /// Trials in the range.
    pub trials: usize,
    /// Trials that could not start.
    pub not_started: usize,
    /// Per controller, in the order asked.
    pub controllers: Vec<ControllerStats>,
    /// Wall time (s).
    pub seconds: f64,
}

/// The trials of shard `index` of `count` (0-based): a contiguous share of `0..n`.
///
/// # Errors
/// [`Error::InvalidInput`] for `count` 0 or `index ≥ count`.
pub fn shard(n: usize, index: usize, count: usize) -> Result<Range<usize>> {
    if count == 0 || index >= count {
        return Err(Error::invalid(
            "shard",
            format!("{index}/{count}: give I/N with 0 ≤ I < N"),
        ));
    }
    Ok(n * index / count..n * (index + 1) / count)
}

/// Runs trials `range` of the scenario seeded `seed` with each controller of `kinds`, on
/// every core, handing each trial to `sink` in order and the number done to `progress`.
///
/// # Errors
/// A scenario without a `trials:` section; a simulation that cannot run; the sink's errors.
/// A trial whose start is out of reach on its drawn holds is its
/// [`TrialResult::start_error`].
pub fn run_trials(
    sc: &Scenario,
    kinds: &[ControllerKind],
    seed: u64,
    range: Range<usize>,
    progress: &(dyn Fn(usize) + Sync),
    mut sink: impl FnMut(&TrialResult) -> Result<()>,
) -> Result<TrialSummary> {
    if sc.trials.is_empty() {
        return Err(Error::invalid(
            format!("scenario {}", sc.file.display()),
            "it has no `trials:` section (the distributions trials draw from)",
        ));
    }
    let t0 = std::time::Instant::now();
    let mut summary = TrialSummary {
        trials: 0,
        not_started: 0,
        controllers: kinds
            .iter()
            .map(|k| ControllerStats {
                controller: k.as_str().to_string(),
                trials: 0,
                successes: 0,
                fell: 0,
                with_slips: 0,
                slips: 0,
                slips_over: [0, 0],
                max_errors: Vec::new(),
            })
            .collect(),
        seconds: 0.0,
    };
    let batch = 8 * rayon::current_num_threads().max(1);
    let mut next = range.start;
    while next < range.end {
        let end = (next + batch).min(range.end);
        let results: Vec<TrialResult> = (next..end)
            .into_par_iter()
            .map(|i| one_trial(sc, kinds, seed, i))
            .collect::<Result<_>>()?;
        for r in &results {
            summary.trials += 1;
            if r.start_error.is_some() {
                summary.not_started += 1;
            }
            for (st, run) in summary.controllers.iter_mut().zip(&r.runs) {
                st.trials += 1;
                st.successes += usize::from(succeeded(run));
                st.fell += usize::from(run.fell);
                st.with_slips += usize::from(!run.slips.is_empty());
                st.slips += run.slips.len();
                for (n, mm) in st.slips_over.iter_mut().zip([1e-3, 5e-3]) {
                    *n += run.slips.iter().filter(|s| s.slid > mm).count();
                }
                st.max_errors.push(run.max_tracking_error);
            }
            sink(r)?;
        }
        progress(end - range.start);
        next = end;
    }
    for st in &mut summary.controllers {
        st.max_errors.sort_by(f64::total_cmp);
    }
    summary.seconds = t0.elapsed().as_secs_f64();
    Ok(summary)
}

/// Trial `i`: its draw, then every controller on it. A start out of reach on the drawn
/// holds is the trial's result (not started); a simulation that cannot run is an error of
/// the whole batch (the scenario, not the draw, is wrong).
fn one_trial(sc: &Scenario, kinds: &[ControllerKind], seed: u64, i: usize) -> Result<TrialResult> {
    let trial = match sc.trial(seed, i as u64) {
        Ok(t) => t,
        Err(e) => {
            return Ok(TrialResult {
                trial: i,
                disturbances: sc.disturbances.clone(),
                start_error: Some(e.to_string()),
                runs: Vec::new(),
            })
        }
    };
    let mut runs = Vec::with_capacity(kinds.len());
    for k in kinds {
        let mut r = simulate_named(&trial, *k, &mut |_| {})?;
        r.ticks = Vec::new();
        runs.push(r);
    }
    Ok(TrialResult {
        trial: i,
        disturbances: trial.disturbances,
        start_error: None,
        runs,
    })
}
