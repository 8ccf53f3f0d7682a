// SPDX-License-Identifier: GPL-3.0-or-later
//! The threads of tandem's own coupling step (`coupling.threads`).
//!
//! While the step runs the codes wait for it, so their cores are free except for the ranks that
//! poll in MPI (see [`CouplerThreads::resolve`]). The step's stages split their spheres between
//! rayon's threads and each sphere's arithmetic is the serial one: any count gives the same bits.

use crate::case::CouplerThreads;
use std::sync::atomic::{AtomicBool, Ordering};

pub struct CouplerPool {
    /// None: the step runs on the caller's pool (it already has the count).
    pool: Option<rayon::ThreadPool>,
    threads: usize,
}

impl CouplerPool {
    /// The pool for `wanted` threads with the codes' `ranks` on `cores` cores, and what was
    /// decided, for run.json. "auto" takes an explicit RAYON_NUM_THREADS as the user's count
    /// (the CLI then runs on rayon's global pool of that size).
    pub fn new(wanted: CouplerThreads, ranks: &[usize], cores: usize) -> (CouplerPool, String) {
        let from_env = std::env::var_os("RAYON_NUM_THREADS").is_some() && wanted == CouplerThreads::Auto;
        let (threads, said) = match (wanted, from_env) {
            (CouplerThreads::Count(n), _) => (n, format!("set: {n}")),
            (CouplerThreads::Auto, true) => {
                let n = rayon::current_num_threads();
                (n, format!("\"auto\": {n} (RAYON_NUM_THREADS)"))
            }
            (CouplerThreads::Auto, false) => {
                let n = wanted.resolve(ranks, cores);
                (n, format!("\"auto\": {n} ({cores} cores, {} of the codes' ranks polling in MPI during the step)", CouplerThreads::polling(ranks)))
            }
        };
        let note = format!("coupling.threads {said}");
        if threads == 1 && rayon::current_num_threads() == 1 {
            return (CouplerPool { pool: None, threads }, note);
        }
        match rayon::ThreadPoolBuilder::new().num_threads(threads).thread_name(|i| format!("tandem-coupling-{i}")).build() {
            Ok(pool) => (CouplerPool { pool: Some(pool), threads }, note),
            Err(e) => {
                let have = rayon::current_num_threads();
                (CouplerPool { pool: None, threads: have }, format!("{note}, but no such pool could be built ({e}): {have}"))
            }
        }
    }

    /// Runs `f` (a coupling step) on the pool's threads. The other threads keep looking for
    /// work until `f` returns instead of going to sleep in its serial parts: between two
    /// coupling steps they sleep through the DEM's interval, and a parallel stage that has to
    /// wake one first (tens of us on this VM) gave it ~30 % of the step's work on 2 threads.
    pub fn run<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        let Some(pool) = &self.pool else { return f() };
        pool.install(|| {
            let done = AtomicBool::new(false);
            let me = rayon::current_thread_index();
            rayon::scope(|s| {
                for _ in 1..self.threads {
                    s.spawn(|_| keep_stealing(&done, me));
                }
                // Set however `f` ends: a step that panics must not leave the others spinning
                // and the scope waiting for them.
                let _stop = SetOnDrop(&done);
                f()
            })
        })
    }

    pub fn threads(&self) -> usize {
        self.threads
    }
}

struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// Runs the pool's pending jobs until `done`. On the thread running the step itself (`step`)
/// it returns at once: that thread waiting inside the step may pick it up, and must not spin
/// under the frame it waits for.
fn keep_stealing(done: &AtomicBool, step: Option<usize>) {
    if rayon::current_thread_index() == step {
        return;
    }
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() != Some(rayon::Yield::Executed) {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_that_panics_ends_instead_of_hanging() {
        let (pool, _) = CouplerPool::new(CouplerThreads::Count(2), &[1, 1], 2);
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pool.run(|| panic!("a bug in a stage"))));
        assert!(caught.is_err(), "the panic reaches the caller");
        assert_eq!(pool.run(|| rayon::join(|| 1, || 2)), (1, 2), "the pool still runs steps");
    }
}
