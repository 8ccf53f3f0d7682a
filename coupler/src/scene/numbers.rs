// SPDX-License-Identifier: GPL-3.0-or-later
//! The dimensionless numbers and time scales of a scene, as plain functions of plain numbers
//! (SI units). Each says where its form comes from.

use std::f64::consts::PI;

/// Particle Reynolds number d |slip| / nu.
pub fn particle_re(d: f64, slip: f64, nu: f64) -> f64 {
    d * slip.abs() / nu
}

/// Shear Reynolds number d^2 |curl u| / nu (Saffman 1965; Mei 1992 uses it for the lift).
pub fn shear_re(d: f64, vorticity: f64, nu: f64) -> f64 {
    d * d * vorticity.abs() / nu
}

/// Rotation Reynolds number d^2 |omega| / nu of a spinning particle.
pub fn rotation_re(d: f64, omega: f64, nu: f64) -> f64 {
    d * d * omega.abs() / nu
}

/// Saffman's shear lift over Stokes drag at the same slip: 6.46 mu a^2 u sqrt(G / nu) over
/// 3 pi mu d u = 0.171 sqrt(Re_shear) (Saffman 1965; an upper estimate: Mei's correction lowers it
/// at finite particle Reynolds numbers).
pub fn saffman_over_drag(re_shear: f64) -> f64 {
    6.46 / (4.0 * 3.0 * PI) * re_shear.max(0.0).sqrt()
}

/// Time for the fluid's viscous torque 8 pi mu r^3 omega to stop a solid sphere's spin
/// (I = m d^2 / 10): rho_p d^2 / (60 mu).
pub fn spin_relaxation_time(rho_p: f64, d: f64, mu: f64) -> f64 {
    rho_p * d * d / (60.0 * mu)
}

/// Added mass over the particle's mass: Cvm rho_f / rho_p.
pub fn added_mass_share(cvm: f64, rho_f: f64, rho_p: f64) -> f64 {
    cvm * rho_f / rho_p
}

/// The Basset history force over the Stokes drag of a sphere accelerating from rest, at one
/// response time t = rho_p d^2 / (18 mu): d / sqrt(pi nu t) = sqrt(18 rho_f / (pi rho_p))
/// (Basset's kernel 3/2 d^2 sqrt(pi rho_f mu) int (dv/ds) / sqrt(t - s) ds with v ~ a t; an
/// order-of-magnitude scale of its effect on the transient, nothing at steady state).
pub fn basset_over_drag(rho_f: f64, rho_p: f64) -> f64 {
    (18.0 * rho_f / (PI * rho_p)).sqrt()
}

/// Rayleigh time of a sphere of radius r: pi r sqrt(rho_p / G) / (0.1631 nu + 0.8766), G the
/// shear modulus E / (2 (1 + nu)), nu Poisson's ratio (Li, Xu & Thornton 2005). DEM steps are
/// kept below ~20 % of it (LIGGGHTS' `fix check/timestep/gran` reports the fraction).
pub fn rayleigh_time(r: f64, rho_p: f64, young: f64, poisson: f64) -> f64 {
    let g = young / (2.0 * (1.0 + poisson));
    PI * r * (rho_p / g).sqrt() / (0.1631 * poisson + 0.8766)
}

/// Hertz contact time of a sphere of radius r hitting its twin at relative speed v:
/// 2.87 (m_eff^2 / (r_eff Y_eff^2 v))^(1/5) with m_eff = m / 2, r_eff = r / 2,
/// Y_eff = E / (2 (1 - nu^2)) (the collision LIGGGHTS' `fix check/timestep/gran` tests; Hertz
/// theory, e.g. Johnson 1985). Faster impacts are shorter: a jet shortens the contacts.
pub fn hertz_time(r: f64, rho_p: f64, young: f64, poisson: f64, v: f64) -> f64 {
    let m = rho_p * 4.0 / 3.0 * PI * r.powi(3);
    let (m_eff, r_eff, y_eff) = (m / 2.0, r / 2.0, young / (2.0 * (1.0 - poisson * poisson)));
    2.87 * (m_eff * m_eff / (r_eff * y_eff * y_eff * v.abs().max(1e-12))).powf(0.2)
}

/// Stokes number: response time over the flow's time scale l / u.
pub fn stokes_number(tau: f64, u: f64, l: f64) -> f64 {
    tau * u.abs() / l
}

/// Courant number u dt / dx.
pub fn courant(u: f64, dt: f64, dx: f64) -> f64 {
    u.abs() * dt / dx
}

/// Fluid fraction of a cell holding one sphere of volume vp and nothing else.
pub fn lone_sphere_eps(vp: f64, v_cell: f64) -> f64 {
    1.0 - vp / v_cell
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_their_published_values() {
        assert!((particle_re(1e-4, -0.13, 1e-5) - 1.3).abs() < 1e-12);
        // glass (E = 7e10, nu = 0.25, rho 2500) r = 1 mm: pi 1e-3 sqrt(2500 / 2.8e10) / 0.9174
        let tr = rayleigh_time(1e-3, 2500.0, 7e10, 0.25);
        assert!((tr - PI * 1e-3 * (2500.0f64 / 2.8e10).sqrt() / (0.1631 * 0.25 + 0.8766)).abs() < 1e-18);
        assert!((tr - 1.0233e-6).abs() < 1e-9, "{tr}");
        // Saffman: 1.615 mu u d sqrt(Re_s) / (3 pi mu d u)
        assert!((saffman_over_drag(4.0) - 2.0 * 1.615 / (3.0 * PI)).abs() < 1e-12);
        assert!((basset_over_drag(1000.0, 3000.0) - (6.0 / PI).sqrt()).abs() < 1e-12);
        assert!((spin_relaxation_time(2500.0, 1e-3, 1e-3) - 2500.0e-6 / 60.0e-3).abs() < 1e-15);
        assert!((lone_sphere_eps(1.0, 4.0) - 0.75).abs() < 1e-15);
        assert!((courant(2.0, 1e-3, 1e-3) - 2.0).abs() < 1e-15 && (stokes_number(0.01, 2.0, 0.1) - 0.2).abs() < 1e-15);
    }
}
