//! How a run ended.

use serde::{Deserialize, Serialize};

/// The end of a run: stepping never fails, it says how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum RunOutcome {
    /// Reached the end time or the stop condition.
    Finished {
        /// Steps taken.
        steps: u64,
    },
    /// Stopped on request.
    Cancelled {
        /// Step at which it stopped.
        at_step: u64,
    },
    /// Non-finite values or an absurd overlap: the results are not physics any more.
    Diverged {
        /// Step at which it was detected.
        at_step: u64,
        /// Body index involved.
        particle: usize,
        /// What was wrong.
        reason: String,
    },
}
