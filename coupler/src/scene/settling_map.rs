// SPDX-License-Identifier: GPL-3.0-or-later
//! A sphere falling from rest in a fluid at rest, stepped exactly as the coupling steps it
//! (the nonlinear drag law, the force of each compute held over the interval or, with
//! implicit_particle, the frozen coefficient integrated every DEM step, virtual mass as the
//! slip change between computes), against its equation of motion solved finely: what the
//! coupling interval does to the terminal velocity, to the transient (t63) and whether it falls
//! into an oscillation. The fluid is taken at rest (a lone sphere in a cell much heavier than it).

use super::stability::Scheme;

pub struct Faller<'a> {
    /// Buoyant weight, N.
    pub weight: f64,
    pub mass: f64,
    /// Cvm rho_f Vp when virtual mass is listed, else 0.
    pub m_added: f64,
    /// Drag coefficient K(v) at falling speed v (F = K v), N s/m.
    pub k: &'a dyn Fn(f64) -> f64,
}

#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Mean speed over the last 20 intervals, m/s.
    pub mean_end: f64,
    /// Max - min speed over the last 20 intervals, m/s.
    pub swing: f64,
    pub min_end: f64,
    pub max_end: f64,
    /// Time to 63 % of the continuous terminal velocity, stepped and continuous, s.
    pub t63_stepped: f64,
    pub t63_continuous: f64,
    /// Terminal velocity of the continuous equation, m/s.
    pub terminal: f64,
}

/// Steps `steps` coupling intervals of `h` (DEM step `dt_dem`).
pub fn fall(f: &Faller<'_>, scheme: Scheme, h: f64, dt_dem: f64, steps: usize) -> Vec<f64> {
    let (mut v, mut slip_prev): (f64, Option<f64>) = (0.0, None);
    let mut out = vec![0.0];
    // the first compute (at rest) sets the force of the first interval
    for _ in 0..steps {
        let k = (f.k)(v);
        // slip = fluid - particle = -v along the fall
        let vm = match slip_prev {
            Some(s) => f.m_added / h * (-v - s),
            None => 0.0,
        };
        slip_prev = Some(-v);
        v = match scheme {
            Scheme::Implicit | Scheme::Explicit => v + h / f.mass * (f.weight - k * v + vm),
            Scheme::ImplicitParticle => super::stability::held_steps(v, f.mass, k, f.weight + vm, h, dt_dem),
        };
        if !v.is_finite() || v.abs() > 1e6 {
            out.push(f64::INFINITY);
            break;
        }
        out.push(v);
    }
    out
}

fn time_to(series: &[f64], dt: f64, level: f64) -> f64 {
    for i in 1..series.len() {
        if series[i - 1] < level && series[i] >= level {
            return dt * ((i - 1) as f64 + (level - series[i - 1]) / (series[i] - series[i - 1]));
        }
    }
    f64::NAN
}

/// The stepped fall against the continuous one, over `t_end` (at least 12 response times).
pub fn compare(f: &Faller<'_>, scheme: Scheme, h: f64, dt_dem: f64, t_end: f64) -> Outcome {
    let k0 = (f.k)(0.0);
    let drag = |v: f64| (f.k)(v) * v;
    let inertia = f.mass + f.m_added;
    let t_end = t_end.max(12.0 * inertia / k0);
    let reference = crate::drag::motion::from_rest(f.weight, inertia, k0, &drag, t_end);
    let terminal = reference.terminal.unwrap_or(f64::NAN);
    let level = (1.0 - (-1.0f64).exp()) * terminal;
    let steps = ((t_end / h).ceil() as usize).clamp(40, 2_000_000);
    let s = fall(f, scheme, h, dt_dem, steps);
    let tail = &s[s.len().saturating_sub(20)..];
    let (lo, hi) = tail.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    Outcome {
        mean_end: tail.iter().sum::<f64>() / tail.len() as f64,
        swing: hi - lo,
        min_end: lo,
        max_end: hi,
        t63_stepped: time_to(&s, h, level),
        t63_continuous: reference.history.time_to(level).unwrap_or(f64::NAN),
        terminal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stokes_drag_held_over_twice_the_response_time_swings_between_rest_and_twice_terminal() {
        // linear drag K: v_(k+1) = v_k + h (W - K v_k) / m; h = 2 m / K gives v_(k+1) = 2 W/K - v_k
        let k = |_: f64| 2.0;
        let f = Faller { weight: 1.0, mass: 1.0, m_added: 0.0, k: &k };
        let o = compare(&f, Scheme::Implicit, 1.0, 1e-3, 20.0);
        assert!((o.terminal - 0.5).abs() < 1e-9);
        assert!(o.min_end.abs() < 1e-12 && (o.max_end - 1.0).abs() < 1e-12, "{o:?}");
        // implicit_particle integrates the drag every DEM step: no swing, right terminal velocity
        let p = compare(&f, Scheme::ImplicitParticle, 1.0, 1e-3, 20.0);
        assert!(p.swing < 1e-9 && (p.mean_end - 0.5).abs() < 1e-6, "{p:?}");
        // h = tau / 10: the transient within a few percent, t63 early by about h/2
        let fine = compare(&f, Scheme::Implicit, 0.05, 1e-3, 20.0);
        assert!(((fine.t63_stepped - fine.t63_continuous) / fine.t63_continuous).abs() < 0.06, "{fine:?}");
    }
}
