//! A run with its recording: each output handed to the caller's observer and to a [`Recorder`]
//! where there is one, the recording finished however the run ended, and a run the recorder
//! stopped (a recording that could not be written) marked `failed` with the reason. The CLI's
//! `run` and the Python module's `run` are this, with a progress bar or a callback as observer.

use std::ops::ControlFlow;

use crate::engine::Skips;
use crate::run::{run_until, Frame, Problem, RunError, Status, Summary};

use super::{RecordError, Recorder};

/// How a recorded run ended.
#[derive(Debug)]
pub struct RecordedRun {
    /// the run's summary (`failed` if the recorder stopped it), or the error that stopped it
    pub result: Result<Summary, RunError>,
    /// the outputs in the finished recording (`None` without one), or why it could not be finished
    pub recorded: Result<Option<u64>, RecordError>,
}

/// Run `problem` to its end, each output handed to `observer` and then to `recorder`; stop when
/// either breaks or when `interrupted` says so (asked before every step, as by [`run_until`]).
pub fn run_recorded(
    problem: &Problem,
    mut recorder: Option<Recorder>,
    observer: &mut dyn FnMut(&Frame<'_>) -> ControlFlow<()>,
    interrupted: &dyn Fn() -> bool,
) -> RecordedRun {
    let mut recording_failed = false;
    let result = run_until(
        problem,
        Skips::default(),
        &mut |f: &Frame<'_>| {
            let asked = observer(f);
            let recorded = recorder.as_mut().map_or(ControlFlow::Continue(()), |r| r.observe(f));
            recording_failed |= recorded.is_break();
            if asked.is_break() {
                asked
            } else {
                recorded
            }
        },
        interrupted,
    );
    let failure = result.as_ref().err().map(ToString::to_string);
    let recorded = recorder
        .map(|r| r.finish(result.as_ref().map_err(|_| failure.as_deref().unwrap_or_default())))
        .transpose();
    let result = result.map(|mut summary| {
        if recording_failed {
            // the recorder stopped the run: no signal, no physics
            summary.status = Status::Failed;
            summary.reason = Some(match &recorded {
                Err(e) => format!("the recording could not be written: {e}"),
                Ok(_) => "the recording could not be written".to_string(),
            });
        }
        summary
    });
    RecordedRun { result, recorded }
}
