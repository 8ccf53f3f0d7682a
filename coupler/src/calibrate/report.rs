// SPDX-License-Identifier: GPL-3.0-or-later
//! What a calibration reports: per shape and orientation the error of each law against the CFD
//! data, the Stokes dynamic shape factors of sphere chains (published values the fit never
//! sees), W of a lone sphere, the range of W beyond the data's Re, and the coefficient file a
//! case reads.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use nalgebra::{Unit, Vector3};

use super::fit::relative_errors;
use super::sample::Sample;
use crate::clumps::drag::{ClumpDrag, NeighbourCoefficients, ShadingCoefficients, ShadingFactor, COEFFICIENT_LETTERS};
use crate::dragcfd::ShapeSpec;

/// A coefficient file in the format [`ShadingCoefficients::from_toml`] reads.
pub fn coefficient_file(set: &ShadingCoefficients, provenance: &str) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "# W coefficients of MultiSphereDrag (coupler/src/clumps/drag/shading_factor.rs).");
    let _ = writeln!(t, "provenance = {}", toml::Value::String(provenance.to_string()));
    for l in COEFFICIENT_LETTERS {
        let _ = writeln!(t, "{l} = {:?}", set.get(l));
    }
    if let Some((lo, hi)) = set.re_range {
        let _ = writeln!(t, "# the clump Reynolds numbers (on d_v) of the data fitted: W extrapolates beyond");
        let _ = writeln!(t, "re_range = [{lo:?}, {hi:?}]");
    }
    if let Some(n) = &set.neighbour {
        let _ = writeln!(t, "# neighbour factor (form `neighbour`, coupler/src/clumps/drag/neighbour_factor.rs)");
        for (k, v) in NeighbourCoefficients::KEYS.iter().zip(n.values()) {
            let _ = writeln!(t, "{k} = {v:?}");
        }
    }
    t
}

/// RMS and largest |relative error| of a law over some samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    pub rms: f64,
    pub max: f64,
    pub n: usize,
}

impl ErrorStats {
    pub fn of(e: &[f64]) -> ErrorStats {
        let n = e.len();
        let rms = (e.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64).sqrt();
        ErrorStats { rms, max: e.iter().fold(0.0, |m, v| m.max(v.abs())), n }
    }
}

/// Errors of several laws, per (shape, orientation) group and over all samples.
#[derive(Debug, Clone)]
pub struct ErrorTable {
    pub laws: Vec<String>,
    /// (shape, orientation) -> per law
    pub groups: BTreeMap<(String, String), Vec<ErrorStats>>,
    pub total: Vec<ErrorStats>,
}

impl ErrorTable {
    pub fn new(samples: &[Sample], laws: &[(String, &ClumpDrag)]) -> ErrorTable {
        let errors: Vec<Vec<f64>> = laws.iter().map(|(_, l)| relative_errors(l, samples)).collect();
        let mut keys: Vec<(String, String)> = samples.iter().map(|s| (s.shape.clone(), s.orientation.clone())).collect();
        keys.sort();
        keys.dedup();
        let groups = keys
            .into_iter()
            .map(|k| {
                let idx: Vec<usize> = (0..samples.len()).filter(|&i| samples[i].shape == k.0 && samples[i].orientation == k.1).collect();
                let stats = errors.iter().map(|e| ErrorStats::of(&idx.iter().map(|&i| e[i]).collect::<Vec<_>>())).collect();
                (k, stats)
            })
            .collect();
        ErrorTable { laws: laws.iter().map(|(n, _)| n.clone()).collect(), groups, total: errors.iter().map(|e| ErrorStats::of(e)).collect() }
    }

    /// Markdown: one row per group, RMS (max) in % per law.
    pub fn markdown(&self) -> String {
        let mut t = format!("| shape | orientation | n | {} |\n|---|---|---|{}\n", self.laws.join(" | "), "---|".repeat(self.laws.len()));
        let cell = |s: &ErrorStats| format!("{:.1} ({:.1})", 100.0 * s.rms, 100.0 * s.max);
        for ((shape, o), stats) in &self.groups {
            let _ = writeln!(t, "| {shape} | {o} | {} | {} |", stats[0].n, stats.iter().map(cell).collect::<Vec<_>>().join(" | "));
        }
        let _ = writeln!(t, "| **all** | | {} | {} |", self.total[0].n, self.total.iter().map(cell).collect::<Vec<_>>().join(" | "));
        t
    }
}

/// Published Stokes dynamic shape factors (random orientation) of chains of 2..7 touching
/// spheres, on the volume-equivalent sphere (../shared/facts/physics.md).
pub const CHAIN_SHAPE_FACTORS: [(usize, f64); 6] = [(2, 1.12), (3, 1.27), (4, 1.32), (5, 1.45), (6, 1.57), (7, 1.73)];

/// A law's Stokes dynamic shape factor of a chain of `n` touching spheres, randomly oriented:
/// kappa = F / (3 pi mu d_v U) along the axis and across it at Re = `re`, combined as the
/// orientation average of the mobility, 3 / kappa = 1 / kappa_axial + 2 / kappa_broadside
/// (Stokes drag is linear in the velocity: a randomly tumbling particle's mean settling speed
/// is the mean of the principal mobilities).
pub fn chain_shape_factor(law: &ClumpDrag, n: usize, re: f64) -> Result<f64, String> {
    let shape = ShapeSpec::parse(&format!("chain{n}"), std::path::Path::new(".")).map_err(|e| e.to_string())?;
    let mut buf = Vec::new();
    let mut kappa = |dir: Vector3<f64>| {
        let s = Sample::new(&shape, "", &Unit::new_normalize(dir), re, 1.0, Vec::new());
        // Cd = 24/Re kappa in the Stokes limit on d_v.
        s.cd_of(law, &mut buf) * re / 24.0
    };
    let (axial, broad) = (kappa(Vector3::z()), kappa(Vector3::x()));
    Ok(3.0 / (1.0 / axial + 2.0 / broad))
}

/// Clump Reynolds numbers (on d_v) at which [`w_range`] probes the fitted sets.
pub const PROBE_RE: [f64; 7] = [0.01, 0.1, 1.0, 10.0, 100.0, 300.0, 1000.0];

/// One Re of [`PROBE_RE`] and, per coefficient set, (smallest, largest) W.
pub type WRange = (f64, Vec<(f64, f64)>);

/// Per Re of [`PROBE_RE`], per coefficient set: the smallest and largest per-sphere W (times
/// the neighbour factor) over the shapes and flow directions of `samples`, each sphere at its
/// own Re. Where a set goes negative the law clamps W to 0: a calibration's range of validity.
pub fn w_range(samples: &[Sample], sets: &[ShadingCoefficients], base: &std::path::Path) -> Result<Vec<WRange>, super::CalibrateError> {
    let mut seen: Vec<(String, String)> = Vec::new();
    let mut views = Vec::new();
    for s in samples {
        let key = (s.shape.clone(), s.orientation.clone());
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        let shape = ShapeSpec::parse(&s.shape, base).map_err(|e| super::CalibrateError::Input(e.to_string()))?;
        views.push((shape, s.orientation.clone(), Unit::new_normalize(Vector3::from(s.clump.ur))));
    }
    let factors: Vec<ShadingFactor> = sets.iter().cloned().map(ShadingFactor::new).collect();
    Ok(PROBE_RE
        .iter()
        .map(|&re| {
            let mut ranges = vec![(f64::INFINITY, f64::NEG_INFINITY); factors.len()];
            for (shape, o, dir) in &views {
                let s = Sample::new(shape, o, dir, re, 1.0, Vec::new());
                for (i, sp) in s.spheres.iter().enumerate() {
                    let re_s = s.re_sphere(i);
                    for (w, r) in factors.iter().zip(ranges.iter_mut()) {
                        let v = w.eval(re_s, sp.a_sh, sp.a_bs, sp.a_f, sp.s) * w.neighbour_factor(re_s, sp.n_perp, sp.n_par);
                        *r = (r.0.min(v), r.1.max(v));
                    }
                }
            }
            (re, ranges)
        })
        .collect())
}

/// Per sphere of every sample with per-sphere CFD drag: (F_model_i - F_CFD_i) / mean_j F_CFD_j,
/// the error of a per-sphere law's split of the drag over its spheres, as a fraction of the
/// clump's mean sphere drag (relative to each sphere's own drag, a sphere in a wake at 0.1 of
/// the mean would dominate). Empty for a per-clump law.
pub fn sphere_errors(law: &ClumpDrag, samples: &[Sample]) -> Vec<f64> {
    let ClumpDrag::PerSphere(l) = law else { return Vec::new() };
    let mut k = Vec::new();
    let mut out = Vec::new();
    for s in samples.iter().filter(|s| s.sphere_cd_ref.len() == s.spheres.len()) {
        k.clear();
        k.resize(s.spheres.len(), 0.0);
        l.coefficients(&s.clump, &s.spheres, &mut k);
        // U = 1, rho = 1 (sample.rs): F = K, F_CFD = Cd 1/2 pi/4 d^2.
        let f_ref: Vec<f64> = s.spheres.iter().zip(&s.sphere_cd_ref).map(|(sp, cd)| cd * 0.125 * std::f64::consts::PI * sp.d * sp.d).collect();
        let mean = f_ref.iter().sum::<f64>() / f_ref.len() as f64;
        out.extend(k.iter().zip(&f_ref).map(|(f, r)| (f - r) / mean));
    }
    out
}
