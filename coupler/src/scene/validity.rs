// SPDX-License-Identifier: GPL-3.0-or-later
//! Where each drag law was fitted or derived: the particle Reynolds numbers and fluid fractions
//! its authors' data covered. Outside them the law extrapolates. Ranges as the papers state them
//! (approximately where a paper gives a figure rather than a number), by case-file word.

/// The range a law is meant for.
#[derive(Debug, Clone, PartialEq)]
pub struct Validity {
    pub re: (f64, f64),
    /// Fluid fraction eps (lower, upper); single-particle laws know no hindrance: dilute only.
    pub eps: (f64, f64),
    pub source: String,
}

/// Dilute: a single-particle law in a suspension misses the hindrance of its neighbours; below
/// eps ~ 0.9 (solid fraction 10 %) it is off by more than ~30 % (Richardson-Zaki eps^-3.7).
pub const DILUTE: (f64, f64) = (0.9, 1.0);

/// A law fitted by `tandem calibrate` on fixed single particles: the Re range its coefficient
/// file states, dilute like every single-particle law.
pub fn fitted(re: (f64, f64), source: String) -> Validity {
    Validity { re, eps: DILUTE, source }
}

pub fn of(word: &str) -> Option<Validity> {
    let v = |re: (f64, f64), eps: (f64, f64), source: &str| Some(Validity { re, eps, source: source.to_string() });
    match word {
        "SchillerNaumannDrag" => v((0.0, 1000.0), DILUTE, "Schiller & Naumann (1933): Re < ~1000 (Newton regime beyond)"),
        "MorrisonDrag" => v((0.0, 1e6), DILUTE, "Morrison (2013): Re < 1e6"),
        "CliftDrag" => v((0.0, 1e6), DILUTE, "Clift, Grace & Weber (1978) standard curve: Re < 1e6"),
        "HaiderLevenspielDrag" => v((0.0, 2.6e5), DILUTE, "Haider & Levenspiel (1989): Re < 2.6e5"),
        "GanserDrag" => v((0.0, 1e5), DILUTE, "Ganser (1993): Re K1 K2 < 1e5"),
        "DiFeliceDrag" => v((1e-2, 1e4), (0.4, 1.0), "Di Felice (1994): data 0.01 < Re < 1e4, 0.4 < eps < 1"),
        "RongDrag" => v((10.0, 1000.0), (0.4, 0.9), "Rong, Dong & Yu (2013): 10 <= Re <= 1000, 0.4 <= eps <= 0.9"),
        "GidaspowDrag" | "GidaspowBlendedDrag" => v((0.0, 1000.0), (0.35, 1.0), "Gidaspow (1994): Ergun (packed beds, eps ~0.35-0.8) + Wen-Yu (eps > 0.8), Re < ~1000"),
        "ErgunDrag" => v((0.0, 1000.0), (0.35, 0.8), "Ergun (1952): packed beds, eps ~0.35-0.8"),
        "WenYuDrag" => v((0.0, 1000.0), (0.8, 1.0), "Wen & Yu (1966): eps > 0.8 in Gidaspow's use, Re < ~1000"),
        "KochHillDrag" => v((0.0, 100.0), (0.4, 1.0), "Hill, Koch & Ladd (2001) lattice-Boltzmann data: Re < ~100, solid fraction < 0.6"),
        "BeetstraDrag" => v((0.0, 1000.0), (0.4, 1.0), "Beetstra, van der Hoef & Kuipers (2007): Re <= 1000, solid fraction <= 0.6"),
        "HoelzerSommerfeldDrag" => v((0.0, 1e5), DILUTE, "Hoelzer & Sommerfeld (2008): subcritical Re (< ~1e5), single particle"),
        "GanserClumpDrag" => v((0.0, 1e5), DILUTE, "Ganser (1993): Re K1 K2 < 1e5, single particle"),
        "HaiderLevenspielClumpDrag" => v((0.0, 2.6e5), DILUTE, "Haider & Levenspiel (1989): Re < 2.6e5, single particle"),
        _ => None,
    }
}
