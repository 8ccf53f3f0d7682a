// SPDX-License-Identifier: GPL-3.0-or-later
//! How one coupling step's time and memory grow with the sphere count (issue 9 item 6), on the
//! coupling_step scene (benches/common: 97,336 cells, d = 1 mm spheres at random positions, Di
//! Felice drag, implicit exchange), for each void-fraction model and n = 10^4, 10^5, 10^6:
//! - step: CPU time of a steady step (the set moved a little, as in a run), median of the timed
//!   steps after two untimed ones;
//! - input: heap bytes per sphere of the particle rows tandem reads from the channel;
//! - held: heap bytes per sphere the coupling keeps between steps (its per-sphere state), i.e.
//!   what it holds after a step with n spheres minus after a step with none, over n;
//! - peak: the largest heap above that during a step, per sphere (its scratch);
//! - RSS: the process's peak resident set at the end of the size, for reference (it includes the
//!   mesh and everything else).
//! Heap bytes come from a counting global allocator, so they do not depend on the machine's load;
//! the times do (2-core machine shared with other jobs: process CPU time, one rayon thread).
//!
//!   RAYON_NUM_THREADS=1 nice cargo bench -p tandem --bench scale
//! TANDEM_SCALE_SIZES=10000,100000 limits the sizes; TANDEM_SCALE_STEPS (default 5) the timed steps.

mod common;

use common::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use tandem::coupling::Coupling;

/// The system allocator, counting the bytes live and their peak (no library does this for a
/// bench without instrumenting the whole program, so by hand).
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let q = unsafe { System.realloc(p, l, new) };
        if !q.is_null() {
            let now = if new >= l.size() { LIVE.fetch_add(new - l.size(), Ordering::Relaxed) + (new - l.size()) } else { LIVE.fetch_sub(l.size() - new, Ordering::Relaxed) - (l.size() - new) };
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// Starts a new peak measurement from the bytes live now.
fn reset_peak() {
    PEAK.store(live(), Ordering::Relaxed);
}

fn cpu_time() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid pointer it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// Peak resident set (VmHWM) of this process, MB.
fn peak_rss_mb() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb: f64 = status.lines().find_map(|l| l.strip_prefix("VmHWM:")).and_then(|v| v.split_whitespace().next()?.parse().ok()).unwrap_or(f64::NAN);
    kb / 1024.0
}

fn main() {
    let sizes: Vec<usize> = match std::env::var("TANDEM_SCALE_SIZES") {
        Ok(v) => v.split(',').map(|s| s.trim().parse().expect("TANDEM_SCALE_SIZES: comma-separated sphere counts")).collect(),
        Err(_) => SIZES.to_vec(),
    };
    let steps: usize = std::env::var("TANDEM_SCALE_STEPS").ok().map(|v| v.parse().expect("TANDEM_SCALE_STEPS: a count")).unwrap_or(5);
    let n_cells = mesh().n_cells();
    let f = fluid(n_cells);
    let empty = tandem::coupling::Particles::default();
    println!("{n_cells} cells, {steps} timed steady steps per row, process CPU time, RAYON_NUM_THREADS={}", std::env::var("RAYON_NUM_THREADS").unwrap_or_else(|_| "unset".into()));
    println!("| void fraction | spheres | step [ms] | per sphere [ns] | input [B/sphere] | held [B/sphere] | peak scratch [B/sphere] | peak RSS [MB] |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for model in MODELS {
        for &n in &sizes {
            let mut cp = Coupling::new(&spec(model), mesh(), [0.0, 0.0, -9.81]).expect("coupling");
            cp.compute(&empty, &f).expect("empty step");
            let base = live();
            let before_sets = live();
            let (a, b) = particle_sets(n, 0x5EED + n as u64);
            let input = (live() - before_sets) as f64 / (2.0 * n as f64);
            // Two untimed steps: the first locates every sphere from scratch, the second from
            // hints, as every later step does.
            cp.compute(&a, &f).expect("step");
            cp.compute(&b, &f).expect("step");
            let held = live() as f64 - base as f64 - 2.0 * input * n as f64;
            let mut times = Vec::with_capacity(steps);
            let mut peak_scratch = 0usize;
            for k in 0..steps {
                let held_now = live();
                reset_peak();
                let t0 = cpu_time();
                let stats = cp.compute(if k % 2 == 0 { &a } else { &b }, &f).expect("step");
                times.push(cpu_time() - t0);
                peak_scratch = peak_scratch.max(PEAK.load(Ordering::Relaxed) - held_now);
                assert_eq!(stats.outside_mesh, 0);
            }
            times.sort();
            let median = times[times.len() / 2].as_secs_f64();
            println!(
                "| {model} | {n} | {:.1} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
                median * 1e3,
                median * 1e9 / n as f64,
                input,
                held / n as f64,
                peak_scratch as f64 / n as f64,
                peak_rss_mb()
            );
        }
    }
}
