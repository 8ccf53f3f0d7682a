// SPDX-License-Identifier: GPL-3.0-or-later
//! The fit: particle swarm optimisation (argmin's `ParticleSwarm`, seeded, so a fit is
//! reproducible), polished by Nelder-Mead from the swarm's best, of the free W coefficients of a
//! [`Reduction`] against the CFD drag of a set of samples.
//!
//! Cost: the mean over samples of ln(Cd_model / Cd_CFD)^2 (plus, with a sphere weight, that
//! weight times the mean squared per-sphere error of [`super::report::sphere_errors`]), Cd_model evaluated by the
//! `MultiSphereDrag` law itself ([`MultiSphere`], the code a case runs, with its clamp of a
//! negative W to 0), so the fitted file means in a run what it meant in the fit. Relative, not
//! absolute, error: Cd spans 0.5 .. 300 over Re 0.1 .. 300 and every Re should count alike.
//! Logarithmic rather than Cd_model / Cd_CFD - 1: most of the coefficient box gives W far too
//! large at some Re (Re^D E with Re = 300), and a squared ratio lets those points dominate and
//! trap the swarm (seen: a swarm ending worse than W = 1 on exactly fittable data); the log is
//! the same near the optimum (ln(1 + e) ~ e) and bounded below by the floor on Cd_model
//! (1e-3 Cd_CFD, where a clamped W = 0 sends it).

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::rngs::StdRng;
use rand::SeedableRng;

use super::model::Reduction;
use super::sample::Sample;
use crate::clumps::drag::{ClumpDrag, MultiSphere, ShadingCoefficients, SphereCurve, Voidage};
use crate::drag::ModelType;

/// The multi-sphere law with a coefficient set, as a case builds it (model A, no voidage: one
/// particle in an unbounded fluid).
pub fn law(set: ShadingCoefficients, curve: SphereCurve) -> ClumpDrag {
    ClumpDrag::PerSphere(Box::new(MultiSphere::new(ModelType::A, Voidage::None, curve, set)))
}

/// Relative error Cd_model / Cd_ref - 1 of `law` on each sample.
pub fn relative_errors(law: &ClumpDrag, samples: &[Sample]) -> Vec<f64> {
    let mut buf = Vec::new();
    samples.iter().map(|s| s.cd_of(law, &mut buf) / s.cd_ref - 1.0).collect()
}

struct Objective<'a> {
    samples: &'a [Sample],
    reduction: Reduction,
    curve: SphereCurve,
    sphere_weight: f64,
}

impl CostFunction for Objective<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, ArgminError> {
        let set = self.reduction.coefficients(x, "fit", "fit");
        let l = law(set, self.curve);
        let e = relative_errors(&l, self.samples);
        let clump = e.iter().map(|v| (1.0 + v).max(1e-3).ln().powi(2)).sum::<f64>() / e.len().max(1) as f64;
        if self.sphere_weight == 0.0 {
            return Ok(clump);
        }
        let s = super::report::sphere_errors(&l, self.samples);
        Ok(clump + self.sphere_weight * s.iter().map(|v| v * v).sum::<f64>() / s.len().max(1) as f64)
    }
}

#[derive(Debug, Clone)]
pub struct FitOptions {
    pub reduction: Reduction,
    pub curve: SphereCurve,
    pub seed: u64,
    pub particles: usize,
    pub iterations: u64,
    /// Nelder-Mead iterations per polish round after the swarm (0: none).
    pub polish_iterations: u64,
    /// Nelder-Mead restarts, each from the best so far with a simplex half the last one's.
    pub polish_rounds: u32,
    /// Independent swarms (seeds seed, seed + 1, ...); the best is kept.
    pub starts: u32,
    /// Weight of the per-sphere term of the cost (0: clump Cd only, the seed's way). The
    /// per-sphere law splits the drag over the spheres, which clump Cd alone leaves free: a fit
    /// can trade a sphere clamped at W = 0 against its neighbours (seen: the 26-coefficient
    /// neighbour form with W < 0 on spheres of the data at Re 100).
    pub sphere_weight: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions { reduction: Reduction::Full, curve: SphereCurve::Clift, seed: 11, particles: 60, iterations: 400, polish_iterations: 3000, polish_rounds: 6, starts: 16, sphere_weight: 0.0 }
    }
}

#[derive(Debug, Clone)]
pub struct FitResult {
    /// Free parameters (in the reduction's letter order), inside the bounds.
    pub params: Vec<f64>,
    /// RMS relative error (Cd_model / Cd_CFD - 1) over the fitted samples.
    pub rms: f64,
    /// The cost reached (mean squared log ratio).
    pub cost: f64,
    pub evaluations: u64,
    pub seconds: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("no samples to fit")]
    Empty,
    #[error("the optimiser failed: {0}")]
    Optimiser(String),
}

/// Fits `opt.reduction`'s parameters to `samples`: `opt.starts` swarms (seeds `opt.seed`,
/// `opt.seed + 1`, ...), each polished, the best kept. Why several: one swarm often settles in
/// a local minimum (seen on exactly representable data, reduced8, 40 particles x 200
/// iterations: 4 of 5 single swarms stopped with the Re exponent D at its bound 0 and 2.6 % RMS
/// left, and no polish leaves it; the best of 8 starts left 0.5 %, of 16 starts 1e-7).
pub fn fit(samples: &[Sample], opt: &FitOptions) -> Result<FitResult, FitError> {
    if samples.is_empty() {
        return Err(FitError::Empty);
    }
    let start = std::time::Instant::now();
    let mut best: Option<FitResult> = None;
    let mut evaluations = 0;
    for k in 0..opt.starts.max(1) {
        let r = fit_once(samples, &FitOptions { seed: opt.seed.wrapping_add(k as u64), ..opt.clone() })?;
        evaluations += r.evaluations;
        if best.as_ref().map_or(true, |b| r.cost < b.cost) {
            best = Some(r);
        }
    }
    let mut best = best.ok_or(FitError::Empty)?;
    best.evaluations = evaluations;
    best.seconds = start.elapsed().as_secs_f64();
    Ok(best)
}

/// One seeded swarm and its polish.
fn fit_once(samples: &[Sample], opt: &FitOptions) -> Result<FitResult, FitError> {
    let start = std::time::Instant::now();
    let problem = || Objective { samples, reduction: opt.reduction, curve: opt.curve, sphere_weight: opt.sphere_weight };
    let bounds = opt.reduction.bounds();
    let swarm = ParticleSwarm::new(bounds.clone(), opt.particles).with_rng_generator(StdRng::seed_from_u64(opt.seed));
    let res = Executor::new(problem(), swarm)
        .configure(|s| s.max_iters(opt.iterations).counting(true))
        .run()
        .map_err(|e| FitError::Optimiser(e.to_string()))?;
    let mut evaluations = res.state().get_func_counts().values().sum::<u64>();
    let mut best = res.state().get_best_param().map(|p| p.position.clone()).unwrap_or_else(|| opt.reduction.neutral());
    let mut best_cost = res.state().get_best_cost();
    // Nelder-Mead restarted from its own best with a fresh, smaller simplex: one simplex
    // collapses onto a ridge of this over-parametrised cost long before the minimum (seen: a
    // single polish stuck at 2.6 % RMS on exactly representable data); restarts walk the ridge.
    let (lo, hi) = &bounds;
    for round in 0..opt.polish_rounds {
        if opt.polish_iterations == 0 {
            break;
        }
        let fraction = 0.05 / 2f64.powi(round as i32);
        let mut simplex = vec![best.clone()];
        for i in 0..best.len() {
            let mut p = best.clone();
            let step = fraction * (hi[i] - lo[i]);
            p[i] = if p[i] + step <= hi[i] { p[i] + step } else { p[i] - step };
            simplex.push(p);
        }
        let nm = NelderMead::new(simplex).with_sd_tolerance(1e-14).map_err(|e| FitError::Optimiser(e.to_string()))?;
        let res = Executor::new(problem(), nm).configure(|s| s.max_iters(opt.polish_iterations).counting(true)).run().map_err(|e| FitError::Optimiser(e.to_string()))?;
        evaluations += res.state().get_func_counts().values().sum::<u64>();
        if res.state().get_best_cost() < best_cost {
            best_cost = res.state().get_best_cost();
            best = res.state().get_best_param().cloned().unwrap_or(best);
        }
    }
    let params: Vec<f64> = best.iter().zip(lo.iter().zip(hi)).map(|(x, (l, h))| x.clamp(*l, *h)).collect();
    let set = opt.reduction.coefficients(&params, "fit", "fit");
    let rms = super::report::ErrorStats::of(&relative_errors(&law(set, opt.curve), samples)).rms;
    Ok(FitResult { params, rms, cost: best_cost, evaluations, seconds: start.elapsed().as_secs_f64() })
}
