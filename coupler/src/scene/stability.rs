// SPDX-License-Identifier: GPL-3.0-or-later
//! Whether a coupling interval is stable: the linearized update of one particle and the fluid of
//! its cell over one coupling interval h, in the order tandem's loop runs it (DEM with the force
//! of the last compute, compute with the new particles and the current fluid, fluid step), for
//! each momentum scheme, and its spectral radius.
//!
//! State at the start of interval k: particle velocity p_k, p_(k-1), fluid velocity f_k, f_(k-1),
//! f_(k-2); the force applied in it was computed from p_k and f_(k-1):
//!   G_k = K (f_(k-1) - p_k) + VM_k,  VM_k = (m_a / h) ((f_(k-1) - p_k) - (f_(k-2) - p_(k-1)))
//! (virtual mass: the slip change between two computes, CFDEM's form). Then
//! - implicit, explicit: p_(k+1) = p_k + h G_k / m (LIGGGHTS holds the force over the interval);
//! - implicit_particle: LIGGGHTS integrates K (f_(k-1) - p) + VM_k itself every DEM step dt_dem
//!   with K and f_(k-1) frozen (`fix couple/cfd/force/implicit`);
//! - fluid, mass M per particle in the cell, with the force of the new compute
//!   G' = K (f_k - p_(k+1)) + VM_(k+1): explicit f_(k+1) = f_k - h G' / M; implicit (and
//!   implicit_particle) f_(k+1) = (f_k + a p_(k+1)) / (1 + a) - h VM_(k+1) / M, a = h K / M.
//!
//! Common motion p = f = const is an exact fixed point (eigenvalue 1: momentum is conserved);
//! stability is the spectral radius of the other modes below 1. K is the slope dF/dslip of the
//! drag at the operating point, so this is the small-disturbance stability about it.

use nalgebra::SMatrix;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scheme {
    Implicit,
    Explicit,
    ImplicitParticle,
}

impl Scheme {
    pub const ALL: [Scheme; 3] = [Scheme::Implicit, Scheme::Explicit, Scheme::ImplicitParticle];
    pub fn word(self) -> &'static str {
        match self {
            Scheme::Implicit => "implicit",
            Scheme::Explicit => "explicit",
            Scheme::ImplicitParticle => "implicit_particle",
        }
    }
}

/// One particle and the fluid of its cell, linearized.
#[derive(Debug, Clone, Copy)]
pub struct Pair {
    /// Particle mass, kg.
    pub m: f64,
    /// Added mass Cvm rho_f Vp when virtualMassForce is listed, else 0, kg.
    pub m_added: f64,
    /// dF/dslip of the drag, N s/m.
    pub k: f64,
    /// Fluid mass of the cell per particle in it, rho_f eps V_cell / n, kg (inf: a fluid the
    /// particle cannot move).
    pub m_fluid: f64,
}

type M5 = SMatrix<f64, 5, 5>;

/// n = h / dt_dem forward-Euler DEM steps of q' = (b - k q) / m with k and b frozen, in closed
/// form (the same numbers as the loop, without its cost at long intervals):
/// q_n = q* + (q - q*) (1 - dt k / m)^n, q* = b / k.
pub fn held_steps(q: f64, m: f64, k: f64, b: f64, h: f64, dt_dem: f64) -> f64 {
    let n = (h / dt_dem).round().max(1.0);
    if k == 0.0 {
        return q + n * dt_dem * b / m;
    }
    let q_star = b / k;
    q_star + (q - q_star) * (1.0 - dt_dem * k / m).powf(n)
}

fn step(pair: &Pair, scheme: Scheme, h: f64, dt_dem: f64, x: [f64; 5]) -> [f64; 5] {
    let [p, p1, f, f1, f2] = x;
    let Pair { m, m_added: ma, k, m_fluid } = *pair;
    let vm = ma / h * ((f1 - p) - (f2 - p1));
    let p_new = match scheme {
        Scheme::Implicit | Scheme::Explicit => p + h / m * (k * (f1 - p) + vm),
        Scheme::ImplicitParticle => held_steps(p, m, k, k * f1 + vm, h, dt_dem),
    };
    let vm_new = ma / h * ((f - p_new) - (f1 - p));
    let f_new = if m_fluid.is_infinite() {
        f
    } else {
        match scheme {
            Scheme::Explicit => f - h / m_fluid * (k * (f - p_new) + vm_new),
            Scheme::Implicit | Scheme::ImplicitParticle => {
                let a = h * k / m_fluid;
                (f + a * p_new) / (1.0 + a) - h * vm_new / m_fluid
            }
        }
    };
    [p_new, p, f_new, f, f1]
}

/// The spectral radius of the update without its momentum mode.
pub fn spectral_radius(pair: &Pair, scheme: Scheme, h: f64, dt_dem: f64) -> f64 {
    let mut a = M5::zeros();
    for j in 0..5 {
        let mut e = [0.0; 5];
        e[j] = 1.0;
        let col = step(pair, scheme, h, dt_dem, e);
        for i in 0..5 {
            a[(i, j)] = col[i];
        }
    }
    let mut ev: Vec<nalgebra::Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    // the common motion p = f (eigenvalue 1 exactly)
    if let Some(i) = (0..ev.len()).min_by(|&i, &j| (ev[i] - 1.0).norm().total_cmp(&(ev[j] - 1.0).norm())) {
        ev.remove(i);
    }
    ev.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

/// The largest coupling interval below which the scheme is stable (scanned from 1e-3 to 1e3
/// response times m / K, then bisected to 0.1 %); `None` when it is stable over all of it.
pub fn largest_stable_interval(pair: &Pair, scheme: Scheme, dt_dem: f64) -> Option<f64> {
    let tau = pair.m / pair.k;
    let stable = |h: f64| spectral_radius(pair, scheme, h, dt_dem.min(h)) < 1.0 - 1e-9;
    let mut prev = 1e-3 * tau;
    if !stable(prev) {
        return Some(prev);
    }
    for i in 1..=120 {
        let h = 1e-3 * tau * 10f64.powf(6.0 * i as f64 / 120.0);
        if !stable(h) {
            let (mut lo, mut hi) = (prev, h);
            while hi / lo > 1.001 {
                let mid = (lo * hi).sqrt();
                if stable(mid) {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            return Some(lo);
        }
        prev = h;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lone(k: f64) -> Pair {
        Pair { m: 1.0, m_added: 0.0, k, m_fluid: f64::INFINITY }
    }

    #[test]
    fn held_steps_are_the_dem_loop_in_closed_form() {
        let (m, k, b, h, dt) = (2.0, 3.0, 1.5, 0.37, 0.01);
        let mut q = 0.2;
        for _ in 0..37 {
            q += dt / m * (b - k * q);
        }
        assert!((held_steps(0.2, m, k, b, h, dt) - q).abs() < 1e-12);
        assert!((held_steps(0.2, m, 0.0, b, h, dt) - (0.2 + 37.0 * dt * b / m)).abs() < 1e-12);
    }

    #[test]
    fn a_lone_particle_with_the_force_held_is_stable_below_two_response_times() {
        // p_(k+1) = (1 - h K / m) p_k: |1 - h / tau| < 1 <=> h < 2 tau (forward Euler)
        let p = lone(2.0);
        assert!((spectral_radius(&p, Scheme::Implicit, 0.25, 1e-3) - 0.5).abs() < 1e-12);
        assert!((spectral_radius(&p, Scheme::Explicit, 1.5, 1e-3) - 2.0).abs() < 1e-12);
        let h = largest_stable_interval(&p, Scheme::Implicit, 1e-4).unwrap();
        assert!((h / 1.0 - 1.0).abs() < 2e-3, "{h}");
        // implicit_particle: DEM steps of 1e-3 tau, never unstable in h
        assert!(largest_stable_interval(&p, Scheme::ImplicitParticle, 1e-4).is_none());
        assert!(spectral_radius(&p, Scheme::ImplicitParticle, 3.0, 1e-3) < 1e-2);
        // ... until its DEM step passes 2 tau itself
        assert!(spectral_radius(&p, Scheme::ImplicitParticle, 3.0, 1.5) > 1.0);
    }

    #[test]
    fn explicit_virtual_mass_is_unstable_when_the_added_mass_exceeds_the_particle_mass() {
        // fluid at rest, r = m_a / m: p_(k+1) = (1 - hK/m - r) p_k + r p_(k-1), whose roots are
        // those of l^2 - (1 - hK/m - r) l - r = 0; the larger |l| is the spectral radius
        let root = |r: f64, a: f64| {
            let b = 1.0 - a - r;
            let s = (b * b + 4.0 * r).sqrt();
            ((b + s) / 2.0).abs().max(((b - s) / 2.0).abs())
        };
        let light = Pair { m: 1.0, m_added: 1.5, k: 1.0, m_fluid: f64::INFINITY };
        let heavy = Pair { m_added: 0.5, ..light };
        let (rl, rh) = (spectral_radius(&light, Scheme::Implicit, 0.1, 1e-4), spectral_radius(&heavy, Scheme::Implicit, 0.1, 1e-4));
        assert!((rl - root(1.5, 0.1)).abs() < 1e-9 && rl > 1.0, "{rl}");
        assert!((rh - root(0.5, 0.1)).abs() < 1e-9 && rh < 1.0, "{rh}");
    }

    #[test]
    fn the_fluid_of_a_full_cell_limits_explicit_coupling_but_not_implicit() {
        // explicit: the slip w = f - p decays by 1 - h K (1/m + 1/M) per step (p uses the older
        // fluid value, so the exact limit is a little below 2 / (K (1/m + 1/M)))
        let p = Pair { m: 1.0, m_added: 0.0, k: 1.0, m_fluid: 1.0 };
        let h_ex = largest_stable_interval(&p, Scheme::Explicit, 1e-4).unwrap();
        assert!(h_ex < 1.0 && h_ex > 0.3, "{h_ex}");
        let h_im = largest_stable_interval(&p, Scheme::Implicit, 1e-4).unwrap();
        assert!(h_im > h_ex, "{h_im} vs {h_ex}");
        // a lone particle in a big cell: explicit and implicit alike, 2 tau
        let big = Pair { m_fluid: 1e9, ..p };
        let h = largest_stable_interval(&big, Scheme::Explicit, 1e-4).unwrap();
        assert!((h / 2.0 - 1.0).abs() < 2e-3, "{h}");
    }
}
