// SPDX-License-Identifier: GPL-3.0-or-later
//! Whether a CFD step may write a time directory, from the run's controlDict and OpenFOAM's own
//! rule (Time::operator++, v1912): the overlapped scheme keeps such a step sequential when a
//! resume state is due, because the state's LIGGGHTS restart must be taken at the fluid's write,
//! before the next DEM interval has started. A wrong "no" only costs that state (the next write
//! saves one); anything not understood counts as "may write".

use crate::foamdict::Dict;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FluidWrites {
    /// `writeControl timeStep`: every `n` steps of OpenFOAM's time index.
    EverySteps(u64),
    /// `writeControl runTime` / `adjustableRunTime` (fixed dt): when
    /// `((t - start) + dt/2) / interval` passes a whole number, `start` being this run's
    /// start time.
    EveryTime { start: f64, interval: f64 },
    /// Not predictable (clockTime, cpuTime, unreadable): any step may write.
    Unknown,
}

impl FluidWrites {
    /// From `fluid_dir`/system/controlDict, for a run whose fluid starts at `start`.
    pub fn read(fluid_dir: &Path, start: f64) -> FluidWrites {
        let Ok(d) = Dict::read(fluid_dir.join("system/controlDict")) else {
            return FluidWrites::Unknown;
        };
        let control = d.single("writeControl").ok().and_then(|v| v.as_word().map(str::to_string));
        match (control.as_deref(), d.scalar("writeInterval")) {
            (Some("timeStep"), Ok(n)) if n >= 1.0 => FluidWrites::EverySteps(n.round() as u64),
            (Some("runTime" | "adjustableRunTime"), Ok(w)) if w > 0.0 => FluidWrites::EveryTime { start, interval: w },
            _ => FluidWrites::Unknown,
        }
    }

    /// Whether the step from `t` to `t + dt` may write; `index` is OpenFOAM's time index after
    /// it (steps since time 0 at this dt).
    pub fn may_write(&self, index: u64, t: f64, dt: f64) -> bool {
        match *self {
            FluidWrites::EverySteps(n) => index % n == 0,
            FluidWrites::EveryTime { start, interval } => {
                let at = |t: f64| ((t - start) + 0.5 * dt) / interval;
                let (a, b) = (at(t), at(t + dt));
                // Near a whole number rounding may go either way: say it may.
                b.floor() > a.floor() || (b - b.round()).abs() < 1e-6 || (a - a.round()).abs() < 1e-6
            }
            FluidWrites::Unknown => true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_are_predicted_as_openfoam_times_them() {
        let every = FluidWrites::EveryTime { start: 0.0, interval: 0.25 };
        let dt = 5e-4;
        // Steps whose end time is a multiple of 0.25 s write: 500, 1000, ...
        let writes: Vec<u64> = (0..2000u64).filter(|&k| every.may_write(k + 1, k as f64 * dt, dt)).map(|k| k + 1).collect();
        assert_eq!(writes, [500, 1000, 1500, 2000]);
        // A resumed run counts from its own start.
        let resumed = FluidWrites::EveryTime { start: 0.1, interval: 0.25 };
        assert!(resumed.may_write(0, 0.35 - dt, dt) && !resumed.may_write(0, 0.25 - dt, dt));
        let steps = FluidWrites::EverySteps(20);
        assert!(steps.may_write(40, 0.0, dt) && !steps.may_write(41, 0.0, dt));
        assert!(FluidWrites::Unknown.may_write(7, 0.0, dt));
    }

    #[test]
    fn the_control_dict_says_which() {
        let dir = std::env::temp_dir().join(format!("tandem-fluid-writes-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("system")).unwrap();
        let write = |body: &str| std::fs::write(dir.join("system/controlDict"), format!("FoamFile {{ version 2.0; format ascii; class dictionary; object controlDict; }}\n{body}\n")).unwrap();
        write("writeControl timeStep; writeInterval 20;");
        assert_eq!(FluidWrites::read(&dir, 0.0), FluidWrites::EverySteps(20));
        write("writeControl adjustableRunTime; writeInterval 0.25;");
        assert_eq!(FluidWrites::read(&dir, 1.0), FluidWrites::EveryTime { start: 1.0, interval: 0.25 });
        write("writeControl clockTime; writeInterval 60;");
        assert_eq!(FluidWrites::read(&dir, 0.0), FluidWrites::Unknown);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(FluidWrites::read(&dir, 0.0), FluidWrites::Unknown);
    }
}
