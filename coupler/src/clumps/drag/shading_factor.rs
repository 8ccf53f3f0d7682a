// SPDX-License-Identifier: GPL-3.0-or-later
//! The seed's shading factor of one sphere in a clump (../shared/facts/physics.md):
//!
//!   W(Re, a_sh, a_bs, a_f, s) = (A - B a_sh^C) + Re^D (E - F a_sh^G)(H a_bs^I)
//!                             + Re^J (K - L a_sh^M) s^N (O - P a_bs^Q)
//!                             + Re^R (S - T a_sh^U)(V - X a_f^Y)
//!
//! a_sh: shaded fraction of the sphere's frontal area (upstream spheres of the same clump),
//! a_bs: the same with the flow reversed, a_f: free surface fraction, s: distance to the
//! leading sphere over the sphere's diameter, Re: the sphere's own Reynolds number.
//!
//! Evaluated once per sphere and coupling step, so the constant structure is resolved at build:
//! terms whose coefficients make them vanish are skipped, powers with exponent 0, 1, 2, 3 or 1/2
//! avoid powf, and other powers of one base share its logarithm (x^e = exp(e ln x): a_sh has
//! four exponents, Re three). Inputs are clamped to their ranges (fractions to [0, 1], s >= 0) so that a
//! rounding error of the geometry (a_sh = -1e-17) cannot turn into powf(negative) = NaN.

use super::coefficients::ShadingCoefficients;
use super::neighbour_factor::NeighbourCoefficients;

/// x^e for x >= 0, with the exponent's common cases resolved once.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Power {
    /// x^0 = 1, also at x = 0 (only Re exponents may be 0).
    Zero,
    One,
    Two,
    Three,
    Half,
    Real(f64),
}

impl Power {
    fn new(e: f64) -> Power {
        if e == 0.0 {
            Power::Zero
        } else if e == 1.0 {
            Power::One
        } else if e == 2.0 {
            Power::Two
        } else if e == 3.0 {
            Power::Three
        } else if e == 0.5 {
            Power::Half
        } else {
            Power::Real(e)
        }
    }

    fn is_real(self) -> bool {
        matches!(self, Power::Real(_))
    }

    /// x^e; `ln_x` = ln x is read only by a general exponent (the caller computes it once per
    /// base when some exponent of that base is general).
    #[inline]
    fn of(self, x: f64, ln_x: f64) -> f64 {
        match self {
            Power::Zero => 1.0,
            Power::One => x,
            Power::Two => x * x,
            Power::Three => x * x * x,
            Power::Half => x.sqrt(),
            // x = 0: ln x = -inf and exp(-inf) = 0, right for e > 0, which the coefficient
            // check guarantees for the shape bases (an Re exponent 0 is Power::Zero).
            Power::Real(e) => (e * ln_x).exp(),
        }
    }
}

/// ln x when `needed`, else a value no one reads.
#[inline]
fn ln_if(needed: bool, x: f64) -> f64 {
    if needed {
        x.ln()
    } else {
        f64::NAN
    }
}

/// `c0 - c1 x^p`, without the power when c1 = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Affine {
    c0: f64,
    c1: f64,
    p: Power,
}

impl Affine {
    fn new(c0: f64, c1: f64, p: f64) -> Affine {
        Affine {
            c0,
            c1,
            p: Power::new(p),
        }
    }
    fn is_zero(&self) -> bool {
        self.c0 == 0.0 && self.c1 == 0.0
    }
    fn reads_x(&self) -> bool {
        self.c1 != 0.0
    }
    /// Whether evaluating it needs ln x.
    fn needs_ln(&self) -> bool {
        self.reads_x() && self.p.is_real()
    }
    #[inline]
    fn at(&self, x: f64, ln_x: f64) -> f64 {
        if self.c1 == 0.0 {
            self.c0
        } else {
            self.c0 - self.c1 * self.p.of(x, ln_x)
        }
    }
}

/// The parts of W that do not depend on Re, for one sphere and slip direction:
/// W = t1 + Re^D g2 + Re^J g3 + Re^R g4. A caller that sees the same shading often (a table of
/// directions) may keep these instead of a_sh, a_bs, a_f, s and skip their powers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ShapeTerms {
    /// A - B a_sh^C
    pub t1: f64,
    /// (E - F a_sh^G) H a_bs^I
    pub g2: f64,
    /// (K - L a_sh^M) s^N (O - P a_bs^Q)
    pub g3: f64,
    /// (S - T a_sh^U) (V - X a_f^Y)
    pub g4: f64,
}

/// W compiled from a coefficient set.
#[derive(Debug, Clone)]
pub struct ShadingFactor {
    coefficients: ShadingCoefficients,
    /// (A - B a_sh^C)
    t1: Affine,
    /// Re^D (E - F a_sh^G) (H a_bs^I), None when it vanishes.
    t2: Option<(Power, Affine, f64, Power)>,
    /// Re^J (K - L a_sh^M) s^N (O - P a_bs^Q)
    t3: Option<(Power, Affine, Power, Affine)>,
    /// Re^R (S - T a_sh^U) (V - X a_f^Y)
    t4: Option<(Power, Affine, Affine)>,
    /// Which bases need their logarithm: Re, a_sh, a_bs, a_f, s.
    ln: [bool; 5],
    /// The neighbour factor (form `neighbour`), None for the seed's W.
    neighbour: Option<NeighbourCoefficients>,
}

impl ShadingFactor {
    pub fn new(coefficients: ShadingCoefficients) -> ShadingFactor {
        let k = |l| coefficients.get(l);
        let t1 = Affine::new(k('A'), k('B'), k('C'));
        let t2 = {
            let (sh, h) = (Affine::new(k('E'), k('F'), k('G')), k('H'));
            (!sh.is_zero() && h != 0.0).then(|| (Power::new(k('D')), sh, h, Power::new(k('I'))))
        };
        let t3 = {
            let (sh, bs) = (
                Affine::new(k('K'), k('L'), k('M')),
                Affine::new(k('O'), k('P'), k('Q')),
            );
            (!sh.is_zero() && !bs.is_zero())
                .then(|| (Power::new(k('J')), sh, Power::new(k('N')), bs))
        };
        let t4 = {
            let (sh, f) = (
                Affine::new(k('S'), k('T'), k('U')),
                Affine::new(k('V'), k('X'), k('Y')),
            );
            (!sh.is_zero() && !f.is_zero()).then(|| (Power::new(k('R')), sh, f))
        };
        let mut ln = [false; 5];
        ln[1] = t1.needs_ln();
        if let Some((pd, sh, _, pi)) = &t2 {
            ln[0] |= pd.is_real();
            ln[1] |= sh.needs_ln();
            ln[2] |= pi.is_real();
        }
        if let Some((pj, sh, pn, bs)) = &t3 {
            ln[0] |= pj.is_real();
            ln[1] |= sh.needs_ln();
            ln[4] |= pn.is_real();
            ln[2] |= bs.needs_ln();
        }
        if let Some((pr, sh, f)) = &t4 {
            ln[0] |= pr.is_real();
            ln[1] |= sh.needs_ln();
            ln[3] |= f.needs_ln();
        }
        ShadingFactor {
            neighbour: coefficients.neighbour,
            coefficients,
            t1,
            t2,
            t3,
            t4,
            ln,
        }
    }

    pub fn coefficients(&self) -> &ShadingCoefficients {
        &self.coefficients
    }

    /// Whether W reads a_sh, a_bs or s (the direction-dependent shading geometry); `unity`
    /// does not, so the coupling step need not compute it.
    pub fn reads_shading(&self) -> bool {
        self.t1.reads_x()
            || self.t2.is_some()
            || self.t3.is_some()
            || self.t4.as_ref().is_some_and(|(_, sh, _)| sh.reads_x())
    }

    /// Whether W reads the neighbour sums n_perp, n_par (form `neighbour`).
    pub fn reads_neighbours(&self) -> bool {
        self.neighbour.is_some()
    }

    /// The neighbour factor L of a sphere (1 without one: the seed's W). The full W of form
    /// `neighbour` is [`Self::eval`] times this.
    #[inline]
    pub fn neighbour_factor(&self, re: f64, n_perp: f64, n_par: f64) -> f64 {
        self.neighbour.as_ref().map_or(1.0, |n| n.factor(re, n_perp, n_par))
    }

    /// W, which may be negative for a calibration outside its range (the caller decides).
    #[inline]
    pub fn eval(&self, re: f64, a_sh: f64, a_bs: f64, a_f: f64, s: f64) -> f64 {
        self.combine(re, &self.shape_terms(a_sh, a_bs, a_f, s))
    }

    /// The Re-independent parts of W for one sphere.
    #[inline]
    pub fn shape_terms(&self, a_sh: f64, a_bs: f64, a_f: f64, s: f64) -> ShapeTerms {
        let (a_sh, a_bs, a_f, s) = (
            a_sh.clamp(0.0, 1.0),
            a_bs.clamp(0.0, 1.0),
            a_f.clamp(0.0, 1.0),
            s.max(0.0),
        );
        let l_sh = ln_if(self.ln[1], a_sh);
        let l_bs = ln_if(self.ln[2], a_bs);
        let mut t = ShapeTerms {
            t1: self.t1.at(a_sh, l_sh),
            ..ShapeTerms::default()
        };
        if let Some((_, sh, h, pi)) = &self.t2 {
            t.g2 = sh.at(a_sh, l_sh) * h * pi.of(a_bs, l_bs);
        }
        if let Some((_, sh, pn, bs)) = &self.t3 {
            let l_s = ln_if(self.ln[4], s);
            t.g3 = sh.at(a_sh, l_sh) * pn.of(s, l_s) * bs.at(a_bs, l_bs);
        }
        if let Some((_, sh, f)) = &self.t4 {
            let l_f = ln_if(self.ln[3], a_f);
            t.g4 = sh.at(a_sh, l_sh) * f.at(a_f, l_f);
        }
        t
    }

    /// W from its shape terms at the sphere's Reynolds number.
    #[inline]
    pub fn combine(&self, re: f64, t: &ShapeTerms) -> f64 {
        let l_re = ln_if(self.ln[0], re);
        let mut w = t.t1;
        if let Some((pd, ..)) = &self.t2 {
            w += pd.of(re, l_re) * t.g2;
        }
        if let Some((pj, ..)) = &self.t3 {
            w += pj.of(re, l_re) * t.g3;
        }
        if let Some((pr, ..)) = &self.t4 {
            w += pr.of(re, l_re) * t.g4;
        }
        w
    }
}
