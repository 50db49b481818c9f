//! Finished tasks' answers on disk, so an interrupted job resumes: [`map_kept`] keeps each
//! answer as it arrives and answers a task found in the folder without running it again.
//!
//! An answer is keyed by everything that determines it: the task's kind, the task itself (its
//! wire encoding: configuration, mass, seed, …) and the code (its version and its sources' hash),
//! so a different build or a changed task runs afresh. Each entry is one file written atomically
//! and holds the task's encoding, which is compared on reading (a hash collision reads as
//! missing). Entries are CBOR like the wire: an answer read back is bit for bit the one computed,
//! NaN included, so a resumed job's numbers are those of an uninterrupted one.

use super::{Work, decode, encode};
use crate::fnv::fnv1a;
use crate::output::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A folder of finished tasks' answers.
#[derive(Clone, Debug)]
pub struct Answers {
    dir: PathBuf,
}

#[derive(Serialize)]
struct EntryOut<'a, O> {
    kind: &'a str,
    version: &'a str,
    source: &'a str,
    task: &'a [u8],
    answer: &'a O,
}

#[derive(Deserialize)]
struct EntryIn<O> {
    kind: String,
    version: String,
    source: String,
    task: Vec<u8>,
    answer: O,
}

impl Answers {
    /// The folder `dir` (created if missing).
    pub fn open(dir: &Path) -> Result<Self, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    /// The answers of the job whose output folder is `out`: its `answers/` (created if
    /// missing), the one place that name is chosen.
    pub fn of_output(out: &Path) -> Result<Self, String> {
        Self::open(&out.join("answers"))
    }

    fn path_of<W: Work>(&self, task_bytes: &[u8]) -> PathBuf {
        let mut text = format!(
            "dropcal {} {} {}\n",
            crate::VERSION,
            crate::SOURCE_HASH,
            W::KIND
        )
        .into_bytes();
        text.extend_from_slice(task_bytes);
        self.dir
            .join(format!("{}-{:016x}.cbor", W::KIND, fnv1a(&text)))
    }

    /// The stored answer of `task` under this build, if it finished before.
    pub fn get<W: Work>(&self, task: &W) -> Option<W::Out> {
        let bytes = encode(task);
        let file = std::fs::read(self.path_of::<W>(&bytes)).ok()?;
        let e: EntryIn<W::Out> = decode(&file).ok()?;
        (e.kind == W::KIND
            && e.version == crate::VERSION
            && e.source == crate::SOURCE_HASH
            && e.task == bytes)
            .then_some(e.answer)
    }

    /// Keep `answer` as the answer of `task`.
    pub fn put<W: Work>(&self, task: &W, answer: &W::Out) -> std::io::Result<()> {
        let bytes = encode(task);
        let e = EntryOut {
            kind: W::KIND,
            version: crate::VERSION,
            source: crate::SOURCE_HASH,
            task: &bytes,
            answer,
        };
        write_atomic(&self.path_of::<W>(&bytes), &encode(&e))
    }

    /// How many answers the folder holds (of any kind and build).
    pub fn len(&self) -> usize {
        std::fs::read_dir(&self.dir)
            .map(|d| {
                d.filter(|e| {
                    e.as_ref()
                        .is_ok_and(|e| e.file_name().to_string_lossy().ends_with(".cbor"))
                })
                .count()
            })
            .unwrap_or(0)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// [`super::map`] keeping answers in `answers`: a task answered there before is not run again
/// (its stored answer is returned and passed to `on_each` like a fresh one); every fresh answer
/// is kept as it arrives, so a job that ends early keeps all that finished. A write that fails
/// is reported on stderr and the job goes on. `None`: [`super::map`] itself.
pub fn map_kept<W: Work + Clone>(
    tasks: &[W],
    answers: Option<&Answers>,
    on_each: impl Fn(usize, &W::Out) + Sync,
) -> Vec<W::Out> {
    kept(tasks, answers, &on_each, |t, f| super::map(t, f))
}

/// [`super::map_one_at_a_time`] keeping answers in `answers` (as [`map_kept`]).
pub fn map_one_at_a_time_kept<W: Work + Clone>(
    tasks: &[W],
    answers: Option<&Answers>,
    on_each: impl Fn(usize, &W::Out) + Sync,
) -> Vec<W::Out> {
    kept(tasks, answers, &on_each, |t, f| {
        super::map_one_at_a_time(t, f)
    })
}

type OnEach<'a, O> = &'a (dyn Fn(usize, &O) + Sync);

fn kept<W: Work + Clone>(
    tasks: &[W],
    answers: Option<&Answers>,
    on_each: OnEach<'_, W::Out>,
    run: impl FnOnce(&[W], OnEach<'_, W::Out>) -> Vec<W::Out>,
) -> Vec<W::Out> {
    let Some(store) = answers else {
        return run(tasks, on_each);
    };
    let mut out: Vec<Option<W::Out>> = tasks.iter().map(|t| store.get(t)).collect();
    let todo: Vec<usize> = (0..tasks.len()).filter(|&i| out[i].is_none()).collect();
    if todo.len() < tasks.len() {
        eprintln!(
            "{} of {} {} tasks answered before (in {}); running the other {}",
            tasks.len() - todo.len(),
            tasks.len(),
            W::KIND,
            store.dir.display(),
            todo.len()
        );
    }
    for (i, o) in out.iter().enumerate() {
        if let Some(o) = o {
            on_each(i, o);
        }
    }
    let sub: Vec<W> = todo.iter().map(|&i| tasks[i].clone()).collect();
    let keep = |k: usize, o: &W::Out| {
        if let Err(e) = store.put(&sub[k], o) {
            eprintln!(
                "warning: {} not kept in {}: {e}",
                sub[k].label(),
                store.dir.display()
            );
        }
        on_each(todo[k], o);
    };
    let fresh = run(&sub, &keep);
    for (k, o) in fresh.into_iter().enumerate() {
        out[todo[k]] = Some(o);
    }
    out.into_iter()
        .map(|o| o.expect("every task answered"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    static RUNS: AtomicUsize = AtomicUsize::new(0);

    #[derive(Clone, Serialize, Deserialize)]
    struct Halve(f64);
    impl Work for Halve {
        type Out = (f64, Option<f64>);
        const KIND: &'static str = "halve";
        fn label(&self) -> String {
            format!("half of {}", self.0)
        }
        fn run(&self) -> Self::Out {
            RUNS.fetch_add(1, Ordering::SeqCst);
            assert!(self.0 != 13.0, "unlucky");
            (self.0 / 2.0, (self.0 > 2.0).then_some(f64::NAN))
        }
    }

    #[test]
    fn a_job_that_died_resumes_with_what_finished_and_the_same_bits() {
        let dir = std::env::temp_dir().join(format!("dropcal-answers-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let store = Answers::open(&dir).unwrap();
        let tasks: Vec<Halve> = [0.1 + 0.2, 1.0, 13.0, 4.0].into_iter().map(Halve).collect();
        // the first attempt dies at 13 after the others finished (one at a time, in order)
        let first = std::panic::catch_unwind(|| {
            map_one_at_a_time_kept(&tasks, Some(&store), |_, _| {});
        });
        assert!(first.is_err());
        assert_eq!(store.len(), 2, "the two before the panic are kept");
        // the rerun with the unlucky task mended runs only the two that had not finished
        let mended: Vec<Halve> = [0.1 + 0.2, 1.0, 12.0, 4.0].into_iter().map(Halve).collect();
        let before = RUNS.load(Ordering::SeqCst);
        let seen = std::sync::Mutex::new(Vec::new());
        let out = map_kept(&mended, Some(&store), |i, _| seen.lock().unwrap().push(i));
        assert_eq!(RUNS.load(Ordering::SeqCst) - before, 2);
        let mut seen = seen.into_inner().unwrap();
        seen.sort();
        assert_eq!(
            seen,
            vec![0, 1, 2, 3],
            "every answer is seen, stored or fresh"
        );
        assert_eq!(out[0].0.to_bits(), ((0.1 + 0.2) / 2.0f64).to_bits());
        assert_eq!(out[2].0, 6.0);
        assert!(out[3].1.unwrap().is_nan(), "NaN comes back as NaN");
        assert_eq!(out[1].1, None);
        // a third run runs nothing
        let before = RUNS.load(Ordering::SeqCst);
        let again = map_kept(&mended, Some(&store), |_, _| {});
        assert_eq!(RUNS.load(Ordering::SeqCst), before);
        assert_eq!(again[2].0, 6.0);
        // an entry for another task under the same file name is not taken
        let bytes = encode(&Halve(1.0));
        let path = store.path_of::<Halve>(&bytes);
        std::fs::copy(store.path_of::<Halve>(&encode(&Halve(4.0))), &path).unwrap();
        assert!(store.get(&Halve(1.0)).is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
