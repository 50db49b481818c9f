//! The workers' side of the MPI farm: the table from each task kind to the job that runs it.
//! Every kind a job hands to [`dropcal::farm::map`] has its line here.

use dropcal::farm::{Work, answer};

/// Run one task of kind `kind` (its JSON `body`) and answer it in JSON.
pub fn dispatch(kind: &str, body: &[u8]) -> Result<Vec<u8>, String> {
    use dropcal::calibrate::SimTask;
    match kind {
        SimTask::KIND => answer::<SimTask>(body),
        _ => Err(format!(
            "a task of unknown kind {kind:?} (ranks built from different sources?)"
        )),
    }
}
