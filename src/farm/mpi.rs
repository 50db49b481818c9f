//! The farm over MPI ranks (feature `mpi`, the `mpi` crate over OpenMPI).
//!
//! Every rank starts the same command. [`start`] tells them apart: rank 0 runs the job (the
//! optimiser, the store, every output) and hands out tasks; every other rank only [`serve`]s:
//! it waits for a task, runs it with its own threads, sends the answer back, until rank 0 says
//! stop (when its [`Root`] guard drops, at the end of the command, or on an error). Rank 0
//! works too: in [`map`] its threads take tasks from the same queue as the workers, each task
//! going to whoever is free next, and the answers are put back in task order, so the result
//! does not depend on who ran what.
//!
//! A task that panics on any rank ends the job: rank 0 names the task and the rank and aborts
//! the MPI job (exit code 3); everything finished before is in the store (its `on_each` ran as
//! each answer came), so the same command resumes. A rank that dies is reported by `mpirun`,
//! which ends the others; the store is left as it was.
//!
//! Messages are CBOR ([`super::encode`]): a task is `{index, kind, body}`, an answer
//! `{index, answer}`.

use super::Work;
use mpi::Threading;
use mpi::environment::Universe;
use mpi::point_to_point::MatchedReceiveVec;
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

const TASK: i32 = 1;
const ANSWER: i32 = 2;
const STOP: i32 = 3;

/// The number of ranks, set once by [`start`] on rank 0 of several.
static RANKS: OnceLock<usize> = OnceLock::new();
/// One [`map`] at a time talks to the workers; a second one at the same moment runs locally.
static DISPATCH: Mutex<()> = Mutex::new(());
/// Where rank 0 keeps the table of which task each rank is running ([`journal_to`]).
static JOURNAL: Mutex<Option<std::path::PathBuf>> = Mutex::new(None);

/// Keep the table of which task each worker rank is running in `path` (rewritten atomically
/// at every hand-out and answer): when a rank dies, `mpirun` names the rank and this file the
/// task it was running.
pub fn journal_to(path: &std::path::Path) {
    *JOURNAL.lock().expect("journal") = Some(path.to_path_buf());
}

fn write_journal(running: &[Option<String>]) {
    let Some(path) = JOURNAL.lock().expect("journal").clone() else {
        return;
    };
    let mut text = String::new();
    for (r, t) in running.iter().enumerate().skip(1) {
        text += &format!("rank {r}: {}\n", t.as_deref().unwrap_or("idle"));
    }
    // the table is a help for a post-mortem, never a reason to stop
    let _ = crate::output::write_atomic(&path, text.as_bytes());
}

#[derive(Serialize, Deserialize)]
struct Task {
    index: usize,
    kind: String,
    body: Vec<u8>,
}

#[derive(Serialize, Deserialize)]
struct Answer {
    index: usize,
    answer: Result<Vec<u8>, String>,
}

/// What this process is in the MPI job.
pub enum Start {
    /// Not started by an MPI launcher, or the only rank: the command runs as without MPI.
    Alone(Option<Universe>),
    /// Rank 0 of several: runs the command; the guard stops the workers when it drops.
    Root(Root),
    /// Another rank: serves tasks ([`serve`]) and does nothing else.
    Worker(Worker),
}

/// Rank 0's hold on the job: on drop it tells every worker to stop, then MPI finalises.
pub struct Root {
    _universe: Universe,
    ranks: usize,
}

/// A worker rank's hold on MPI.
pub struct Worker {
    _universe: Universe,
    /// this rank
    pub rank: usize,
}

/// Whether an MPI launcher (mpirun, srun) started this process.
fn launched() -> bool {
    [
        "OMPI_COMM_WORLD_SIZE",
        "PMI_SIZE",
        "PMIX_RANK",
        "MPI_LOCALNRANKS",
    ]
    .iter()
    .any(|k| std::env::var_os(k).is_some())
}

/// Initialise MPI when launched by `mpirun`/`srun` (threads may call MPI one at a time), and
/// say what this process is.
pub fn start() -> Result<Start, String> {
    if !launched() {
        return Ok(Start::Alone(None));
    }
    let (universe, level) =
        mpi::initialize_with_threading(Threading::Multiple).ok_or("MPI was initialised before")?;
    if !matches!(level, Threading::Multiple | Threading::Serialized) {
        return Err(format!(
            "the MPI library offers threading level {level:?}; the farm needs at least Serialized"
        ));
    }
    let world = universe.world();
    let (rank, size) = (world.rank() as usize, world.size() as usize);
    Ok(if size == 1 {
        Start::Alone(Some(universe))
    } else if rank == 0 {
        let _ = RANKS.set(size);
        Start::Root(Root {
            _universe: universe,
            ranks: size,
        })
    } else {
        Start::Worker(Worker {
            _universe: universe,
            rank,
        })
    })
}

impl Drop for Root {
    fn drop(&mut self) {
        let world = SimpleCommunicator::world();
        for r in 1..self.ranks {
            world
                .process_at_rank(r as i32)
                .send_with_tag(&[0u8][..], STOP);
        }
    }
}

/// The number of ranks when this is rank 0 of several.
pub fn ranks() -> Option<usize> {
    RANKS.get().copied()
}

/// The table a worker runs tasks with: `(kind, body)` to the encoded answer.
pub type Dispatch = dyn Fn(&str, &[u8]) -> Result<Vec<u8>, String>;

/// A worker's loop: run each task rank 0 sends with `dispatch(kind, body)` (the table from
/// [`Work::KIND`] to [`super::answer`]), send back its answer, until told to stop.
pub fn serve(_w: &Worker, dispatch: &Dispatch) {
    let world = SimpleCommunicator::world();
    let root = world.process_at_rank(0);
    loop {
        let (bytes, status) = root.matched_probe().matched_receive_vec::<u8>();
        if status.tag() == STOP {
            return;
        }
        let answer = match super::decode::<Task>(&bytes) {
            Ok(t) => Answer {
                index: t.index,
                answer: dispatch(&t.kind, &t.body),
            },
            Err(e) => Answer {
                index: usize::MAX,
                answer: Err(format!("a task that does not decode: {e}")),
            },
        };
        root.send_with_tag(&super::encode(&answer)[..], ANSWER);
    }
}

/// [`super::map`] over the ranks, when this is rank 0 of several and no other map is talking
/// to the workers (else `None`: the caller runs the tasks here).
pub(super) fn map<W: Work>(
    tasks: &[W],
    on_each: &(dyn Fn(usize, &W::Out) + Sync),
) -> Option<Vec<W::Out>> {
    map_with(tasks, on_each, rayon::current_num_threads())
}

/// [`map`] with `local` of rank 0's threads taking tasks (each worker takes one at a time).
pub(super) fn map_with<W: Work>(
    tasks: &[W],
    on_each: &(dyn Fn(usize, &W::Out) + Sync),
    local: usize,
) -> Option<Vec<W::Out>> {
    let ranks = ranks()?;
    let _talking = DISPATCH.try_lock().ok()?;
    let n = tasks.len();
    // the costliest first (stable: equal costs in task order)
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| tasks[b].cost().total_cmp(&tasks[a].cost()));
    let next = AtomicUsize::new(0);
    // the first failure: no task is handed out after it, those running finish (and are stored)
    let failure: Mutex<Option<String>> = Mutex::new(None);
    let fail = |who: &str, msg: String| {
        let mut f = failure.lock().expect("failure");
        if f.is_none() {
            *f = Some(format!("on {who}: {msg}"));
        }
    };
    let take = || {
        if failure.lock().expect("failure").is_some() {
            return None;
        }
        let k = next.fetch_add(1, Ordering::SeqCst);
        (k < n).then(|| order[k])
    };
    let answers: Vec<Mutex<Option<W::Out>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let keep = |i: usize, out: W::Out| {
        on_each(i, &out);
        *answers[i].lock().expect("answer") = Some(out);
    };
    std::thread::scope(|s| {
        // the dispatcher: keeps every worker busy with the next task, collects answers
        s.spawn(|| {
            let world = SimpleCommunicator::world();
            let mut busy: Vec<Option<usize>> = vec![None; ranks];
            let journal = |busy: &[Option<usize>]| {
                let running: Vec<Option<String>> =
                    busy.iter().map(|b| b.map(|i| tasks[i].label())).collect();
                write_journal(&running);
            };
            let send = |r: usize, i: usize| {
                let t = Task {
                    index: i,
                    kind: W::KIND.into(),
                    body: super::encode(&tasks[i]),
                };
                let bytes = super::encode(&t);
                world
                    .process_at_rank(r as i32)
                    .send_with_tag(&bytes[..], TASK);
            };
            for (r, b) in busy.iter_mut().enumerate().skip(1) {
                if let Some(i) = take() {
                    send(r, i);
                    *b = Some(i);
                }
            }
            journal(&busy);
            while busy.iter().any(|b| b.is_some()) {
                let Some(probed) = world.any_process().immediate_matched_probe_with_tag(ANSWER)
                else {
                    std::thread::sleep(std::time::Duration::from_millis(1));
                    continue;
                };
                let (bytes, status) = probed.matched_receive_vec::<u8>();
                let r = status.source_rank() as usize;
                let who = format!("rank {r}");
                let i = busy[r]
                    .take()
                    .expect("a rank answers the task it was given");
                match super::decode::<Answer>(&bytes) {
                    Err(e) => fail(&who, format!("an answer that does not decode: {e}")),
                    Ok(Answer { answer: Err(m), .. }) => fail(&who, m),
                    Ok(Answer {
                        answer: Ok(body), ..
                    }) => match super::decode::<W::Out>(&body) {
                        Ok(out) => keep(i, out),
                        Err(e) => fail(
                            &who,
                            format!("{}: an answer that does not decode: {e}", tasks[i].label()),
                        ),
                    },
                }
                busy[r] = take();
                if let Some(i) = busy[r] {
                    send(r, i);
                }
                journal(&busy);
            }
        });
        // rank 0's own threads take from the same queue
        rayon::scope(|rs| {
            for _ in 0..local.max(1) {
                rs.spawn(|_| {
                    while let Some(i) = take() {
                        match super::run_caught(&tasks[i]) {
                            Ok(out) => keep(i, out),
                            Err(m) => fail("rank 0", format!("{} panicked: {m}", tasks[i].label())),
                        }
                    }
                });
            }
        });
    });
    if let Some(msg) = failure.into_inner().expect("failure") {
        let done = answers
            .iter()
            .filter(|a| a.lock().map(|a| a.is_some()).unwrap_or(false))
            .count();
        eprintln!(
            "error: {msg}\n  {done} of the {n} tasks of this batch finished (a calibration keeps \
             them in its store); the same command resumes"
        );
        SimpleCommunicator::world().abort(3)
    }
    Some(
        answers
            .into_iter()
            .map(|a| {
                a.into_inner()
                    .expect("answer")
                    .expect("every task answered")
            })
            .collect(),
    )
}
