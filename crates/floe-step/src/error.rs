//! Why a run stopped.

use std::fmt;

/// The kind of failure that stopped a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FailureKind {
    /// A position, weight, mass or momentum became NaN or infinite, or a mass or weight
    /// became non-positive.
    NonFinite,
    /// A particle left the domain bounds.
    Escaped,
    /// The time step fell below the smallest allowed value.
    TimeStepCollapse,
    /// A rigid body's position, orientation or velocity became NaN or infinite.
    BodyNonFinite,
}

/// A failed step: what happened, to which particle (its creation id) or body (its index), at
/// which step and time.
/// The simulation keeps the state from before the failed step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepError {
    /// What went wrong.
    pub kind: FailureKind,
    /// Creation id of the offending particle, or index of the offending body.
    pub particle: u32,
    /// Number of the step that failed (steps completed before it).
    pub step: u64,
    /// Simulated time at the start of the failed step \[s\].
    pub time: f64,
    /// Human-readable details (values, positions).
    pub detail: String,
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            FailureKind::NonFinite => "non-finite state",
            FailureKind::Escaped => "particle left the domain",
            FailureKind::TimeStepCollapse => "time step collapsed",
            FailureKind::BodyNonFinite => "non-finite body state",
        };
        let subject = match self.kind {
            FailureKind::BodyNonFinite => "body",
            _ => "particle",
        };
        write!(
            f,
            "{what}: {subject} {} at step {} (t = {:.6e} s): {}; the state before this step is kept",
            self.particle, self.step, self.time, self.detail
        )
    }
}

impl std::error::Error for StepError {}
