// SPDX-License-Identifier: GPL-3.0-or-later
//! Stops a run whose particles move faster than the scene allows: drag cannot take a particle
//! beyond the fluid's speed plus its terminal velocity, so a particle ten times faster than that
//! (the bound of `scene::rules::speed_bound`) is a diverging coupling, reported before it
//! becomes NaN.

use super::RunError;
use crate::coupling::Particles;

pub fn check(p: &Particles, bound: f64, time: f64, name: &dyn Fn(usize) -> String) -> Result<(), RunError> {
    let fastest = p
        .v
        .iter()
        .enumerate()
        .map(|(i, v)| (i, (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()))
        .max_by(|a, b| a.1.total_cmp(&b.1));
    match fastest {
        Some((i, speed)) if speed > bound => Err(RunError::Diverging {
            what: format!(
                "{} moves at {speed:.4e} m/s at t = {time:.6e} s, above {bound:.4e} m/s (10 x the fastest the scene allows: fluid speed / eps + terminal velocity + initial speed): the coupling diverges; run `tandem scene` on the case for the stable coupling interval of each momentum scheme",
                name(i)
            ),
        }),
        _ => Ok(()),
    }
}
