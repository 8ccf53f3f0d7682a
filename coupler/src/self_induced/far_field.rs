// SPDX-License-Identifier: GPL-3.0-or-later
//! The transient regularized Stokeslet: the velocity an impulse J given to a fluid at rest as a
//! Gaussian blob of variance s0^2 produces, after viscosity has spread it for a time t, at offset
//! r from where it was given. The unsteady Stokes equations keep the blob Gaussian with variance
//! s^2 = s0^2 + 2 nu t and project it onto divergence-free fields:
//!
//!   u = (J / rho) . [ g(r) I - grad grad Phi(r) ],   lap Phi = g,
//!
//! g the normalized Gaussian of variance s^2 per axis and Phi its Newtonian potential,
//! Phi'(r) = M(r) / (4 pi r^2), M(r) = erf(q) - (2/sqrt(pi)) q exp(-q^2) the blob's share inside
//! r, q = r / (sqrt(2) s). With grad grad Phi = (g - 3 Phi'/r) r^ r^ + (Phi'/r) I:
//!
//!   T(r) = (g - Phi'/r) I - (g - 3 Phi'/r) r^ r^,   u = T J / rho,
//!
//! which tends to (2/3) g(0) I at r = 0 (the local two thirds of an impulse; the other third
//! leaves as the potential dipole far field J / (4 pi rho r^3) (3 r^ r^ - I)). Derived here; the
//! same kernel underlies Evrard et al. (2024), see the module above.

use std::f64::consts::PI;

/// T (1/m^3) with u = T J / rho for an offset `r` (m) and a blob of standard deviation `s` (m).
pub fn transient_stokeslet(r: [f64; 3], s: f64) -> [[f64; 3]; 3] {
    let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    let g0 = 1.0 / (2.0 * PI * s * s).powf(1.5);
    let g = g0 * (-r2 / (2.0 * s * s)).exp();
    let rn = r2.sqrt();
    let q = rn / (std::f64::consts::SQRT_2 * s);
    // Phi'/r = M / (4 pi r^3); near r = 0 by its series (M = 4 q^3 / (3 sqrt(pi)) (1 - 3 q^2 / 5 + ...)).
    let phi_r = if q < 1e-3 {
        g0 / 3.0 * (1.0 - 0.6 * q * q)
    } else {
        let m = libm::erf(q) - 2.0 / PI.sqrt() * q * (-q * q).exp();
        m / (4.0 * PI * rn * r2)
    };
    let mut t = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let rr = if rn > 0.0 { r[a] * r[b] / r2 } else { 0.0 };
            t[a][b] = if a == b { g - phi_r } else { 0.0 } - (g - 3.0 * phi_r) * rr;
        }
    }
    t
}
