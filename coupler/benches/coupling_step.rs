// SPDX-License-Identifier: GPL-3.0-or-later
//! One coupling step's Rust work (issue 3, "Speed"): locate + void fraction + fluid velocity at
//! the spheres + Di Felice drag (model B) + implicit exchange fields, through the same public API
//! the scheduler uses (`Coupling::new` / `Coupling::compute`).
//!
//! Scene: a 0.1 m box cut into 46^3 = 97,336 hex cells (2.17 mm), spheres of d = 1 mm at
//! deterministic pseudo-random positions (fixed-seed splitmix64, no rand crate), water-like fluid.
//!
//! - `steady/<model>/<n>`: the second and later steps. Two particle sets A and B, B being A moved
//!   by up to 0.1 mm per axis (~5 % of a cell, so a few % of the spheres change cell), are passed
//!   alternately: every step starts from the previous step's cells as hints, as in a run.
//! - `sorted/<model>/<n>`: the same steady steps with the rows in cell order (what LIGGGHTS's
//!   periodic spatial sort of its atoms gives); random order above is the worst case for caches.
//! - `cold/<model>/<n>`: the first step (no hints: every sphere goes through the KD-tree). An
//!   untimed compute with no spheres in between empties the hint buffer.
//! - `cells_only/<model>`: a step with no spheres (the per-cell part: accumulate, exchange,
//!   statistics), the constant term of cost = a + b n.
//!
//! Run single-threaded and short (2-core machine):
//!   RAYON_NUM_THREADS=1 cargo bench -p tandem --bench coupling_step -- \
//!       --warm-up-time 1 --measurement-time 3 --sample-size 10
//! ns per sphere = mean time / n (the bench prints a table at the end). Samples are process CPU
//! time (see `Clock`), not wall time, unless TANDEM_BENCH_WALL=1.

mod common;

use common::*;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;
use tandem::coupling::{Coupling, Particles};

/// The clock the samples are taken with: CPU time of the whole process by default, so that the
/// numbers hold on a machine shared with other jobs (a preempted step does not count the time it
/// was off the core; rayon's worker threads, if any, are included); `TANDEM_BENCH_WALL=1` for
/// wall-clock time.
#[derive(Clone, Copy)]
struct Clock(bool);
impl Clock {
    fn from_env() -> Clock {
        Clock(std::env::var_os("TANDEM_BENCH_WALL").is_some_and(|v| v != "0"))
    }
    fn now(self) -> Duration {
        if self.0 {
            static T0: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
            return T0.get_or_init(std::time::Instant::now).elapsed();
        }
        let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
        // SAFETY: clock_gettime writes one timespec into the valid pointer it is given.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
        assert_eq!(rc, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID)");
        Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
    }
}

fn bench_steps(c: &mut Criterion) {
    let n_cells = mesh().n_cells();
    let f = fluid(n_cells);
    let empty = Particles::default();
    let clock = Clock::from_env();
    let mut report = Vec::new();
    for model in MODELS {
        let mut cp = Coupling::new(&spec(model), mesh(), [0.0, 0.0, -9.81]).expect("coupling");
        {
            let mut g = c.benchmark_group("cells_only");
            g.bench_function(model, |bch| {
                bch.iter_custom(|iters| {
                    let t0 = clock.now();
                    for _ in 0..iters {
                        black_box(cp.compute(&empty, &f).unwrap());
                    }
                    clock.now() - t0
                })
            });
            g.finish();
        }
        for n in SIZES {
            // Built lazily, so that a filtered run (`-- steady/centre/1000000`) skips the others.
            let mut sets: Option<(Particles, Particles)> = None;
            let make = |sets: &mut Option<(Particles, Particles)>| {
                if sets.is_none() {
                    *sets = Some(particle_sets(n, 0x5EED + n as u64));
                }
            };
            let mut g = c.benchmark_group(format!("steady/{model}"));
            g.throughput(Throughput::Elements(n as u64));
            let mut primed = false;
            let mut flip = false;
            let mut t_steady = (Duration::ZERO, 0u64);
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
                make(&mut sets);
                let (pa, pb) = sets.as_ref().unwrap();
                if !primed {
                    // The first step fills the hints; from here on A, B, A, ... each move every
                    // sphere a little.
                    let stats = cp.compute(pa, &f).unwrap();
                    assert_eq!(stats.outside_mesh, 0);
                    primed = true;
                }
                bch.iter_custom(|iters| {
                    let t0 = clock.now();
                    for _ in 0..iters {
                        flip = !flip;
                        black_box(cp.compute(if flip { pb } else { pa }, &f).unwrap());
                    }
                    let dt = clock.now() - t0;
                    t_steady.0 += dt;
                    t_steady.1 += iters;
                    dt
                })
            });
            g.finish();
            // Same, rows in cell order.
            let mut sorted: Option<(Particles, Particles)> = None;
            let mut g = c.benchmark_group(format!("sorted/{model}"));
            g.throughput(Throughput::Elements(n as u64));
            let mut t_sorted = (Duration::ZERO, 0u64);
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
                make(&mut sets);
                let (pa, pb) = sorted.get_or_insert_with(|| sorted_by_cell(sets.as_ref().unwrap()));
                cp.compute(pa, &f).unwrap();
                let mut flip = false;
                bch.iter_custom(|iters| {
                    let t0 = clock.now();
                    for _ in 0..iters {
                        flip = !flip;
                        black_box(cp.compute(if flip { &*pb } else { &*pa }, &f).unwrap());
                    }
                    let dt = clock.now() - t0;
                    t_sorted.0 += dt;
                    t_sorted.1 += iters;
                    dt
                })
            });
            g.finish();
            drop(sorted);
            let mut g = c.benchmark_group(format!("cold/{model}"));
            g.throughput(Throughput::Elements(n as u64));
            let mut t_cold = (Duration::ZERO, 0u64);
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bch, _| {
                make(&mut sets);
                let (pa, _) = sets.as_ref().unwrap();
                bch.iter_custom(|iters| {
                    let mut dt = Duration::ZERO;
                    for _ in 0..iters {
                        cp.compute(&empty, &f).unwrap(); // drops the hints (untimed)
                        let t0 = clock.now();
                        black_box(cp.compute(pa, &f).unwrap());
                        dt += clock.now() - t0;
                    }
                    t_cold.0 += dt;
                    t_cold.1 += iters;
                    dt
                })
            });
            g.finish();
            let per = |t: (Duration, u64)| match t.1 {
                0 => "-".to_string(), // filtered out
                k => format!("{:.1}", t.0.as_secs_f64() * 1e9 / (k as f64 * n as f64)),
            };
            if t_steady.1 + t_sorted.1 + t_cold.1 == 0 {
                continue;
            }
            report.push(format!(
                "{model:>8} {n:>8}  steady {:>7}  sorted {:>7}  cold {:>7}",
                per(t_steady),
                per(t_sorted),
                per(t_cold)
            ));
        }
    }
    let what = if clock.0 { "wall" } else { "process CPU" };
    eprintln!("\nns per sphere, {what} time (mean over all timed iterations, warm-up included):");
    for line in report {
        eprintln!("{line}");
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = bench_steps
}
criterion_main!(benches);
