// SPDX-License-Identifier: GPL-3.0-or-later
//! The 24 coefficients A..Y (no W) of the seed's shading factor W ([`super::ShadingFactor`]),
//! from a file or built in.
//!
//! File format (TOML; unknown keys are errors):
//!
//! ```toml
//! provenance = "fit of ... against ..., by ..., date"   # required, non-empty
//! A = 1.0
//! B = 0.6
//! # ... every letter A..Y except W, numbers
//! # optional, all four or none: the neighbour factor of form `neighbour`
//! k_n = 0.4
//! kappa_n = 2.0
//! re_n = 7.0
//! gamma_n = 1.4
//! # optional: the Reynolds numbers (on the clump's d_v) of the data the set was fitted on
//! re_range = [0.1, 300.0]
//! ```
//!
//! With the four `*_n` keys W is the seed's W times the neighbour factor L
//! ([`super::NeighbourCoefficients`]), which sees spheres side by side; without them, the seed's W.
//! Their ranges: k_n, kappa_n >= 0, re_n, gamma_n > 0, finite (L then lies in (0, 1]).
//!
//! Allowed ranges, checked at load so that W is finite for every input the shading geometry
//! produces: the exponents of a_sh, a_bs, a_f and s (C, G, I, M, N, Q, U, Y) must be > 0 (those
//! bases are 0 for a lone or leading sphere, and 0^C must be 0, not 1 or infinity); the
//! exponents of Re (D, J, R) must be >= 0 (Re = 0 at rest: K must stay finite there, the
//! Stokes limit); all values finite.
//!
//! Built-in sets: `unity` (W = 1, the seed's "single particle drag" baseline) and `placeholder`
//! (an interim set until the calibration issue fits real ones; see [`ShadingCoefficients::placeholder`]).

use std::path::{Path, PathBuf};

use super::neighbour_factor::NeighbourCoefficients;
use super::ClumpDragError;

/// The letters in the order of the published W (W itself is the factor, not a coefficient).
pub const LETTERS: [char; 24] = [
    'A', 'B', 'C', 'D', 'E', 'F', 'G', 'H', 'I', 'J', 'K', 'L', 'M', 'N', 'O', 'P', 'Q', 'R', 'S',
    'T', 'U', 'V', 'X', 'Y',
];
/// Exponents of a_sh, a_bs, a_f or s: must be > 0.
const SHAPE_EXPONENTS: [char; 8] = ['C', 'G', 'I', 'M', 'N', 'Q', 'U', 'Y'];
/// Exponents of Re: must be >= 0.
const RE_EXPONENTS: [char; 3] = ['D', 'J', 'R'];

#[derive(Debug, Clone, PartialEq)]
pub struct ShadingCoefficients {
    /// A..Y in the order of [`LETTERS`].
    pub values: [f64; 24],
    /// The neighbour factor (form `neighbour`), None for the seed's W.
    pub neighbour: Option<NeighbourCoefficients>,
    /// Where the numbers come from (the file's `provenance`, or the built-in set's label).
    pub provenance: String,
    /// The Reynolds numbers (on the clump's volume-equivalent diameter) of the data the set was
    /// fitted on (`re_range`, written by `tandem calibrate`); beyond them W extrapolates. None
    /// when the file does not say (and for the built-in sets, which were not fitted).
    pub re_range: Option<(f64, f64)>,
    /// `unity`, `placeholder`, or the file's path.
    pub source: String,
}

fn index(letter: char) -> Option<usize> {
    LETTERS.iter().position(|&l| l == letter)
}

impl ShadingCoefficients {
    /// The coefficient named by `letter` (one of [`LETTERS`]); NaN for any other letter.
    pub fn get(&self, letter: char) -> f64 {
        index(letter).map_or(f64::NAN, |i| self.values[i])
    }

    /// Builds a set from (letter, value) pairs; letters not given are 0, exponents of a_sh,
    /// a_bs, a_f, s not given are 1 (0 is refused for them). Checked like a file.
    pub fn from_pairs(
        pairs: &[(char, f64)],
        provenance: &str,
        source: &str,
    ) -> Result<Self, ClumpDragError> {
        let mut values = [0.0; 24];
        for l in SHAPE_EXPONENTS {
            values[index(l).unwrap_or_default()] = 1.0;
        }
        let path = PathBuf::from(source);
        for &(l, v) in pairs {
            let i = index(l).ok_or_else(|| ClumpDragError::Coefficient {
                path: path.clone(),
                letter: l,
                msg: "is not one of A..Y without W".into(),
            })?;
            values[i] = v;
        }
        let set = ShadingCoefficients {
            values,
            neighbour: None,
            provenance: provenance.into(),
            re_range: None,
            source: source.into(),
        };
        set.check(&path)?;
        Ok(set)
    }

    /// W = 1 for every sphere: each sphere sees the sphere curve as if alone.
    pub fn unity() -> Self {
        ShadingCoefficients::from_pairs(
            &[('A', 1.0)],
            "built-in: W = 1 (the seed's single-particle-drag baseline)",
            "unity",
        )
        .expect("the built-in unity set is in range")
    }

    /// Interim set, NOT a calibration: W = 1 - 0.6 a_sh - 0.1 a_bs (A = 1, B = 0.6, C = 1,
    /// E = -0.1, H = 1, I = 1, D = 0; the Re-dependent terms off). A lone sphere gets W = 1.
    /// Why these numbers: two touching equal spheres in line get 0.9 (leading, a_bs = 1) and
    /// 0.4 (trailing, a_sh = 1), together 1.3 isolated-sphere drags, the Stokes-flow value
    /// 2 x 0.645 of Stimson & Jeffery (1926), shared unevenly as wake shielding does at finite
    /// Re (trailing sphere well below the leading one). Side by side (no shading) each keeps
    /// W = 1, an overestimate (Stokes: ~0.72 each). Until the calibration issue fits A..Y.
    pub fn placeholder() -> Self {
        ShadingCoefficients::from_pairs(
            &[('A', 1.0), ('B', 0.6), ('E', -0.1), ('H', 1.0)],
            "built-in placeholder, not a calibration: W = 1 - 0.6 a_sh - 0.1 a_bs \
             (two touching spheres in line: 0.9 + 0.4 = 1.3, Stokes 2 x 0.645)",
            "placeholder",
        )
        .expect("the built-in placeholder set is in range")
    }

    /// Reads a coefficient file (format in the module doc).
    pub fn from_file(path: &Path) -> Result<Self, ClumpDragError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| ClumpDragError::CoefficientRead {
                law: "MultiSphereDrag",
                path: path.to_path_buf(),
                source,
            })?;
        Self::from_toml(&text, path)
    }

    /// Parses the text of a coefficient file; `path` names it in errors.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, ClumpDragError> {
        let file_err = |msg: String| ClumpDragError::CoefficientFile {
            path: path.to_path_buf(),
            msg,
        };
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| file_err(e.to_string().trim().to_string()))?;
        let mut values = [f64::NAN; 24];
        let mut seen = [false; 24];
        let mut provenance = None;
        let mut neighbour = [None; 4];
        let mut re_range = None;
        for (key, value) in &table {
            if key == "re_range" {
                let pair = value.as_array().map(|a| a.iter().map(|v| v.as_float().or_else(|| v.as_integer().map(|n| n as f64))).collect::<Option<Vec<f64>>>());
                match pair {
                    Some(Some(v)) if v.len() == 2 && v[0].is_finite() && v[1].is_finite() && v[0] >= 0.0 && v[0] <= v[1] => re_range = Some((v[0], v[1])),
                    _ => return Err(file_err(format!("'re_range' must be two numbers [low, high] with 0 <= low <= high (the Reynolds numbers the set was fitted on), got {value}"))),
                }
                continue;
            }
            if key == "provenance" {
                match value.as_str() {
                    Some(t) if !t.trim().is_empty() => provenance = Some(t.to_string()),
                    _ => return Err(file_err(
                        "'provenance' must be a non-empty text saying where the numbers come from"
                            .into(),
                    )),
                }
                continue;
            }
            if let Some(k) = NeighbourCoefficients::KEYS.iter().position(|n| n == key) {
                neighbour[k] = Some(match value {
                    toml::Value::Float(x) => *x,
                    toml::Value::Integer(n) => *n as f64,
                    other => return Err(file_err(format!("'{key}' must be a number, got {other}"))),
                });
                continue;
            }
            let letter = match key.chars().collect::<Vec<_>>()[..] {
                [l] => index(l).map(|i| (l, i)),
                _ => None,
            };
            let Some((l, i)) = letter else {
                return Err(file_err(format!(
                    "unknown key '{key}'; expected 'provenance', the coefficients A..Y without W \
                     and optionally the neighbour factor's k_n, kappa_n, re_n, gamma_n and 're_range'"
                )));
            };
            values[i] = match value {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(n) => *n as f64,
                other => {
                    return Err(ClumpDragError::Coefficient {
                        path: path.to_path_buf(),
                        letter: l,
                        msg: format!("must be a number, got {other}"),
                    })
                }
            };
            seen[i] = true;
        }
        if let Some(i) = seen.iter().position(|s| !s) {
            return Err(ClumpDragError::Coefficient {
                path: path.to_path_buf(),
                letter: LETTERS[i],
                msg: "is missing (a coefficient file gives all 24 letters A..Y without W)".into(),
            });
        }
        let provenance = provenance.ok_or_else(|| {
            file_err("'provenance' is missing: say where the numbers come from".into())
        })?;
        let neighbour = match neighbour {
            [Some(k), Some(kappa), Some(re), Some(gamma)] => Some(NeighbourCoefficients { k, kappa, re, gamma }),
            [None, None, None, None] => None,
            given => {
                let missing: Vec<&str> = NeighbourCoefficients::KEYS.iter().zip(given).filter(|(_, v)| v.is_none()).map(|(k, _)| *k).collect();
                return Err(file_err(format!(
                    "the neighbour factor needs all of k_n, kappa_n, re_n, gamma_n or none; missing {}",
                    missing.join(", ")
                )));
            }
        };
        let set = ShadingCoefficients {
            values,
            neighbour,
            provenance,
            re_range,
            source: path.display().to_string(),
        };
        set.check(path)?;
        Ok(set)
    }

    /// The same set with the neighbour factor `n`, checked.
    pub fn with_neighbour(mut self, n: NeighbourCoefficients) -> Result<Self, ClumpDragError> {
        self.neighbour = Some(n);
        self.check(&PathBuf::from(&self.source))?;
        Ok(self)
    }

    /// The ranges of the module doc.
    fn check(&self, path: &Path) -> Result<(), ClumpDragError> {
        if let Some((key, msg)) = self.neighbour.as_ref().and_then(|n| n.out_of_range()) {
            return Err(ClumpDragError::CoefficientFile { path: path.to_path_buf(), msg: format!("'{key}' {msg}") });
        }
        let bad = |letter: char, msg: String| ClumpDragError::Coefficient {
            path: path.to_path_buf(),
            letter,
            msg,
        };
        for (l, v) in LETTERS.iter().zip(self.values) {
            if !v.is_finite() {
                return Err(bad(*l, format!("= {v}: must be finite")));
            }
        }
        // Finite from here on, so plain comparisons are exact.
        for l in SHAPE_EXPONENTS {
            let v = self.get(l);
            if v <= 0.0 {
                return Err(bad(
                    l,
                    format!(
                        "= {v}: an exponent of a_sh, a_bs, a_f or s must be > 0 \
                         (those are 0 for a lone or leading sphere, where 0^{l} must be 0)"
                    ),
                ));
            }
        }
        for l in RE_EXPONENTS {
            let v = self.get(l);
            if v < 0.0 {
                return Err(bad(
                    l,
                    format!(
                        "= {v}: an exponent of Re must be >= 0 \
                         (Re = 0 at rest, where the drag must stay finite)"
                    ),
                ));
            }
        }
        Ok(())
    }
}
