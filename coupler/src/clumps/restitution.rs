// SPDX-License-Identifier: GPL-3.0-or-later
//! The restitution a clump gets in LIGGGHTS, and the coefficient to give LIGGGHTS so that it
//! gets the one wanted.
//!
//! LIGGGHTS (3.8, normal_model_hertz.h; Hooke alike) turns a coefficient of restitution e into
//! a damping ratio beta = ln e / sqrt(ln^2 e + pi^2) and damps each contact with
//! gamma_n = 2 sqrt(5/6) |beta| sqrt(S_n m_eff), S_n = 2 Y* sqrt(R* delta). For a sphere this
//! gives back e (measured 0.80005 for 0.8). The mass is the sphere's `rmass`, and in a clump every
//! sphere's rmass is the whole clump's mass M (wall contacts: m_eff = M; two clumps:
//! M_i M_j / (M_i + M_j)). Hence:
//! - a clump landing on one sphere below its centre of mass is damped like a sphere of mass M:
//!   it gets e (measured 0.7999 for 0.8 with chains of 2, 4, 8 spheres);
//! - a clump landing on n spheres at once (flat: equal overlaps, no rotation) obeys
//!   M delta'' = -n k(delta) - n gamma_n delta', one Hertz contact of stiffness n Y* whose own
//!   damping would be sqrt(n) smaller: the clump is damped as with sqrt(n) beta, and its
//!   restitution falls (0.8 -> 0.729, 0.638, 0.575, 0.526 for n = 2, 4, 6, 8, measured).
//!
//! The relation in the physics facts, zeta_eff = zeta / sqrt(n) (restitution rising with n), is
//! that of a code which damps with the sub-sphere mass M / n and lands on one sphere; it does not
//! describe LIGGGHTS. The correction below inverts the LIGGGHTS relation; it holds for the
//! landing it is made for (n spheres at once): the same clump landing on one sphere then gets the
//! corrected, higher e.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RestitutionError {
    #[error("coefficient of restitution {0} is outside (0, 1]")]
    Coefficient(f64),
    #[error("a clump lands on at least one sphere, not {0}")]
    Contacts(u32),
}

fn check(e: f64, contacts: u32) -> Result<(), RestitutionError> {
    if !(e > 0.0 && e <= 1.0) {
        return Err(RestitutionError::Coefficient(e));
    }
    if contacts == 0 {
        return Err(RestitutionError::Contacts(contacts));
    }
    Ok(())
}

/// LIGGGHTS' damping ratio for a coefficient of restitution: ln e / sqrt(ln^2 e + pi^2), in
/// (-1, 0] for e in (0, 1].
pub fn damping_ratio(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + std::f64::consts::PI.powi(2)).sqrt()
}

/// The inverse of [`damping_ratio`]: exp(pi beta / sqrt(1 - beta^2)); 0 (no rebound) from
/// critical damping on, beta <= -1.
pub fn restitution(beta: f64) -> f64 {
    if beta <= -1.0 {
        return 0.0;
    }
    (std::f64::consts::PI * beta / (1.0 - beta * beta).sqrt()).exp()
}

/// The restitution LIGGGHTS gives a clump landing on `contacts` of its spheres at once when its
/// material has coefficient `e` (module docs).
pub fn clump_restitution(e: f64, contacts: u32) -> Result<f64, RestitutionError> {
    check(e, contacts)?;
    Ok(restitution((contacts as f64).sqrt() * damping_ratio(e)))
}

/// The coefficient to give LIGGGHTS so that a clump landing on `contacts` of its spheres at once
/// rebounds with `wanted`: beta(wanted) / sqrt(contacts). Always >= `wanted`; 1 stays 1.
pub fn corrected_restitution(wanted: f64, contacts: u32) -> Result<f64, RestitutionError> {
    check(wanted, contacts)?;
    Ok(restitution(damping_ratio(wanted) / (contacts as f64).sqrt()))
}

/// How many of a template's spheres touch a plane the clump rests on, with the plane's normal
/// along `down` (the sphere's lowest points within a millionth of the smallest radius of the
/// lowest one): the contacts of a landing in that orientation without rotation.
pub fn resting_contacts(t: &super::ClumpTemplate, down: [f64; 3]) -> u32 {
    let n = (down[0] * down[0] + down[1] * down[1] + down[2] * down[2]).sqrt();
    let d = down.map(|c| c / n);
    let low: Vec<f64> = t.spheres.iter().map(|s| s.x[0] * d[0] + s.x[1] * d[1] + s.x[2] * d[2] + s.r).collect();
    let lowest = low.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tol = 1e-6 * t.spheres.iter().map(|s| s.r).fold(f64::INFINITY, f64::min);
    low.iter().filter(|l| lowest - **l <= tol).count() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resting_contacts_count_the_spheres_on_the_plane() {
        use crate::clumps::shapes::{generate, Shape};
        let chain = generate(Shape::Chain { n: 4 }, 1e-3, 1.0).unwrap(); // along z
        assert_eq!(resting_contacts(&chain, [0.0, 0.0, -1.0]), 1, "standing on its end");
        assert_eq!(resting_contacts(&chain, [1.0, 0.0, 0.0]), 4, "lying on its side");
        let hexagon = generate(Shape::Hexagon, 1e-3, 1.0).unwrap(); // ring in xy
        assert_eq!(resting_contacts(&hexagon, [0.0, 0.0, -1.0]), 6, "flat");
        assert_eq!(resting_contacts(&hexagon, [1.0, 0.0, 0.0]), 1, "on its edge, a vertex down");
    }

    /// The damping ratio is the linear spring-dashpot's: its decay over half a period,
    /// exp(-zeta pi / sqrt(1 - zeta^2)), is e (closed form of the damped oscillator).
    #[test]
    fn damping_ratio_is_the_damped_oscillators() {
        for e in [0.05, 0.1, 0.3, 0.5, 0.8, 0.95, 1.0] {
            let zeta = -damping_ratio(e);
            assert!((0.0..1.0).contains(&zeta), "e {e}: zeta {zeta}");
            let decay = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
            assert!((decay - e).abs() < 1e-14, "e {e}: {decay}");
            assert!((restitution(damping_ratio(e)) - e).abs() < 1e-14);
        }
        assert_eq!(restitution(-1.0), 0.0);
        assert_eq!(restitution(-1.5), 0.0);
    }

    /// One contact: the clump gets the material's e; n contacts: the damping ratio grows by
    /// sqrt(n), e.g. 0.8 -> exp(-2 pi 0.0708 / sqrt(1 - 4 * 0.0708^2)) for n = 4.
    #[test]
    fn clump_restitution_scales_the_damping_ratio() {
        assert!((clump_restitution(0.8, 1).unwrap() - 0.8).abs() < 1e-14);
        let b = 0.8f64.ln() / (0.8f64.ln().powi(2) + std::f64::consts::PI.powi(2)).sqrt();
        let want = (std::f64::consts::PI * 2.0 * b / (1.0 - 4.0 * b * b).sqrt()).exp();
        assert!((clump_restitution(0.8, 4).unwrap() - want).abs() < 1e-14);
        assert!((clump_restitution(0.8, 4).unwrap() - 0.6378).abs() < 1e-4);
        // The seed's spout-bed value 0.1 on 4 spheres at once: over-damped, no rebound.
        assert_eq!(clump_restitution(0.1, 4).unwrap(), 0.0);
        assert_eq!(clump_restitution(1.0, 6).unwrap(), 1.0);
    }

    /// The correction undoes the clump relation, for every e and contact count.
    #[test]
    fn correction_inverts_the_clump_relation() {
        for n in [1, 2, 3, 4, 6, 8, 12, 19] {
            for e in [0.1, 0.3, 0.5, 0.59, 0.8, 0.95, 1.0] {
                let given = corrected_restitution(e, n).unwrap();
                assert!(given >= e - 1e-15 && given <= 1.0, "n {n} e {e}: {given}");
                let got = clump_restitution(given, n).unwrap();
                assert!((got - e).abs() < 1e-12, "n {n} e {e}: gets {got}");
            }
        }
        // The physics facts' numbers (0.8 -> ~0.85, ~0.90, ~0.95 for n = 2, 4, 19) are this
        // correction, i.e. the damping ratio over sqrt(n).
        for (n, e) in [(2, 0.85), (4, 0.90), (19, 0.95)] {
            assert!((corrected_restitution(0.8, n).unwrap() - e).abs() < 0.01, "n {n}");
        }
    }

    #[test]
    fn bad_input_is_refused() {
        assert_eq!(corrected_restitution(0.0, 4), Err(RestitutionError::Coefficient(0.0)));
        assert_eq!(corrected_restitution(1.2, 4), Err(RestitutionError::Coefficient(1.2)));
        assert!(corrected_restitution(f64::NAN, 4).is_err());
        assert_eq!(clump_restitution(0.8, 0), Err(RestitutionError::Contacts(0)));
    }
}
