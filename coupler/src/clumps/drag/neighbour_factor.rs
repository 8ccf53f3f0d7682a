// SPDX-License-Identifier: GPL-3.0-or-later
//! The neighbour factor of the multi-sphere W (form `neighbour`): the seed's W times
//!
//!   L(Re, n_perp, n_par) = 1 / (1 + k_n (n_perp + kappa_n n_par) / (1 + (Re / re_n)^gamma_n))
//!
//! with n_perp, n_par the sphere's neighbour sums across and along the slip
//! ([`crate::clumps::neighbours`]) and Re the sphere's own Reynolds number.
//!
//! Why this form: the seed's inputs (a_sh, a_bs, a_f, s) are those of a lone sphere for touching
//! spheres side by side, yet CFD gives such spheres 0.46-0.75 of a lone sphere's drag at Re 1
//! and ~1 at Re 100 (data/dragcfd/dataset.csv). In Stokes flow a neighbour at distance D shields
//! a sphere in proportion to d/D (Oseen's far field), twice as much in line as across; for two
//! equal spheres the method of reflections with point forces sums to 1 / (1 + (3/8) d/D
//! (1 + cos^2)) of a lone sphere's drag, the shape of L at Re -> 0 with k_n = 3/8 and kappa_n = 2. Inertia confines the disturbance to
//! the Oseen length ~ d / Re, so the shielding fades once Re exceeds ~re_n, at a rate gamma_n.
//! L = 1 exactly for a lone sphere (n_perp = n_par = 0), lies in (0, 1] for the allowed ranges
//! (k_n, kappa_n >= 0, re_n, gamma_n > 0), and is finite at Re = 0.

/// k_n, kappa_n, re_n, gamma_n of [`NeighbourCoefficients::factor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourCoefficients {
    /// Shielding per unit of neighbour sum in the Stokes limit.
    pub k: f64,
    /// Weight of neighbours in line with the flow relative to those across (Oseen: 2).
    pub kappa: f64,
    /// Sphere Reynolds number around which the shielding fades.
    pub re: f64,
    /// How fast it fades with Re.
    pub gamma: f64,
}

impl NeighbourCoefficients {
    /// The file keys, in the order of the fields.
    pub const KEYS: [&'static str; 4] = ["k_n", "kappa_n", "re_n", "gamma_n"];

    /// The ranges of the module doc, as (key, message) of the first value outside.
    pub fn out_of_range(&self) -> Option<(&'static str, String)> {
        let [k, kappa, re, gamma] = [self.k, self.kappa, self.re, self.gamma];
        for (key, v) in Self::KEYS.iter().zip([k, kappa, re, gamma]) {
            if !v.is_finite() {
                return Some((key, format!("= {v}: must be finite")));
            }
        }
        if k < 0.0 || kappa < 0.0 {
            let (key, v) = if k < 0.0 { ("k_n", k) } else { ("kappa_n", kappa) };
            return Some((key, format!("= {v}: must be >= 0 (a negative shielding can make L infinite)")));
        }
        if re <= 0.0 || gamma <= 0.0 {
            let (key, v) = if re <= 0.0 { ("re_n", re) } else { ("gamma_n", gamma) };
            return Some((key, format!("= {v}: must be > 0")));
        }
        None
    }

    pub fn values(&self) -> [f64; 4] {
        [self.k, self.kappa, self.re, self.gamma]
    }

    /// L of a sphere at its Reynolds number `re` with neighbour sums `n_perp`, `n_par`.
    #[inline]
    pub fn factor(&self, re: f64, n_perp: f64, n_par: f64) -> f64 {
        let crowding = n_perp.max(0.0) + self.kappa * n_par.max(0.0);
        if crowding == 0.0 {
            return 1.0;
        }
        let fade = 1.0 + (re.max(0.0) / self.re).powf(self.gamma);
        1.0 / (1.0 + self.k * crowding / fade)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SET: NeighbourCoefficients = NeighbourCoefficients { k: 0.375, kappa: 2.0, re: 7.0, gamma: 1.4 };

    #[test]
    fn a_lone_sphere_is_not_shielded() {
        for re in [0.0, 0.01, 1.0, 100.0, 1e4] {
            assert_eq!(SET.factor(re, 0.0, 0.0), 1.0);
        }
    }

    #[test]
    fn follows_its_formula_and_the_stokes_limit() {
        // Stokes limit, two touching spheres: the point-force reflections,
        // 1 / (1 + 3/8) across and 1 / (1 + 3/4) in line (exact: ~0.72 and 0.645).
        assert!((SET.factor(0.0, 1.0, 0.0) - 1.0 / 1.375).abs() < 1e-15);
        assert!((SET.factor(0.0, 0.0, 1.0) - 1.0 / 1.75).abs() < 1e-15);
        let (re, p, q) = (20.0_f64, 1.5, 0.7);
        let expect = 1.0 / (1.0 + 0.375 * (p + 2.0 * q) / (1.0 + (re / 7.0).powf(1.4)));
        assert!((SET.factor(re, p, q) - expect).abs() < 1e-15);
        // Fades to 1 at high Re, monotonically.
        let l: Vec<f64> = [0.1, 1.0, 10.0, 100.0, 1e4].iter().map(|&re| SET.factor(re, 2.0, 0.5)).collect();
        assert!(l.windows(2).all(|w| w[0] < w[1]) && l[4] > 0.999, "{l:?}");
    }

    #[test]
    fn ranges_are_checked() {
        assert_eq!(SET.out_of_range(), None);
        assert_eq!(NeighbourCoefficients { k: -0.1, ..SET }.out_of_range().map(|e| e.0), Some("k_n"));
        assert_eq!(NeighbourCoefficients { kappa: -1.0, ..SET }.out_of_range().map(|e| e.0), Some("kappa_n"));
        assert_eq!(NeighbourCoefficients { re: 0.0, ..SET }.out_of_range().map(|e| e.0), Some("re_n"));
        assert_eq!(NeighbourCoefficients { gamma: f64::NAN, ..SET }.out_of_range().map(|e| e.0), Some("gamma_n"));
    }
}
