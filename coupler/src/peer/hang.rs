// SPDX-License-Identifier: GPL-3.0-or-later
//! How long a peer may stay silent before it is declared hung. Start-up (the script's own setup,
//! the solver's initialisation, and the first step, which builds what the codes initialise
//! lazily) has its own limit; after that the limit follows the peer's own pace: ten times its
//! slowest step so far, never under five seconds (more when the run has more busy processes
//! than the machine has cores: see [`floor_for`]), unless the case fixes a limit.

use std::time::Duration;

/// The floor of the adaptive limit: scheduling noise on a loaded machine stays far below it.
pub const ADAPTIVE_FLOOR: Duration = Duration::from_secs(5);
/// The adaptive limit in units of the slowest step seen so far.
pub const ADAPTIVE_FACTOR: u32 = 10;

/// The adaptive floor for a run of `processes` processes busy at once (the ranks of the code
/// that runs, or of both codes in the concurrent scheme) on `cores` cores: ADAPTIVE_FLOOR
/// stretched by the oversubscription. An oversubscribed rank waits its turn on a core while its
/// neighbour ranks run, so its silences grow with the share it gets (a CFDEM tutorial's 4 ranks
/// per code on 2 cores: 10 s). A rank that dies is seen at once whatever the floor (its exit).
pub fn floor_for(processes: usize, cores: usize) -> Duration {
    ADAPTIVE_FLOOR.mul_f64((processes as f64 / cores.max(1) as f64).max(1.0))
}

#[derive(Debug, Clone)]
pub enum HangPolicy {
    /// The case's `coupling.timeout_s`: the same limit for every reply after start-up.
    Fixed(Duration),
    /// max(floor, ADAPTIVE_FACTOR x the slowest step seen); `startup` until a step was seen.
    Adaptive { startup: Duration, slowest: Option<Duration>, floor: Duration },
}

impl HangPolicy {
    pub fn new(fixed: Option<f64>, startup: Duration) -> HangPolicy {
        Self::with_floor(fixed, startup, ADAPTIVE_FLOOR)
    }

    /// As [`new`](Self::new), the adaptive limit never under `floor` ([`floor_for`]).
    pub fn with_floor(fixed: Option<f64>, startup: Duration, floor: Duration) -> HangPolicy {
        match fixed {
            Some(s) => HangPolicy::Fixed(Duration::from_secs_f64(s)),
            None => HangPolicy::Adaptive { startup, slowest: None, floor },
        }
    }

    /// The limit for the next reply.
    pub fn limit(&self) -> Duration {
        match self {
            HangPolicy::Fixed(d) => *d,
            HangPolicy::Adaptive { startup, slowest: None, .. } => *startup,
            HangPolicy::Adaptive { slowest: Some(s), floor, .. } => (*s * ADAPTIVE_FACTOR).max(*floor),
        }
    }

    /// Books the duration of a completed step.
    pub fn record_step(&mut self, took: Duration) {
        if let HangPolicy::Adaptive { slowest, .. } = self {
            *slowest = Some(slowest.map_or(took, |s| s.max(took)));
        }
    }

    /// Why the limit was what it was, for the hang message (empty for a fixed limit, which the
    /// user chose).
    pub fn explain(&self) -> String {
        match self {
            HangPolicy::Fixed(_) => String::new(),
            HangPolicy::Adaptive { slowest: None, .. } => {
                "\n  (no step had completed yet: the limit was coupling.startup_timeout_s)".into()
            }
            HangPolicy::Adaptive { slowest: Some(s), floor, .. } => format!(
                "\n  (limit: {ADAPTIVE_FACTOR} x its slowest step so far ({:.3} s), at least {:.1} s{}; set coupling.timeout_s for a fixed limit)",
                s.as_secs_f64(),
                floor.as_secs_f64(),
                if *floor > ADAPTIVE_FLOOR { ", stretched for more busy processes than cores" } else { "" }
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adaptive_limit_follows_the_slowest_step_with_a_floor() {
        let mut h = HangPolicy::new(None, Duration::from_secs(600));
        assert_eq!(h.limit(), Duration::from_secs(600), "start-up limit until a step completed");
        h.record_step(Duration::from_millis(20));
        assert_eq!(h.limit(), ADAPTIVE_FLOOR);
        h.record_step(Duration::from_millis(900));
        h.record_step(Duration::from_millis(100));
        assert_eq!(h.limit(), Duration::from_millis(9000), "10 x the slowest, not the last");
        let mut f = HangPolicy::new(Some(2.0), Duration::from_secs(600));
        f.record_step(Duration::from_secs(1));
        assert_eq!(f.limit(), Duration::from_secs(2));
        assert!(f.explain().is_empty());
    }

    #[test]
    fn the_floor_stretches_with_the_oversubscription_only() {
        assert_eq!(floor_for(3, 4), ADAPTIVE_FLOOR, "fewer processes than cores");
        assert_eq!(floor_for(2, 2), ADAPTIVE_FLOOR);
        assert_eq!(floor_for(3, 2), Duration::from_millis(7500));
        assert_eq!(floor_for(8, 2), Duration::from_secs(20), "4 + 4 ranks at once (concurrent) on 2 cores");
        let mut h = HangPolicy::with_floor(None, Duration::from_secs(600), floor_for(9, 2));
        h.record_step(Duration::from_millis(20));
        assert_eq!(h.limit(), Duration::from_millis(22500));
        assert!(h.explain().contains("at least 22.5 s, stretched"), "{}", h.explain());
        h.record_step(Duration::from_secs(3));
        assert_eq!(h.limit(), Duration::from_secs(30), "10 x the slowest step when that is longer");
    }
}
