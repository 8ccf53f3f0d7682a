// SPDX-License-Identifier: GPL-3.0-or-later
//! Per-stage wall-clock counters, filled by the loop as it runs (run.json's split comes from
//! these, not from ad-hoc timing).

use std::time::{Duration, Instant};

#[derive(Debug, Default, Clone, Copy)]
pub struct StageTimers {
    pub cfd: Duration,
    pub dem: Duration,
    pub coupling: Duration,
    pub exchange: Duration,
    pub setup: Duration,
    pub checkpoints: Duration,
    /// The coupling time by pipeline stage, as the coupling step last reported it.
    pub coupling_stages: crate::coupling::StageTimes,
}

/// Times a closure into one counter.
pub fn timed<T>(counter: &mut Duration, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    *counter += t.elapsed();
    r
}

/// Moves the part of a peer's step it spent copying (it reports the cumulative seconds) from
/// that peer's solver time to exchange.
pub fn rebook_peer_copy(solver: &mut Duration, exchange: &mut Duration, last: &mut f64, now_cumulative: f64) {
    let delta = (now_cumulative - *last).max(0.0);
    *last = now_cumulative;
    let d = Duration::from_secs_f64(delta).min(*solver);
    *solver -= d;
    *exchange += d;
}
