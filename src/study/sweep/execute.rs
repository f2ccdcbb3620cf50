//! Runs of a sweep, several at once: `jobs` workers, each with a rayon pool of its own, take the
//! next run from a shared list; each ended run is handed to the caller on the calling thread.
//!
//! A run's results do not depend on its pool's size: the transforms and the pointwise pass are
//! the same bit for bit on any number of threads, so the fields, the steps, the onsets, the
//! failure and the pattern are too, and a sweep's results.csv is the same with any `jobs`. The
//! summary's energy series may differ in its last bits between thread counts: its chunks' sums
//! are added in rayon's split tree, which depends on the threads (see [`crate::engine::pass`]);
//! no column of results.csv reads it.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use rayon::{ThreadPool, ThreadPoolBuildError, ThreadPoolBuilder};

use crate::engine::Skips;
use crate::run::{run_until, Problem, RunError, Summary};

/// A `SLURM_CPUS_PER_TASK` that is not a whole number >= 1.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("SLURM_CPUS_PER_TASK='{value}': expected a whole number >= 1")]
pub struct BadCores {
    /// the variable's value
    pub value: String,
}

/// The cores a sweep shares out, from the environment `var` reads: RAYON_NUM_THREADS (a number
/// of at least 1), else SLURM_CPUS_PER_TASK (a batch job's allotment, which the machine's count
/// would oversubscribe), else the threads this process may run on.
pub fn cores(var: &dyn Fn(&str) -> Option<String>) -> Result<usize, BadCores> {
    if let Some(n) = var("RAYON_NUM_THREADS").and_then(|v| v.trim().parse::<usize>().ok()) {
        if n >= 1 {
            return Ok(n);
        }
    }
    if let Some(value) = var("SLURM_CPUS_PER_TASK") {
        return match value.trim().parse::<usize>() {
            Ok(n) if n >= 1 => Ok(n),
            _ => Err(BadCores { value }),
        };
    }
    Ok(std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// The threads of each of `jobs` runs at once on `cores`: an equal share, at least one.
pub fn threads_per_run(cores: usize, jobs: usize) -> usize {
    (cores / jobs.max(1)).max(1)
}

/// Run `runs` (indices, in the order given), `jobs` at once, each on a pool of `threads`
/// threads, every run asking `interrupted` before each step ([`run_until`]). A worker takes the
/// next run and asks `start` for its problem, with a token the caller keeps until the run is
/// dealt with (a claim on it, say); `None` skips the run. `ended` is called on this thread with
/// each run's index, result and token as it ends (a run stopped by `interrupted` ends with
/// status `interrupted`); once it breaks, or once `interrupted` says true, no further run starts
/// (a worker waits for the caller's word on each run it hands over before it takes the next).
/// Returns when every started run has ended.
pub fn execute<T: Send>(
    runs: &[usize],
    (jobs, threads): (usize, usize),
    interrupted: &(dyn Fn() -> bool + Sync),
    start: &(dyn Fn(usize) -> Option<(Problem, T)> + Sync),
    ended: &mut dyn FnMut(usize, Result<Summary, RunError>, T) -> ControlFlow<()>,
) -> Result<(), ThreadPoolBuildError> {
    let pools: Vec<ThreadPool> = (0..jobs.min(runs.len()))
        .map(|_| ThreadPoolBuilder::new().num_threads(threads).build())
        .collect::<Result<_, _>>()?;
    let next = &AtomicUsize::new(0);
    let stop = &AtomicBool::new(false);
    let (sender, results) = mpsc::channel();
    std::thread::scope(|s| {
        for pool in &pools {
            let sender = sender.clone();
            s.spawn(move || {
                // the caller's word on each run this worker hands over: go on or not
                let (reply, word) = mpsc::channel();
                while !stop.load(Ordering::SeqCst) && !interrupted() {
                    let Some(&index) = runs.get(next.fetch_add(1, Ordering::SeqCst)) else {
                        break;
                    };
                    let Some((problem, token)) = start(index) else {
                        continue;
                    };
                    // on a worker of the pool: the run's parallel work stays in it
                    let result = pool.install(|| {
                        run_until(
                            &problem,
                            Skips::default(),
                            &mut |_| ControlFlow::Continue(()),
                            interrupted,
                        )
                    });
                    if sender.send((index, result, token, reply.clone())).is_err() || !word.recv().unwrap_or(false) {
                        break;
                    }
                }
            });
        }
        drop(sender);
        for (index, result, token, reply) in results {
            let go_on = ended(index, result, token).is_continue();
            if !go_on {
                stop.store(true, Ordering::SeqCst);
            }
            // a worker gone is no failure: it has nothing left to do
            let _ = reply.send(go_on);
        }
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Status;
    use crate::scene::{Scene, DEFAULT_SCENE};

    fn problem(beta: f64) -> Problem {
        let sets = [
            "grid.n=[16,16]".to_string(),
            "time.t_end=2.0".to_string(),
            format!("film.beta={beta}"),
        ];
        Scene::parse(DEFAULT_SCENE, &sets).unwrap().problem
    }

    #[test]
    fn the_share_of_the_cores_is_at_least_one() {
        assert_eq!(threads_per_run(8, 1), 8);
        assert_eq!(threads_per_run(8, 3), 2);
        assert_eq!(threads_per_run(2, 4), 1);
        assert_eq!(threads_per_run(2, 0), 2);
    }

    #[test]
    fn the_cores_come_from_rayon_then_slurm_then_the_machine() {
        let vars = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| pairs.iter().find(|(k, _)| *k == name).map(|(_, v)| v.to_string())
        };
        assert_eq!(
            cores(&vars(&[("RAYON_NUM_THREADS", "3"), ("SLURM_CPUS_PER_TASK", "5")])),
            Ok(3)
        );
        assert_eq!(
            cores(&vars(&[("RAYON_NUM_THREADS", "0"), ("SLURM_CPUS_PER_TASK", "5")])),
            Ok(5)
        );
        let bad = cores(&vars(&[("SLURM_CPUS_PER_TASK", "two")])).unwrap_err();
        assert_eq!(
            bad.to_string(),
            "SLURM_CPUS_PER_TASK='two': expected a whole number >= 1"
        );
        assert!(cores(&vars(&[])).unwrap() >= 1);
    }

    const BETAS: [f64; 4] = [1e-4, 2e-4, 3e-4, 4e-4];

    /// The problem of run `index` (10 + k: beta BETAS[k]) with the token `index`.
    fn start(index: usize) -> Option<(Problem, usize)> {
        Some((problem(BETAS[index - 10]), index))
    }

    #[test]
    fn every_run_started_ends_once_with_its_token_and_the_summary_of_a_run_alone() {
        let mut seen = Vec::new();
        // run 13 is skipped: its start gives no problem
        let skip_13 = |index: usize| if index == 13 { None } else { start(index) };
        execute(
            &[10, 11, 12, 13],
            (2, 1),
            &|| false,
            &skip_13,
            &mut |index, result, token| {
                assert_eq!(token, index);
                seen.push((index, result.unwrap()));
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        seen.sort_by_key(|s| s.0);
        assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), [10, 11, 12]);
        let problems = BETAS.map(problem);
        for ((_, summary), p) in seen.iter().zip(&problems) {
            let alone = crate::run::run(p, &mut |_| ControlFlow::Continue(())).unwrap();
            assert_eq!(summary.status, Status::Completed);
            assert_eq!(summary.series, alone.series);
            assert_eq!(summary.steps, alone.steps);
        }
    }

    #[test]
    fn a_break_or_an_interrupt_starts_no_further_run() {
        let runs = [10, 11, 12];
        let mut ended = 0;
        execute(&runs, (1, 1), &|| false, &start, &mut |_, _, _| {
            ended += 1;
            ControlFlow::Break(())
        })
        .unwrap();
        assert_eq!(ended, 1);
        let mut ended = 0;
        execute(&runs, (1, 1), &|| true, &start, &mut |_, _, _| {
            ended += 1;
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(ended, 0);
    }
}
