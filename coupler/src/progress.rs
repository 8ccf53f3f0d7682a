// SPDX-License-Identifier: GPL-3.0-or-later
//! Terminal progress: simulated time, coupling steps per second and ETA. A bar on a terminal,
//! one line per 10 % otherwise (CI logs).

use crate::schedule::StepInfo;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

pub struct Progress {
    bar: Option<ProgressBar>,
    last_decile: u64,
    /// Steps already done when this process's loop started (a resumed run): they took no time
    /// here and must not count in the rate.
    done_before: Option<u64>,
}

/// Coupling steps per second of this process's loop and the seconds left, after `s`.
fn rate_and_eta(done_before: u64, s: &StepInfo) -> (f64, f64) {
    let rate = s.step.saturating_sub(done_before) as f64 / s.elapsed.as_secs_f64().max(1e-9);
    (rate, s.steps.saturating_sub(s.step) as f64 / rate.max(1e-9))
}

impl Progress {
    pub fn new(plain: bool) -> Progress {
        let bar = (!plain && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{bar:30} {msg}").unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        Progress { bar, last_decile: 0, done_before: None }
    }

    pub fn update(&mut self, s: &StepInfo) {
        // The first step reported is the loop's first.
        let done_before = *self.done_before.get_or_insert(s.step.saturating_sub(1));
        let (rate, eta) = rate_and_eta(done_before, s);
        let msg = format!("t = {:.4}/{:.4} s, {:.1} steps/s, ETA {:.0} s", s.time, s.end_time, rate, eta);
        match &self.bar {
            Some(b) => {
                b.set_length(s.steps);
                b.set_position(s.step);
                b.set_message(msg);
            }
            None => {
                let decile = s.step * 10 / s.steps.max(1);
                if decile > self.last_decile {
                    self.last_decile = decile;
                    eprintln!("tandem: {:3}% {msg}", decile * 10);
                }
            }
        }
    }

    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_resumed_run_counts_only_its_own_steps_in_the_rate() {
        // Resumed at step 5500 of 16000; 100 steps in 10 s since.
        let s = StepInfo { step: 5600, steps: 16000, time: 2.8, end_time: 8.0, elapsed: Duration::from_secs(10) };
        let (rate, eta) = rate_and_eta(5500, &s);
        assert!((rate - 10.0).abs() < 1e-12 && (eta - 1040.0).abs() < 1e-9, "{rate} steps/s, ETA {eta} s");
        let fresh = StepInfo { step: 100, steps: 200, elapsed: Duration::from_secs(10), ..s };
        assert_eq!(rate_and_eta(0, &fresh), (10.0, 10.0));
    }
}
