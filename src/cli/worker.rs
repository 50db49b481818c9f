//! The workers' side of the MPI farm: the table from each task kind to the job that runs it.
//! Every kind a job hands to [`dropcal::farm::map`] has its line here.

use dropcal::bench::BenchTask;
use dropcal::calibrate::SimTask;
use dropcal::farm::{Work, answer};
use dropcal::stress::StressTask;
use dropcal::validate::{
    EquilibriumTask, FreeDropTask, RayleighCheckTask, RayleighTask, RetentionTask, RoundingTask,
};

/// Run one task of kind `kind` (its encoded `body`) and encode its answer.
pub fn dispatch(kind: &str, body: &[u8]) -> Result<Vec<u8>, String> {
    match kind {
        SimTask::KIND => answer::<SimTask>(body),
        StressTask::KIND => answer::<StressTask>(body),
        BenchTask::KIND => answer::<BenchTask>(body),
        EquilibriumTask::KIND => answer::<EquilibriumTask>(body),
        FreeDropTask::KIND => answer::<FreeDropTask>(body),
        RayleighTask::KIND => answer::<RayleighTask>(body),
        RayleighCheckTask::KIND => answer::<RayleighCheckTask>(body),
        RetentionTask::KIND => answer::<RetentionTask>(body),
        RoundingTask::KIND => answer::<RoundingTask>(body),
        _ => Err(format!(
            "a task of unknown kind {kind:?} (ranks built from different sources?)"
        )),
    }
}
