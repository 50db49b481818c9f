//! The farm: independent tasks (simulations, stress runs, validation drops) run in parallel on
//! this machine's threads, or, in a build with the `mpi` feature started under `mpirun -np N`,
//! spread over N ranks with rank 0 taking its share.
//!
//! A task is a [`Work`]: serialisable in and out, so it can travel to another process, and
//! deterministic, so where it runs does not change its answer. [`map`] answers the tasks in
//! their order whatever ran them, and calls `on_each` on the calling process as each answer
//! arrives (the calibration's store writes each finished simulation there, so a job that ends
//! early keeps all that finished). The workers' side is a table from [`Work::KIND`] to
//! [`answer`], kept with the jobs that define the kinds (the command line's `worker` module).
//! [`map_kept`] keeps every answer in a folder ([`Answers`]) so that the same command resumes an
//! interrupted job without running again what finished.

pub mod answers;
#[cfg(feature = "mpi")]
pub mod mpi;

pub use answers::{Answers, map_kept, map_one_at_a_time_kept};

use rayon::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// One independent task a farm can run on any rank.
pub trait Work: Serialize + DeserializeOwned + Sync {
    /// Its answer.
    type Out: Serialize + DeserializeOwned + Send;
    /// The name a worker dispatches on (unique among the kinds).
    const KIND: &'static str;
    /// The task in words, for a message about it (which simulation panicked).
    fn label(&self) -> String;
    /// Do it.
    fn run(&self) -> Self::Out;
    /// Its expected cost relative to the other tasks of a batch: over MPI the costliest are
    /// handed out first (longest first keeps the batch's makespan short); answers keep task order.
    fn cost(&self) -> f64 {
        1.0
    }
}

/// Every task's answer, in order: over MPI ranks when the process is rank 0 of several (see
/// [`mpi`]), else in parallel on the current thread pool. `on_each(i, answer)` runs on this
/// process for every answer as it arrives.
pub fn map<W: Work>(tasks: &[W], on_each: impl Fn(usize, &W::Out) + Sync) -> Vec<W::Out> {
    #[cfg(feature = "mpi")]
    if let Some(out) = mpi::map(tasks, &on_each) {
        return out;
    }
    local(tasks, &on_each)
}

/// [`map`] on this process's threads. A task that panics is named on stderr before the panic
/// goes on (the answers that arrived before it have had their `on_each`).
pub fn local<W: Work>(tasks: &[W], on_each: &(dyn Fn(usize, &W::Out) + Sync)) -> Vec<W::Out> {
    tasks
        .par_iter()
        .enumerate()
        .map(|(i, t)| here(i, t, on_each))
        .collect()
}

/// Task `i` run on this thread, its answer passed to `on_each`; a panic is named, then goes on.
fn here<W: Work>(i: usize, t: &W, on_each: &(dyn Fn(usize, &W::Out) + Sync)) -> W::Out {
    match run_caught(t) {
        Ok(o) => {
            on_each(i, &o);
            o
        }
        Err(msg) => {
            eprintln!("error: {} panicked: {msg}", t.label());
            panic!("{} panicked: {msg}", t.label())
        }
    }
}

/// [`map`] for runs that must each have the whole process (benchmarks: their wall times
/// compare): here one task at a time; over MPI every rank takes one at a time.
pub fn map_one_at_a_time<W: Work>(
    tasks: &[W],
    on_each: impl Fn(usize, &W::Out) + Sync,
) -> Vec<W::Out> {
    #[cfg(feature = "mpi")]
    if let Some(out) = mpi::map_with(tasks, &on_each, 1) {
        return out;
    }
    tasks
        .iter()
        .enumerate()
        .map(|(i, t)| here(i, t, &on_each))
        .collect()
}

/// The wire format of tasks and answers between ranks: CBOR, self-describing like JSON but
/// carrying every f64 bit for bit, NaN included (JSON writes NaN as `null`, which does not read
/// back as a number), so an answer decodes to exactly the value its rank computed.
pub fn encode<T: Serialize>(v: &T) -> Vec<u8> {
    let mut b = Vec::new();
    ciborium::into_writer(v, &mut b).expect("serialising into memory");
    b
}

/// Read what [`encode`] wrote.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    ciborium::from_reader(bytes).map_err(|e| e.to_string())
}

/// The fault-injection hook of the farm's tests: a task whose label contains the value of this
/// environment variable panics instead of running (so the tests can show what a panicking
/// simulation does to a job and that the same command resumes it).
pub const PANIC_ON: &str = "DROPCAL_PANIC_ON";

/// Run a task, a panic turned into its message.
pub fn run_caught<W: Work>(t: &W) -> Result<W::Out, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        if let Some(v) = std::env::var_os(PANIC_ON)
            && t.label().contains(v.to_string_lossy().as_ref())
        {
            panic!("{PANIC_ON} matched");
        }
        t.run()
    }))
    .map_err(|p| {
        p.downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into())
    })
}

/// The worker's side of one task: decode `body` as a `W`, run it, encode its answer (`Err` with
/// the message when it does not decode or panics).
pub fn answer<W: Work>(body: &[u8]) -> Result<Vec<u8>, String> {
    let t: W = decode(body).map_err(|e| format!("{}: bad task: {e}", W::KIND))?;
    let out = run_caught(&t).map_err(|m| format!("{} panicked: {m}", t.label()))?;
    Ok(encode(&out))
}

/// Keep the table of which task each MPI rank is running in `path` (nothing without MPI).
pub fn journal_to(path: &std::path::Path) {
    #[cfg(feature = "mpi")]
    mpi::journal_to(path);
    #[cfg(not(feature = "mpi"))]
    let _ = path;
}

/// How many processes share the work (1 without MPI).
pub fn ranks() -> usize {
    #[cfg(feature = "mpi")]
    if let Some(n) = mpi::ranks() {
        return n;
    }
    1
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use std::sync::Mutex;

    #[derive(Serialize, Deserialize)]
    struct Square(u64);
    impl Work for Square {
        type Out = u64;
        const KIND: &'static str = "square";
        fn label(&self) -> String {
            format!("square of {}", self.0)
        }
        fn run(&self) -> u64 {
            assert!(self.0 != 1013, "unlucky");
            self.0 * self.0
        }
    }

    #[test]
    fn answers_come_in_task_order_and_each_is_seen_once() {
        let tasks: Vec<Square> = (0..50).map(Square).collect();
        let seen = Mutex::new(Vec::new());
        let out = map(&tasks, |i, o| seen.lock().unwrap().push((i, *o)));
        assert_eq!(out, (0..50).map(|i| i * i).collect::<Vec<u64>>());
        let mut seen = seen.into_inner().unwrap();
        seen.sort();
        assert_eq!(
            seen,
            (0..50).map(|i| (i as usize, i * i)).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_worker_answers_and_names_a_panicking_task() {
        let ok = answer::<Square>(&encode(&Square(7))).unwrap();
        assert_eq!(decode::<u64>(&ok).unwrap(), 49);
        let bad = answer::<Square>(&encode(&Square(1013))).unwrap_err();
        assert!(bad.contains("square of 1013 panicked: unlucky"), "{bad}");
        let garbled = answer::<Square>(&encode(&"x")).unwrap_err();
        assert!(garbled.starts_with("square: bad task"), "{garbled}");
    }

    #[test]
    fn the_wire_carries_every_f64_bit_for_bit_nan_included() {
        #[derive(Serialize, Deserialize)]
        struct Answer {
            x: f64,
            nan: f64,
            maybe: Option<f64>,
            list: Vec<(f64, Option<String>)>,
        }
        let a = Answer {
            x: 0.1 + 0.2,
            nan: f64::NAN,
            maybe: None,
            list: vec![(-0.0, Some("s".into())), (f64::MIN_POSITIVE / 3.0, None)],
        };
        let b: Answer = decode(&encode(&a)).unwrap();
        assert_eq!(b.x.to_bits(), a.x.to_bits());
        assert!(b.nan.is_nan());
        assert_eq!(b.maybe, None);
        assert_eq!(b.list[0].0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(b.list[1].0.to_bits(), a.list[1].0.to_bits());
        assert_eq!(b.list[0].1.as_deref(), Some("s"));
    }
}
