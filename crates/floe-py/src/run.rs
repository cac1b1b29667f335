//! The one helper through which every long computation runs: it releases the GIL, works in
//! slices of bounded wall time so that Ctrl-C is seen (as `KeyboardInterrupt`), and maps
//! a failed step to `floe.SimulationError`.

use crate::SimulationError;
use pyo3::prelude::*;
use std::time::Duration;

/// Longest stretch of simulation between two checks for signals.
const SLICE: Duration = Duration::from_millis(200);

/// Calls `work(slice)` without the GIL until it reports completion; `work` returns Ok(true)
/// when done, Ok(false) when its time slice ran out, or a step error.
pub fn run_detached<F>(py: Python<'_>, mut work: F) -> PyResult<()>
where
    F: FnMut(Duration) -> Result<bool, floe_step::StepError> + Send,
{
    loop {
        let done = py.detach(|| work(SLICE)).map_err(|e| SimulationError::new_err(e.to_string()))?;
        py.check_signals()?;
        if done {
            return Ok(());
        }
    }
}
