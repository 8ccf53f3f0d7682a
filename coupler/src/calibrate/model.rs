// SPDX-License-Identifier: GPL-3.0-or-later
//! Which of W's 24 coefficients a fit varies, within which bounds, and how the free parameters
//! fill the coefficient set ([`ShadingCoefficients`], the format a case file reads).
//!
//!   W = (A - B a_sh^C) + Re^D (E - F a_sh^G)(H a_bs^I)
//!     + Re^J (K - L a_sh^M) s^N (O - P a_bs^Q) + Re^R (S - T a_sh^U)(V - X a_f^Y)
//!
//! - `full`: 22 free, all but A = 1 and V = X, so that a lone sphere (a_sh = a_bs = s = 0,
//!   a_f = 1) has W = 1 exactly, as the W model means (seen with all 24 free: the fit traded the
//!   3 sphere rows for the rest, W = 0.70 for a lone sphere at Re 1). Products such as
//!   (E - F a_sh^G) H are over-parametrised (H scales E and F); the fit does not care, the file
//!   stays the seed's form.
//! - `full24`: all 24 free, the seed's model as it is. Kept beside `full` because touching
//!   spheres side by side (a row across the flow) are unshaded with no overlap (a_sh = a_bs = s =
//!   0, a_f = 1: the inputs of a lone sphere), so W can only lower their drag by lowering every
//!   sphere's, the lone sphere's included: A < 1 trades the sphere for those rows.
//! - `reduced8`: 8 free: W = 1 - B a_sh^C + Re^D (E - F a_sh^C) a_bs^I + Re^D S (1 - a_f^Y)
//!   (A = H = V = X = 1, G = C and R = D shared, T = 0, the s term off). The shading terms of the
//!   seed plus the free-surface term, which alone sees spheres side by side (no shading there:
//!   a_sh = a_bs = s = 0, yet W = 1 is 40-160 % off for such rows of touching spheres). A lone
//!   sphere has W = 1 exactly, by construction rather than by fit.
//!
//! - `neighbour`: `full` times the neighbour factor L = 1 / (1 + k_n (n_perp + kappa_n n_par) /
//!   (1 + (Re / re_n)^gamma_n)) ([`crate::clumps::drag::NeighbourCoefficients`]), 26 free. The
//!   input that sees spheres side by side: n_perp, the sum over neighbours of d_j / D_ij across
//!   the flow ([`crate::clumps::neighbours`]), which is 1 for each of two touching spheres
//!   across the flow where a_sh = a_bs = s = 0. A lone sphere keeps W = 1 exactly (n = 0).
//! - `neighbour12`: `reduced8` times L, 12 free: the small variant of the same form.
//!
//! Bounds keep every set inside the ranges the coefficient file accepts (exponents of the
//! shape bases > 0, of Re >= 0) and Re^exponent moderate over Re <= 1e3: Re exponents <= 1.
//!
//! The factors of the Re terms (E, F; K, L; S, T) are fitted as their term's size at
//! [`RE_REF`]: the parameter e stands for E = e RE_REF^-D. The file holds E itself. Why: with
//! E free in a fixed box, Re^D E at Re = 300 is 300 times its value at Re = 1, so most of the
//! box is absurd at one end of the data; at a middle Re the box means "W changes by at most
//! +-3" everywhere in it.

use crate::clumps::drag::{NeighbourCoefficients, ShadingCoefficients};

/// The Reynolds number at which the Re terms' factors are parametrised (the middle, in log,
/// of the shipped data's 0.1 .. 300).
pub const RE_REF: f64 = 10.0;

/// The free letters of `full`: every letter but A and V (fixed by a lone sphere's W = 1).
const FULL: [char; 22] = ['B', 'C', 'D', 'E', 'F', 'G', 'H', 'I', 'J', 'K', 'L', 'M', 'N', 'O', 'P', 'Q', 'R', 'S', 'T', 'U', 'X', 'Y'];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduction {
    Full,
    Full24,
    Reduced8,
    Neighbour,
    Neighbour12,
}

impl Reduction {
    pub const CHOICES: &'static [(&'static str, Reduction)] = &[("full", Reduction::Full), ("full24", Reduction::Full24), ("reduced8", Reduction::Reduced8), ("neighbour", Reduction::Neighbour), ("neighbour12", Reduction::Neighbour12)];

    /// The reductions a calibration fits, in report order.
    pub const ALL: [Reduction; 5] = [Reduction::Full, Reduction::Full24, Reduction::Reduced8, Reduction::Neighbour, Reduction::Neighbour12];

    pub fn word(self) -> &'static str {
        match self {
            Reduction::Full => "full",
            Reduction::Full24 => "full24",
            Reduction::Reduced8 => "reduced8",
            Reduction::Neighbour => "neighbour",
            Reduction::Neighbour12 => "neighbour12",
        }
    }

    /// The reduction of the seed's W this one multiplies by the neighbour factor (itself for
    /// those without one).
    fn seed_part(self) -> Reduction {
        match self {
            Reduction::Neighbour => Reduction::Full,
            Reduction::Neighbour12 => Reduction::Reduced8,
            r => r,
        }
    }

    /// Whether the form has the neighbour factor: its 4 parameters follow the letters.
    pub fn has_neighbour_factor(self) -> bool {
        self.seed_part() != self
    }

    /// The free letters of the seed's W, in parameter order.
    pub fn letters(self) -> &'static [char] {
        match self.seed_part() {
            Reduction::Full => &FULL,
            Reduction::Full24 => &crate::clumps::drag::COEFFICIENT_LETTERS,
            _ => &['B', 'C', 'D', 'E', 'F', 'I', 'S', 'Y'],
        }
    }

    pub fn n_free(self) -> usize {
        self.letters().len() + if self.has_neighbour_factor() { NEIGHBOUR_BOUNDS.len() } else { 0 }
    }

    /// (lower, upper) of each free parameter.
    pub fn bounds(self) -> (Vec<f64>, Vec<f64>) {
        let extra = if self.has_neighbour_factor() { &NEIGHBOUR_BOUNDS[..] } else { &[] };
        self.letters().iter().map(|&l| bound(l)).chain(extra.iter().copied()).unzip()
    }

    /// A start inside the bounds that gives W = 1 everywhere (the unity set): where the swarm's
    /// best is compared from, and a valid set to polish from.
    pub fn neutral(self) -> Vec<f64> {
        let mut x: Vec<f64> = self
            .letters()
            .iter()
            .map(|&l| match l {
                'A' => 1.0,
                'C' | 'G' | 'I' | 'M' | 'N' | 'Q' | 'U' | 'Y' => 1.0,
                'D' | 'J' | 'R' => 0.5,
                _ => 0.0,
            })
            .collect();
        if self.has_neighbour_factor() {
            // k_n = 0: L = 1 whatever the rest.
            x.extend([0.0, 2.0, 1.0, 1.0]);
        }
        x
    }

    /// The coefficient set of parameters `x` (clamped into the bounds first).
    pub fn coefficients(self, x: &[f64], provenance: &str, source: &str) -> ShadingCoefficients {
        let seed = self.seed_part();
        let n = seed.n_free();
        let set = seed.seed_coefficients(&x[..n.min(x.len())], provenance, source);
        if !self.has_neighbour_factor() {
            return set;
        }
        let v = |k: usize| x.get(n + k).copied().unwrap_or(f64::NAN).clamp(NEIGHBOUR_BOUNDS[k].0, NEIGHBOUR_BOUNDS[k].1);
        let factor = NeighbourCoefficients { k: v(0), kappa: v(1), re: 10f64.powf(v(2)), gamma: v(3) };
        set.clone().with_neighbour(factor).unwrap_or(set)
    }

    /// The seed's W of a reduction without the neighbour factor.
    fn seed_coefficients(self, x: &[f64], provenance: &str, source: &str) -> ShadingCoefficients {
        let (lo, hi) = self.bounds();
        let v = |i: usize| x[i].clamp(lo[i], hi[i]);
        let at_ref = |exponent: f64| RE_REF.powf(-exponent);
        let pairs: Vec<(char, f64)> = match self {
            Reduction::Full | Reduction::Full24 => {
                let raw: Vec<(char, f64)> = self.letters().iter().enumerate().map(|(i, &l)| (l, v(i))).collect();
                let get = |l: char| raw.iter().find(|(k, _)| *k == l).map_or(0.0, |p| p.1);
                let (d, j, r) = (get('D'), get('J'), get('R'));
                let mut out: Vec<(char, f64)> = raw
                    .iter()
                    .map(|&(l, x)| match l {
                        'E' | 'F' => (l, x * at_ref(d)),
                        'K' | 'L' => (l, x * at_ref(j)),
                        'S' | 'T' => (l, x * at_ref(r)),
                        _ => (l, x),
                    })
                    .collect();
                if self == Reduction::Full {
                    out.push(('A', 1.0));
                    out.push(('V', get('X')));
                }
                out
            }
            _ => {
                let [b, c, d, e, f, i, s_f, y] = [0, 1, 2, 3, 4, 5, 6, 7].map(v);
                let s = at_ref(d);
                vec![('A', 1.0), ('B', b), ('C', c), ('D', d), ('E', e * s), ('F', f * s), ('G', c), ('H', 1.0), ('I', i), ('J', d), ('K', 0.0), ('L', 0.0), ('M', 1.0), ('N', 1.0), ('O', 1.0), ('P', 0.0), ('Q', 1.0), ('R', d), ('S', s_f * s), ('T', 0.0), ('U', 1.0), ('V', 1.0), ('X', 1.0), ('Y', y)]
            }
        };
        ShadingCoefficients::from_pairs(&pairs, provenance, source).unwrap_or_else(|_| ShadingCoefficients::unity())
    }
}

/// Bounds of the neighbour factor's parameters, in the order k_n, kappa_n, log10 re_n, gamma_n
/// (re_n is fitted on a log scale: where the shielding fades may lie anywhere between the data's
/// sphere Re 0.5 and 300). k_n 0..3 (Stokes' point forces: 3/8), kappa_n 0..6 (Oseen: 2),
/// gamma_n 0.2..4.
const NEIGHBOUR_BOUNDS: [(f64, f64); 4] = [(0.0, 3.0), (0.0, 6.0), (-1.0, 3.0), (0.2, 4.0)];

/// Bounds of one letter. Shape exponents from 0.05 (0 is refused: 0^0 would be 1 for a leading
/// sphere) to 6; Re exponents 0..1; factors -3..3 (W of order 1; a_sh, a_bs, a_f, s^N of order 1
/// or less, s up to ~4 for the seed shapes).
fn bound(l: char) -> (f64, f64) {
    match l {
        'C' | 'G' | 'I' | 'M' | 'N' | 'Q' | 'U' | 'Y' => (0.05, 6.0),
        'D' | 'J' | 'R' => (0.0, 1.0),
        'A' => (0.0, 2.0),
        _ => (-3.0, 3.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clumps::drag::ShadingFactor;

    #[test]
    fn neutral_sets_are_unity_and_in_range() {
        for r in Reduction::ALL {
            let set = r.coefficients(&r.neutral(), "test", "test");
            let w = ShadingFactor::new(set);
            for (re, a_sh, a_bs, a_f, s) in [(0.1, 0.0, 0.0, 1.0, 0.0), (100.0, 1.0, 0.3, 0.8, 2.0)] {
                assert!((w.eval(re, a_sh, a_bs, a_f, s) - 1.0).abs() < 1e-15, "{r:?}");
            }
            let (lo, hi) = r.bounds();
            assert!(r.neutral().iter().zip(lo.iter().zip(&hi)).all(|(x, (l, h))| l <= x && x <= h));
        }
    }

    #[test]
    fn reduced8_is_one_for_a_lone_sphere_and_follows_its_formula() {
        let x = [0.5, 2.0, 0.3, -0.2, 0.4, 1.5, 0.1, 0.7];
        let w = ShadingFactor::new(Reduction::Reduced8.coefficients(&x, "test", "test"));
        for re in [0.1, 10.0, 300.0] {
            assert_eq!(w.eval(re, 0.0, 0.0, 1.0, 0.0), 1.0);
        }
        let (re, a_sh, a_bs, a_f, s): (f64, f64, f64, f64, f64) = (20.0, 0.6, 0.4, 0.7, 1.0);
        let r = (re / RE_REF).powf(0.3);
        let expect = 1.0 - 0.5 * a_sh.powf(2.0) + r * (-0.2 - 0.4 * a_sh.powf(2.0)) * a_bs.powf(1.5) + r * 0.1 * (1.0 - a_f.powf(0.7));
        assert!((w.eval(re, a_sh, a_bs, a_f, s) - expect).abs() < 1e-14);
    }

    #[test]
    fn the_neighbour_forms_are_one_for_a_lone_sphere_and_multiply_by_their_factor() {
        for r in [Reduction::Neighbour, Reduction::Neighbour12] {
            let (lo, hi) = r.bounds();
            assert_eq!(lo.len(), r.n_free());
            // Parameters spread over the box; the last four are the factor's.
            let x: Vec<f64> = lo.iter().zip(&hi).enumerate().map(|(i, (l, h))| l + (h - l) * ((0.3 + 0.17 * i as f64) % 1.0)).collect();
            let set = r.coefficients(&x, "test", "test");
            let n = set.neighbour.expect("a neighbour form has the factor");
            let tail = &x[x.len() - 4..];
            assert_eq!(n.values(), [tail[0], tail[1], 10f64.powf(tail[2]), tail[3]]);
            let w = ShadingFactor::new(set.clone());
            assert!(w.reads_neighbours());
            for re in [0.01, 10.0, 300.0] {
                assert!((w.eval(re, 0.0, 0.0, 1.0, 0.0) * w.neighbour_factor(re, 0.0, 0.0) - 1.0).abs() < 1e-12, "{r:?} Re {re}");
            }
            // The seed part is the reduction it extends.
            let seed = if r == Reduction::Neighbour { Reduction::Full } else { Reduction::Reduced8 };
            assert_eq!(set.values, seed.coefficients(&x[..x.len() - 4], "test", "test").values);
            assert!(seed.coefficients(&x[..x.len() - 4], "test", "test").neighbour.is_none());
        }
    }

    #[test]
    fn full_is_one_for_a_lone_sphere_whatever_its_parameters() {
        let (lo, hi) = Reduction::Full.bounds();
        for t in [0.1, 0.5, 0.9] {
            let x: Vec<f64> = lo.iter().zip(&hi).enumerate().map(|(i, (l, h))| l + (h - l) * ((t + 0.13 * i as f64) % 1.0)).collect();
            let w = ShadingFactor::new(Reduction::Full.coefficients(&x, "test", "test"));
            for re in [0.1, 10.0, 300.0] {
                assert!((w.eval(re, 0.0, 0.0, 1.0, 0.0) - 1.0).abs() < 1e-12, "t {t} Re {re}");
            }
        }
    }
}
