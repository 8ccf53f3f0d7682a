// SPDX-License-Identifier: GPL-3.0-or-later
//! A body's motion under a drag law in a fluid at rest, along its net weight:
//!
//!   inertia dv/dt = weight - drag(v),
//!
//! `weight` the driving force (gravity less buoyancy, taken positive: a body lighter than the
//! fluid rises as a heavy one falls, drag being odd in the slip), `inertia` the mass plus any
//! added mass. The terminal speed by the force balance and the transient from rest by RK4: the
//! reference of the settling checks and the continuous motion the scene compares a stepped
//! coupling with. Hand-written: a one-variable RK4 and a bisection are shorter than wiring an
//! ODE or root-finding crate to them.

/// A velocity history along the body's net weight (positive = moving the way it drives).
pub struct History {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
}

impl History {
    /// First time v reaches `level`, linearly interpolated between samples.
    pub fn time_to(&self, level: f64) -> Option<f64> {
        for i in 1..self.v.len() {
            if self.v[i - 1] < level && self.v[i] >= level {
                let s = (level - self.v[i - 1]) / (self.v[i] - self.v[i - 1]);
                return Some(self.t[i - 1] + s * (self.t[i] - self.t[i - 1]));
            }
        }
        None
    }

    /// v at time `t` (linear between samples, the last value after the end).
    pub fn at(&self, t: f64) -> f64 {
        let i = self.t.partition_point(|x| *x < t);
        if i == 0 {
            return self.v[0];
        }
        if i >= self.t.len() {
            return *self.v.last().unwrap_or(&f64::NAN);
        }
        let s = (t - self.t[i - 1]) / (self.t[i] - self.t[i - 1]);
        self.v[i - 1] + s * (self.v[i] - self.v[i - 1])
    }
}

pub struct Reference {
    /// None when the drag never balances the weight (a law without drag at eps = 1).
    pub terminal: Option<f64>,
    pub history: History,
}

/// Speed where `force(v)` (increasing) balances `weight` (> 0), by bisection; None if it never
/// does.
pub fn balance_speed(weight: f64, force: &dyn Fn(f64) -> f64) -> Option<f64> {
    let (mut lo, mut hi) = (0.0, 1e-3);
    while force(hi) < weight {
        hi *= 2.0;
        if hi > 1e6 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if force(mid) < weight {
            lo = mid
        } else {
            hi = mid
        }
    }
    Some(0.5 * (lo + hi))
}

/// The terminal speed and the RK4 history from rest: `weight` the driving force (> 0),
/// `inertia` the effective mass, `drag(v)` the drag at speed v and `k0` its slope at rest (sets
/// the step). Integrated at least to `t_end` and on until the body reaches 63 % of its terminal
/// speed (so a reference has a t63 even when the run it is compared with ends earlier).
pub fn from_rest(weight: f64, inertia: f64, k0: f64, drag: &dyn Fn(f64) -> f64, t_end: f64) -> Reference {
    let terminal = balance_speed(weight, drag);
    let accel = |v: f64| (weight - drag(v)) / inertia;
    let tau = if k0 > 0.0 { inertia / k0 } else { t_end.max(1e-3) };
    let dt = (tau / 1000.0).min(t_end.max(1e-9) / 100.0);
    let level = terminal.map(|vt| (1.0 - (-1.0f64).exp()) * vt);
    let (mut t, mut v) = (0.0, 0.0);
    let mut h = History { t: vec![0.0], v: vec![0.0] };
    let max_steps = 20_000_000usize;
    while (t < t_end || level.is_some_and(|l| v < l)) && h.t.len() < max_steps {
        let k1 = accel(v);
        let k2 = accel(v + 0.5 * dt * k1);
        let k3 = accel(v + 0.5 * dt * k2);
        let k4 = accel(v + dt * k3);
        v += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += dt;
        h.t.push(t);
        h.v.push(v);
    }
    Reference { terminal, history: h }
}
