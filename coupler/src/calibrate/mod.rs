// SPDX-License-Identifier: GPL-3.0-or-later
//! Calibration of the multi-sphere drag model's shading factor W (`tandem calibrate`) on a
//! dataset of fixed-particle CFD drag ([`crate::dragcfd`]), the way the seed did it: particle
//! swarm optimisation of the coefficients against clump drag.
//!
//! - [`sample`]: a dataset row as the laws see it (exact shading geometry per orientation);
//! - [`model`]: which coefficients are free (`full`: 22 of the 24, `full24`, `reduced8`: 8;
//!   `neighbour`, `neighbour12`: `full`, `reduced8` times the neighbour factor) and their bounds;
//! - [`fit`]: the seeded swarm (argmin) and a Nelder-Mead polish;
//! - [`report`]: error tables, Stokes shape factors of chains, the coefficient file.
//!
//! [`calibrate`] runs a whole calibration: every reduction on every sample, then again without
//! one shape and without one Re range (generalisation), and compares with W = 1,
//! Hoelzer-Sommerfeld and Ganser.

pub mod fit;
pub mod mesh_bias;
pub mod model;
pub mod report;
pub mod sample;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::clumps::drag::{by_name, ClumpDrag, ShadingCoefficients, ShadingFactor, SphereCurve};
use crate::drag::{LawParams, ModelType};
use crate::dragcfd::dataset;
use fit::{fit, law, relative_errors, FitOptions, FitResult};
use model::Reduction;
use report::{chain_shape_factor, coefficient_file, ErrorStats, ErrorTable, CHAIN_SHAPE_FACTORS};
use sample::Sample;

/// A held-out set: its name and which samples it holds.
type HeldOut = (String, Box<dyn Fn(&Sample) -> bool>);

#[derive(Debug, Clone)]
pub struct CalibrateOptions {
    pub dataset: PathBuf,
    /// Where the coefficient files, report and plot go.
    pub out_dir: PathBuf,
    pub fit: FitOptions,
    /// Shape fitted without, then tested on.
    pub hold_out_shape: Option<String>,
    /// Reynolds numbers at or above this fitted without, then tested on.
    pub hold_out_re: Option<f64>,
    /// The command line that ran the calibration, for the files' provenance.
    pub command: String,
    /// Divide out the mesh's error measured on the dataset's lone sphere ([`mesh_bias`]).
    pub mesh_bias: bool,
    /// Only the rows with Re (on d_v) in this range are read (inclusive).
    pub re_range: (f64, f64),
}

#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    #[error(transparent)]
    Dataset(#[from] dataset::DatasetError),
    #[error(transparent)]
    Sample(#[from] sample::SampleError),
    #[error(transparent)]
    Fit(#[from] fit::FitError),
    #[error("{0}")]
    Law(String),
    #[error("{}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
    #[error("{0}")]
    Input(String),
}

/// One fitted set and what it gives.
#[derive(Debug, Clone)]
pub struct Fitted {
    pub reduction: Reduction,
    pub result: FitResult,
    pub set: ShadingCoefficients,
    pub file: PathBuf,
}

#[derive(Debug)]
pub struct Calibration {
    pub fitted: Vec<Fitted>,
    /// The report (markdown), also written to `out_dir/calibration.md`.
    pub markdown: String,
}

fn clump_law(word: &str, params: &[(&str, &str)]) -> Result<ClumpDrag, CalibrateError> {
    let p: LawParams = params.iter().map(|(k, v)| (k.to_string(), crate::drag::ParamValue::Text(v.to_string()))).collect();
    by_name(word, ModelType::A, &p, Path::new(".")).map_err(|e| CalibrateError::Law(e.to_string()))
}

/// Smallest and largest of some numbers.
fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

/// The OpenFOAM applications the rows were solved with, for the provenance (e.g.
/// "simpleFoam + pimpleFoam time-averaged").
fn applications(rows: &[crate::dragcfd::Row]) -> String {
    let steady = rows.iter().any(|r| r.solver == crate::dragcfd::FlowSolver::SteadyLaminar.word());
    let transient = rows.iter().any(|r| r.solver == crate::dragcfd::FlowSolver::TransientLaminar.word());
    match (steady, transient) {
        (true, true) => "simpleFoam + pimpleFoam time-averaged".into(),
        (false, true) => "pimpleFoam time-averaged".into(),
        _ => "simpleFoam".into(),
    }
}

fn write(path: &Path, text: &str) -> Result<(), CalibrateError> {
    std::fs::write(path, text).map_err(|source| CalibrateError::Write { path: path.into(), source })
}

/// Runs a calibration (see the module doc) and writes `out_dir/multisphere-<reduction>.toml`,
/// `calibration.md`, `calibration.csv` (per sample) and `calibration.svg`.
pub fn calibrate(opt: &CalibrateOptions, log: &dyn Fn(&str)) -> Result<Calibration, CalibrateError> {
    let rows = dataset::read(&opt.dataset)?;
    let base = opt.dataset.parent().unwrap_or(Path::new("."));
    let (re_lo, re_hi) = opt.re_range;
    let rows: Vec<_> = rows.into_iter().filter(|r| r.re >= re_lo && r.re <= re_hi).collect();
    let unsettled = rows.iter().filter(|r| !r.converged).count();
    let mut samples = Sample::from_rows(&rows, base)?;
    if samples.is_empty() {
        return Err(CalibrateError::Input(format!("{}: no rows with Re in {re_lo}..{re_hi}", opt.dataset.display())));
    }
    std::fs::create_dir_all(&opt.out_dir).map_err(|source| CalibrateError::Write { path: opt.out_dir.clone(), source })?;
    let curve = opt.fit.curve;
    if opt.mesh_bias {
        mesh_bias::one_numerics(&rows).map_err(|msg| CalibrateError::Input(format!("{}: {msg}", opt.dataset.display())))?;
    }
    let bias = if opt.mesh_bias { mesh_bias::sphere_bias(&samples, curve) } else { vec![] };
    if opt.mesh_bias && bias.is_empty() {
        return Err(CalibrateError::Input(format!("{}: --mesh-bias needs lone-sphere rows (shape sphere) to measure the mesh's error on", opt.dataset.display())));
    }
    mesh_bias::correct(&mut samples, &bias);
    let mut md = String::new();
    let _ = writeln!(md, "# Calibration of the multi-sphere shading factor W\n\nDataset: `{}` ({} rows, {} not settled to the Cd tolerance).  \nCommand: `{}`  \nSphere curve: {} (use the files with `sphere_curve = \"{}\"`). {} swarms (seeds {} + k) of {} particles x {} iterations, each polished by Nelder-Mead, {} rounds x {} iterations; the best kept. Sphere weight {} (0: the cost is the clump Cd only).\n", opt.dataset.display(), rows.len(), unsettled, opt.command, curve.word(), curve.word(), opt.fit.starts, opt.fit.seed, opt.fit.particles, opt.fit.iterations, opt.fit.polish_rounds, opt.fit.polish_iterations, opt.fit.sphere_weight);
    if !bias.is_empty() {
        let _ = writeln!(md, "Mesh error divided out (`--mesh-bias`, calibrate/mesh_bias.rs): the dataset's lone sphere over {} is {}; every sphere's drag is divided by that ratio at its own Re (log-linear between, held beyond), every clump's Cd by its spheres' drag-weighted mean. The tables below compare against the corrected CFD.\n", curve.word(), bias.iter().map(|(re, b)| format!("{b:.4} at Re {re}")).collect::<Vec<_>>().join(", "));
    }

    // Fits on all samples.
    let mut fitted = Vec::new();
    for reduction in Reduction::ALL {
        let o = FitOptions { reduction, ..opt.fit.clone() };
        let r = fit(&samples, &o)?;
        let file = opt.out_dir.join(format!("multisphere-{}.toml", reduction.word()));
        let provenance = format!(
            "tandem calibrate ({} W, {} free coefficients): PSO (argmin ParticleSwarm, seed {}) + Nelder-Mead fit of the clump Cd{} of MultiSphereDrag with sphere_curve = {} to {} fixed-particle CFD cases (OpenFOAM v1912 {}, {}){}; RMS relative error {:.2} %. Command: {}",
            reduction.word(),
            reduction.n_free(),
            o.seed,
            if o.sphere_weight == 0.0 { String::new() } else { format!(" and each sphere's drag (sphere weight {})", o.sphere_weight) },
            curve.word(),
            samples.len(),
            applications(&rows),
            opt.dataset.display(),
            if bias.is_empty() { "" } else { ", the mesh error of the dataset's lone sphere divided out" },
            100.0 * r.rms,
            opt.command
        );
        let mut set = reduction.coefficients(&r.params, &provenance, &file.display().to_string());
        set.re_range = Some(range(samples.iter().map(|s| s.re)));
        write(&file, &coefficient_file(&set, &provenance))?;
        log(&format!("{}: RMS {:.2} % after {} evaluations in {:.1} s ({:.0} evaluations/s)", reduction.word(), 100.0 * r.rms, r.evaluations, r.seconds, r.evaluations as f64 / r.seconds.max(1e-9)));
        fitted.push(Fitted { reduction, result: r, set, file });
    }
    let _ = writeln!(md, "## Fits\n\n| W | free coefficients | RMS error | evaluations | seconds | evaluations/s | file |\n|---|---|---|---|---|---|---|");
    for f in &fitted {
        let _ = writeln!(md, "| {} | {} | {:.2} % | {} | {:.1} | {:.0} | `{}` |", f.reduction.word(), f.reduction.n_free(), 100.0 * f.result.rms, f.result.evaluations, f.result.seconds, f.result.evaluations as f64 / f.result.seconds.max(1e-9), f.file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
    }

    // Every law on every sample.
    let fitted_laws: Vec<(String, ClumpDrag)> = fitted.iter().map(|f| (format!("W {}", f.reduction.word()), law(f.set.clone(), curve))).collect();
    let unity = law(ShadingCoefficients::unity(), curve);
    let hs = clump_law("HoelzerSommerfeldDrag", &[])?;
    let ganser = clump_law("GanserClumpDrag", &[])?;
    let mut laws: Vec<(String, &ClumpDrag)> = fitted_laws.iter().map(|(n, l)| (n.clone(), l)).collect();
    laws.extend([(format!("W = 1 ({})", curve.word()), &unity), ("Hoelzer-Sommerfeld".into(), &hs), ("Ganser".into(), &ganser)]);
    let table = ErrorTable::new(&samples, &laws);
    let _ = writeln!(md, "\n## Error per shape and orientation\n\nRelative error of the clump Cd against CFD, RMS (max) over the Reynolds numbers, in %.\n\n{}", table.markdown());

    // Lone sphere: W at the dataset's Re.
    let mut res: Vec<f64> = samples.iter().map(|s| s.re).collect();
    res.sort_by(f64::total_cmp);
    res.dedup();
    let _ = writeln!(md, "\n## W of a lone sphere (a_sh = a_bs = s = 0, a_f = 1, n_perp = n_par = 0)\n\n| Re | {} |\n|---|{}", fitted.iter().map(|f| f.reduction.word()).collect::<Vec<_>>().join(" | "), "---|".repeat(fitted.len()));
    for re in &res {
        let ws: Vec<String> = fitted
            .iter()
            .map(|f| {
                let w = ShadingFactor::new(f.set.clone());
                format!("{:.4}", w.eval(*re, 0.0, 0.0, 1.0, 0.0) * w.neighbour_factor(*re, 0.0, 0.0))
            })
            .collect();
        let _ = writeln!(md, "| {re} | {} |", ws.join(" | "));
    }

    // The split over the spheres, which the fit (on clump Cd) never sees.
    let _ = writeln!(md, "\n## Drag of each sphere\n\nThe fit sees only the clump's drag; the CFD also gives each sphere's. Error of each sphere's drag, (F_model - F_CFD) / (the clump's mean sphere drag from CFD), RMS (max) over the spheres of the rows in %; spheres whose W is clamped to 0 count with their CFD drag as the error.\n\n| law | spheres | RMS (max) |\n|---|---|---|");
    for (name, l) in laws.iter().filter(|(_, l)| matches!(l, ClumpDrag::PerSphere(_))) {
        let e = ErrorStats::of(&report::sphere_errors(l, &samples));
        let _ = writeln!(md, "| {name} | {} | {:.1} % ({:.1} %) |", e.n, 100.0 * e.rms, 100.0 * e.max);
    }

    // Beyond the data: where a fitted set leaves the range of a drag factor.
    let probe = report::w_range(&samples, &fitted.iter().map(|f| f.set.clone()).collect::<Vec<_>>(), base)?;
    let data_re = range(samples.iter().map(|s| s.re));
    let _ = writeln!(md, "\n## W beyond the data\n\nSmallest and largest W (with the neighbour factor) of any sphere over the dataset's shapes and flow directions at clump Re (on d_v) from 0.01 to 1000, the data being at {}-{}; the law clamps a negative W to 0 (no drag on that sphere) and counts it.\n\n| Re | {} |\n|---|{}", data_re.0, data_re.1, fitted.iter().map(|f| f.reduction.word()).collect::<Vec<_>>().join(" | "), "---|".repeat(fitted.len()));
    for (re, ranges) in &probe {
        let cells: Vec<String> = ranges.iter().map(|(lo, hi)| format!("{lo:.3} .. {hi:.3}")).collect();
        let _ = writeln!(md, "| {re} | {} |", cells.join(" | "));
    }

    // Generalisation: hold out a shape, then a Re range.
    let _ = writeln!(md, "\n## Generalisation\n\nFitted without the held-out samples, evaluated on them (and on the rest, for comparison).\n\n| held out | W | n fit | RMS fit | n held out | RMS held out (max) | W = 1 on held out | Hoelzer-Sommerfeld on held out | Ganser on held out |\n|---|---|---|---|---|---|---|---|---|");
    let mut holds: Vec<HeldOut> = Vec::new();
    if let Some(shape) = &opt.hold_out_shape {
        if !samples.iter().any(|s| &s.shape == shape) {
            return Err(CalibrateError::Input(format!("--hold-out-shape {shape}: no such shape in the dataset")));
        }
        let s = shape.clone();
        holds.push((format!("shape {shape}"), Box::new(move |x: &Sample| x.shape == s)));
    }
    if let Some(re) = opt.hold_out_re {
        holds.push((format!("Re >= {re}"), Box::new(move |x: &Sample| x.re >= re)));
    }
    for (name, held) in &holds {
        let (out, keep): (Vec<Sample>, Vec<Sample>) = samples.iter().cloned().partition(|s| held(s));
        if out.is_empty() || keep.is_empty() {
            return Err(CalibrateError::Input(format!("holding out {name} leaves {} to fit and {} to test", keep.len(), out.len())));
        }
        for reduction in Reduction::ALL {
            let r = fit(&keep, &FitOptions { reduction, ..opt.fit.clone() })?;
            let l = law(reduction.coefficients(&r.params, "held-out fit", "held-out fit"), curve);
            let e = ErrorStats::of(&relative_errors(&l, &out));
            let e1 = ErrorStats::of(&relative_errors(&unity, &out));
            let eh = ErrorStats::of(&relative_errors(&hs, &out));
            let eg = ErrorStats::of(&relative_errors(&ganser, &out));
            let _ = writeln!(md, "| {name} | {} | {} | {:.1} % | {} | {:.1} % ({:.1} %) | {:.1} % | {:.1} % | {:.1} % |", reduction.word(), keep.len(), 100.0 * r.rms, out.len(), 100.0 * e.rms, 100.0 * e.max, 100.0 * e1.rms, 100.0 * eh.rms, 100.0 * eg.rms);
            log(&format!("held out {name}, {}: RMS {:.1} % on the held-out samples", reduction.word(), 100.0 * e.rms));
        }
    }

    // Stokes shape factors of chains: published values the fit never sees.
    let _ = writeln!(md, "\n## Stokes dynamic shape factors of chains (random orientation, Re = 0.01)\n\nPublished values (../shared/facts/physics.md) against each law; the fit never sees them.\n\n| spheres | published | {} |\n|---|---|{}", laws.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" | "), "---|".repeat(laws.len()));
    for (n, published) in CHAIN_SHAPE_FACTORS {
        let k: Vec<String> = laws.iter().map(|(_, l)| chain_shape_factor(l, n, 0.01).map(|v| format!("{v:.3}")).unwrap_or_else(|e| e)).collect();
        let _ = writeln!(md, "| {n} | {published} | {} |", k.join(" | "));
    }

    // Per-sample predictions and the parity plot.
    let mut csv = format!("shape,orientation,re,cd_cfd,{},cd_w_unity,cd_hoelzer_sommerfeld,cd_ganser\n", fitted.iter().map(|f| format!("cd_w_{}", f.reduction.word())).collect::<Vec<_>>().join(","));
    let mut buf = Vec::new();
    let mut series: Vec<crate::plot::ParitySeries> = laws.iter().map(|(n, _)| crate::plot::ParitySeries { label: n.clone(), points: Vec::new() }).collect();
    for s in &samples {
        let cds: Vec<f64> = laws.iter().map(|(_, l)| s.cd_of(l, &mut buf)).collect();
        let _ = writeln!(csv, "{},{},{},{},{}", s.shape, s.orientation, s.re, s.cd_ref, cds.iter().map(|c| format!("{c:.6e}")).collect::<Vec<_>>().join(","));
        for (k, c) in cds.iter().enumerate() {
            series[k].points.push((s.cd_ref, *c));
        }
    }
    write(&opt.out_dir.join("calibration.csv"), &csv)?;
    let svg = opt.out_dir.join("calibration.svg");
    // The seed's best form, the neighbour form, W = 1 and Hoelzer-Sommerfeld.
    let index_of = |r: Reduction| fitted.iter().position(|f| f.reduction == r);
    let shown: Vec<usize> = [index_of(Reduction::Full24), index_of(Reduction::Neighbour), Some(fitted.len()), Some(fitted.len() + 1)].into_iter().flatten().collect();
    let picked: Vec<crate::plot::ParitySeries> = series.into_iter().enumerate().filter(|(k, _)| shown.contains(k)).map(|(_, s)| s).collect();
    crate::plot::parity(&svg, "clump Cd: model against fixed-particle CFD (band: +-10 %)", "Cd from CFD", "Cd of the model", &picked).map_err(CalibrateError::Law)?;
    let _ = writeln!(md, "\nPer-sample values: `calibration.csv`; plot: `calibration.svg`.");
    write(&opt.out_dir.join("calibration.md"), &md)?;
    Ok(Calibration { fitted, markdown: md })
}

/// The sphere curve words, for the command line.
pub fn curve_by_word(word: &str) -> Option<SphereCurve> {
    SphereCurve::CHOICES.iter().find(|(w, _)| *w == word).map(|(_, c)| *c)
}

#[cfg(test)]
mod tests;
