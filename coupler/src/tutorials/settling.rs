// SPDX-License-Identifier: GPL-3.0-or-later
//! Settling sphere (CFDEM settlingTestMPI). Reference: the sphere's equation of motion in a
//! quiescent fluid at eps = 1 with the effects the run lists, along its net weight,
//!
//!   (m + Cvm rho_f Vp) dv/dt = |rho_p - b rho_f| Vp g - K(v) v,
//!
//! b = 1 with Archimedes, Cvm the virtualMassForce coefficient (0 without it), K the run's drag
//! law; integrated with RK4 (drag/motion.rs). A sphere lighter than the fluid rises: v is then
//! measured against gravity. Rows:
//! - the run's terminal velocity (or its velocity at the end, if the reference has not reached
//!   terminal velocity by then) against that equation: tests the coupling;
//! - the time to 63 % of the reference's terminal velocity, run against reference: tests the
//!   coupling (the transient, including the added mass);
//! - the terminal velocity against the law's published form (tutorials/published_drag.rs,
//!   written apart from drag/): tests the drag law's code, for the laws that module knows.

use super::published_drag;
use super::{CheckError, Row, Source, Tests, Verdict};
use crate::case::Case;
use crate::coupling::sphere_volume;
use crate::drag::{DragInput, DragLaw};
pub use crate::drag::motion::{balance_speed, History, Reference};
use crate::models::{self, ForceModel};
use std::path::Path;

/// Terminal velocity within 1 %: the tutorial's claim of accuracy for the coupled sphere (the
/// fluid that its own drag sets moving in its cell lowers its slip; in this 4 x 20 x 4-cell box
/// that is a fraction of a percent), and a fifth of what a drag law off by 1.15 moves it (~11 %).
pub const TERMINAL_TOL: f64 = 0.01;
/// t63 within 5 %: the coupling applies the drag of the state at the start of each coupling
/// interval through it (dt_CFD = 1 ms here, against a time constant of ~15 ms), which shifts the
/// transient by a fraction of an interval, a few percent of t63.
pub const T63_TOL: f64 = 0.05;
/// The reference counts as terminal when it is within this fraction of its terminal velocity (a
/// tenth of the terminal tolerance).
pub const TERMINAL_REACHED: f64 = 0.1 * TERMINAL_TOL;

/// The sphere and the effects of the run that act on it in a quiescent fluid.
#[derive(Debug, Clone, Copy)]
pub struct Sphere {
    pub rho_p: f64,
    pub d: f64,
    pub rho_f: f64,
    pub nu: f64,
    pub g: f64,
    /// Archimedes listed: the weight is buoyant.
    pub buoyancy: bool,
    /// virtualMassForce's coefficient, 0 when it is not listed.
    pub cvm: f64,
}

impl Sphere {
    fn volume(&self) -> f64 {
        sphere_volume(self.d / 2.0)
    }
    /// The net weight: weight, less buoyancy when Archimedes acts (negative for a sphere
    /// lighter than the fluid: it rises).
    pub fn weight(&self) -> f64 {
        (self.rho_p - if self.buoyancy { self.rho_f } else { 0.0 }) * self.volume() * self.g
    }
    /// Mass plus added mass.
    pub fn inertia(&self) -> f64 {
        (self.rho_p + self.cvm * self.rho_f) * self.volume()
    }
}

/// The terminal velocity by the force balance and the RK4 history, integrated at least to `t_end`
/// and on until it reaches 63 % of the terminal velocity (so the reference has a t63 even when the
/// run ends earlier).
pub fn reference(law: &dyn DragLaw, s: &Sphere, t_end: f64) -> Reference {
    let drag = |v: f64| law.coefficient(&DragInput { d: s.d, eps: 1.0, ur: [0.0, v, 0.0], rho_f: s.rho_f, nu: s.nu }) * v;
    let k0 = law.coefficient(&DragInput { d: s.d, eps: 1.0, ur: [0.0; 3], rho_f: s.rho_f, nu: s.nu });
    crate::drag::motion::from_rest(s.weight().abs(), s.inertia(), k0, &drag, t_end)
}

/// Reads the run's mean particle velocity along gravity from series.csv.
pub fn run_history(run_dir: &Path, gravity: [f64; 3]) -> Result<History, CheckError> {
    let path = run_dir.join("series.csv");
    let bad = |what: String| CheckError::Data { path: path.clone(), what };
    let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or_else(|| bad("empty".into()))?.split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.starts_with(name)).ok_or_else(|| bad(format!("no column '{name}'")));
    let (ct, cx, cy, cz) = (col("time")?, col("v_mean_x")?, col("v_mean_y")?, col("v_mean_z")?);
    let gnorm = (gravity[0].powi(2) + gravity[1].powi(2) + gravity[2].powi(2)).sqrt();
    let ghat = gravity.map(|g| g / gnorm);
    let mut h = History { t: vec![0.0], v: vec![0.0] };
    for (i, line) in lines.enumerate() {
        let f: Vec<f64> = line
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad(format!("row {} is not numeric", i + 2)))?;
        if f.len() != header.len() {
            return Err(bad(format!("row {} has {} values, the header {}", i + 2, f.len(), header.len())));
        }
        h.t.push(f[ct]);
        h.v.push(f[cx] * ghat[0] + f[cy] * ghat[1] + f[cz] * ghat[2]);
    }
    if h.t.len() < 3 {
        return Err(bad("fewer than two rows".into()));
    }
    Ok(h)
}

/// Kinematic viscosity from the fluid case's constant/transportProperties.
pub fn read_nu(case_dir: &Path) -> Result<f64, CheckError> {
    crate::fluid_case::read_nu(case_dir).map_err(|e| CheckError::Data { path: e.path, what: e.what })
}

/// How the reference treats each effect the run lists besides the drag law.
pub fn effect_notes(models: &[ForceModel]) -> (bool, f64, Vec<String>) {
    let (mut buoyancy, mut cvm, mut notes) = (false, 0.0, Vec::new());
    for m in models {
        match m {
            ForceModel::Drag { .. } | ForceModel::ClumpDrag { .. } => {}
            ForceModel::Archimedes => buoyancy = true,
            ForceModel::VirtualMass { cvm: c } => {
                cvm = *c;
                notes.push(format!("virtualMassForce (Cvm = {c}): in the reference as added mass Cvm rho_f Vp (the fluid at rest)"));
            }
            ForceModel::GradP => notes.push("gradPForce: left out of the reference; tandemPisoFoam's p has no hydrostatic part, so in a fluid at rest grad p is only the sphere's own disturbance".into()),
            ForceModel::Visc => notes.push("viscForce: left out of the reference; the fluid at rest has no viscous stress but the sphere's own disturbance".into()),
            ForceModel::MeiLift { .. } => notes.push("MeiLift: left out of the reference; a fluid at rest has no shear, so no lift".into()),
            ForceModel::ViscousTorque => notes.push("viscousTorque: left out; it turns the sphere, it does not move it".into()),
        }
    }
    if !buoyancy {
        notes.push("no Archimedes listed: the reference sphere has no buoyancy (its full weight rho_p Vp g drives it)".into());
    }
    (buoyancy, cvm, notes)
}

/// The rows, from the run's history and the references (`independent`: the law's published form
/// and its terminal velocity, or why there is none).
/// `law` names the run's law and where its code is, e.g. "DiFeliceDrag (drag/)".
pub fn rows(run: &History, reference: &Reference, independent: Result<(String, f64), String>, word: &str, law: &str) -> Vec<Row> {
    let t_end = *run.t.last().unwrap_or(&0.0);
    let v_end = *run.v.last().unwrap_or(&f64::NAN);
    let this_code = |what: &str| Source::ThisCode(format!("{what} of the equation of motion with the run's {law}, RK4 at eps = 1"));
    let mut rows = Vec::new();
    let Some(vt) = reference.terminal else {
        let v_ref = reference.history.at(t_end);
        rows.push(Row::new(format!("velocity at t = {t_end:.4} s"), "m/s", v_end, v_ref, TERMINAL_TOL, Tests::Coupling, this_code("velocity"), "as the terminal velocity's"));
        let why = format!("{word} has no drag at eps = 1 that balances the weight: no terminal velocity");
        rows.push(Row::new("time to 63 % of terminal", "s", f64::NAN, f64::NAN, T63_TOL, Tests::Coupling, this_code("t63"), "-").not_evaluated(why.clone()));
        rows.push(Row::new("terminal velocity", "m/s", f64::NAN, f64::NAN, TERMINAL_TOL, Tests::Law, Source::Published("-".into()), "-").not_evaluated(why));
        return rows;
    };
    let reached = reference.history.at(t_end) >= (1.0 - TERMINAL_REACHED) * vt;
    let t_reach = reference.history.time_to((1.0 - TERMINAL_REACHED) * vt);
    let too_short = |what: &str| match t_reach {
        Some(t) => format!("the run ends at {t_end:.4} s; the reference is within {:.1} % of {what} only from {t:.4} s", 100.0 * TERMINAL_REACHED),
        None => format!("the run ends at {t_end:.4} s, before the reference reaches {what}"),
    };
    let tol_terminal = "1 %: the tutorial's accuracy (the fluid the sphere's own drag moves in its cell lowers its slip by a fraction of that here), a fifth of what a drag law off by 1.15 shifts";
    if reached {
        rows.push(Row::new("terminal velocity", "m/s", v_end, vt, TERMINAL_TOL, Tests::Coupling, this_code("force balance"), tol_terminal));
    } else {
        let v_ref = reference.history.at(t_end);
        rows.push(Row::new(format!("velocity at t = {t_end:.4} s (before terminal)"), "m/s", v_end, v_ref, TERMINAL_TOL, Tests::Coupling, this_code("velocity"), tol_terminal));
    }
    let level = (1.0 - (-1.0f64).exp()) * vt;
    let t63_ref = reference.history.time_to(level).unwrap_or(f64::NAN);
    let t63 = Row::new(
        "time to 63 % of the reference's terminal velocity",
        "s",
        run.time_to(level).unwrap_or(f64::NAN),
        t63_ref,
        T63_TOL,
        Tests::Coupling,
        this_code("t63"),
        "5 %: the drag of each coupling interval's start acts through it, shifting the transient by a fraction of dt_CFD",
    );
    rows.push(if t_end < t63_ref { t63.not_evaluated(format!("the run ends at {t_end:.4} s, before the reference's t63")) } else { t63 });
    match independent {
        Ok((citation, v_pub)) => {
            let row = Row::new(
                "terminal velocity vs the law's published form",
                "m/s",
                v_end,
                v_pub,
                TERMINAL_TOL,
                Tests::Law,
                Source::IndependentFormula(format!("{citation}; force balance at eps = 1 (tutorials/published_drag.rs)")),
                tol_terminal,
            );
            rows.push(if reached { row } else { row.not_evaluated(too_short("terminal velocity")) });
        }
        Err(why) => rows.push(
            Row::new("terminal velocity vs the law's published form", "m/s", v_end, f64::NAN, TERMINAL_TOL, Tests::Law, Source::Published("-".into()), "-").not_evaluated(why),
        ),
    }
    rows
}

pub fn check(case: &Case, run_dir: &Path, rho_p: f64, d: f64) -> Result<Verdict, CheckError> {
    let models: Vec<ForceModel> = case.spec.forces.iter().filter_map(|f| models::resolve(f).ok()).collect();
    let (law, params, word) = models
        .iter()
        .find_map(|m| match m {
            ForceModel::Drag { law, params, word } => Some((law.clone(), params.clone(), word.clone())),
            _ => None,
        })
        .ok_or_else(|| CheckError::Model("the settling check needs a drag law in the case".into()))?;
    let drag = models::build_drag(&law, case.spec.coupling.model_type, &params).map_err(|e| CheckError::Model(e.to_string()))?;
    let fluid = run_dir.join("CFD");
    let gravity = crate::coupling::read_gravity(&fluid).map_err(|e| CheckError::Model(e.to_string()))?;
    let g = (gravity[0].powi(2) + gravity[1].powi(2) + gravity[2].powi(2)).sqrt();
    let nu = read_nu(&fluid)?;
    let (buoyancy, cvm, notes) = effect_notes(&models);
    let sphere = Sphere { rho_p, d, rho_f: case.spec.fluid.rho, nu, g, buoyancy, cvm };
    // The sphere moves along its net weight: with gravity when heavier than the fluid it
    // displaces, against it when lighter (a bubble-like particle rises as a heavy one falls).
    let rising = sphere.weight() < 0.0;
    let run = run_history(run_dir, if rising { gravity.map(|g| -g) } else { gravity })?;
    let t_end = *run.t.last().unwrap_or(&0.0);
    let reference = reference(drag.as_ref(), &sphere, t_end);
    let independent = published_drag::law(&word, &params).and_then(|l| {
        balance_speed(sphere.weight().abs(), &|v| l.force(1.0, v, d, sphere.rho_f, nu))
            .map(|v| (l.citation().to_string(), v))
            .ok_or_else(|| format!("{word}'s published form has no drag at eps = 1 that balances the weight"))
    });
    let effects = format!(
        "{word}{}{}",
        if buoyancy { " + Archimedes" } else { "" },
        if cvm > 0.0 { format!(" + added mass (Cvm {cvm})") } else { String::new() }
    );
    Ok(Verdict {
        title: format!(
            "settling check, {} ({word}; reference: m_eff dv/dt = |net weight| - drag along the net weight, fluid at rest, eps = 1, with {effects})",
            if rising { "rising: rho_p < rho_f" } else { "falling" }
        ),
        rows: rows(&run, &reference, independent, &word, &format!("{word} (drag/)")),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drag::{by_name, LawParams, ModelType};

    fn sphere(cvm: f64) -> Sphere {
        Sphere { rho_p: 3000.0, d: 1e-4, rho_f: 10.0, nu: 1e-5, g: 9.81, buoyancy: true, cvm }
    }

    fn di_felice() -> Box<dyn DragLaw> {
        by_name("DiFelice", ModelType::B, &LawParams::new()).unwrap()
    }

    fn independent(s: &Sphere) -> Result<(String, f64), String> {
        let l = published_drag::law("DiFeliceDrag", &LawParams::new())?;
        Ok(("Di Felice".into(), balance_speed(s.weight(), &|v| l.force(1.0, v, s.d, s.rho_f, s.nu)).unwrap()))
    }

    /// A run that follows a given history exactly, sampled every ms.
    fn sampled(h: &History, t_end: f64, scale: f64) -> History {
        let n = (t_end / 1e-3).round() as usize;
        let t: Vec<f64> = (0..=n).map(|i| i as f64 * 1e-3).collect();
        let v = t.iter().map(|t| scale * h.at(*t)).collect();
        History { t, v }
    }

    #[test]
    fn the_reference_matches_the_analytic_stokes_solution_with_added_mass() {
        // Stokes drag K = 3 pi mu d: v = v_t (1 - exp(-t/tau)), tau = (m + Cvm rho_f Vp)/K.
        #[derive(Debug)]
        struct Stokes(f64);
        impl DragLaw for Stokes {
            fn name(&self) -> &'static str {
                "Stokes"
            }
            fn coefficient(&self, _: &DragInput) -> f64 {
                self.0
            }
        }
        let s = sphere(0.5);
        let k = 3.0 * std::f64::consts::PI * s.rho_f * s.nu * s.d;
        let r = reference(&Stokes(k), &s, 0.05);
        let (vt, tau) = (s.weight() / k, s.inertia() / k);
        assert!((r.terminal.unwrap() / vt - 1.0).abs() < 1e-12);
        for t in [0.001, 0.01, 0.03, 0.05] {
            let exact = vt * (1.0 - (-t / tau).exp());
            assert!((r.history.at(t) / exact - 1.0).abs() < 1e-6, "t {t}: {} vs {exact}", r.history.at(t));
        }
        assert!((r.history.time_to((1.0 - (-1.0f64).exp()) * vt).unwrap() / tau - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_run_that_follows_the_reference_passes_every_row() {
        let s = sphere(0.0);
        let r = reference(di_felice().as_ref(), &s, 0.15);
        let run = sampled(&r.history, 0.15, 1.0);
        let rows = rows(&run, &r, independent(&s), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        assert_eq!(rows.len(), 3);
        for row in &rows {
            assert!(row.not_evaluated.is_none() && row.passed(), "{row:?}");
        }
        // the coupled force balance and the published form agree (drag/ is Di Felice's law)
        assert!((rows[0].reference / rows[2].reference - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_terminal_velocity_off_by_4_percent_fails_t63_measured_against_the_reference() {
        // A run whose velocities are all 4 % high has the reference's transient shape: measured
        // against its own final velocity its t63 would be exact. Against the reference's terminal
        // velocity it reaches 63 % about 6 % early, and the row sees it.
        let s = sphere(0.0);
        let r = reference(di_felice().as_ref(), &s, 0.15);
        let run = sampled(&r.history, 0.15, 1.04);
        let level = 1.0 - (-1.0f64).exp();
        let own = run.time_to(level * run.v.last().unwrap()).unwrap();
        let t63_ref = r.history.time_to(level * r.terminal.unwrap()).unwrap();
        assert!((own / t63_ref - 1.0).abs() < 0.01, "against its own final velocity t63 is right: {own} vs {t63_ref}");
        let rows = rows(&run, &r, independent(&s), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        assert!(!rows[0].passed() && !rows[2].passed(), "{rows:?}");
        assert!(!rows[1].passed() && rows[1].rel_error() > 0.05, "{:?}", rows[1]);
    }

    #[test]
    fn leaving_out_the_added_mass_fails_t63_in_water() {
        // Water, rho_p = 3000: the added mass is 1/6 of the sphere's and lengthens t63 ~ 17 %.
        let water = Sphere { rho_p: 3000.0, d: 2e-4, rho_f: 1000.0, nu: 1e-6, g: 9.81, buoyancy: true, cvm: 0.5 };
        let law = di_felice();
        let with_vm = reference(law.as_ref(), &water, 0.2);
        let run = sampled(&with_vm.history, 0.2, 1.0);
        let without = reference(law.as_ref(), &Sphere { cvm: 0.0, ..water }, 0.2);
        let ok = rows(&run, &with_vm, Err("-".into()), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        let wrong = rows(&run, &without, Err("-".into()), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        assert!(ok[1].passed() && ok[1].not_evaluated.is_none(), "{:?}", ok[1]);
        assert!(!wrong[1].passed() && wrong[1].rel_error() > 0.1, "{:?}", wrong[1]);
    }

    #[test]
    fn a_run_shorter_than_t63_says_so_instead_of_showing_nan() {
        let s = sphere(0.0);
        let r = reference(di_felice().as_ref(), &s, 0.005);
        assert!(r.terminal.is_some() && r.history.time_to(0.6 * r.terminal.unwrap()).is_some(), "integrated past t_end to t63");
        let rows = rows(&sampled(&r.history, 0.005, 1.0), &r, independent(&s), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        assert!(rows[0].quantity.starts_with("velocity at t = 0.0050 s") && rows[0].passed(), "{:?}", rows[0]);
        assert!(rows[1].reference.is_finite() && rows[1].not_evaluated.as_deref().unwrap().contains("before the reference's t63"), "{:?}", rows[1]);
        assert!(rows[2].not_evaluated.is_some());
        let v = Verdict { title: "t".into(), rows, notes: vec![] };
        assert!(v.passed() && v.to_string().contains("(1 of 3 rows evaluated)"));
    }

    #[test]
    fn a_law_without_drag_at_eps_one_has_no_terminal_velocity_but_still_a_check() {
        // Ergun has no drag at rest in a fluid without a bed, and only its inertial term at eps = 1.
        #[derive(Debug)]
        struct NoDrag;
        impl DragLaw for NoDrag {
            fn name(&self) -> &'static str {
                "NoDrag"
            }
            fn coefficient(&self, _: &DragInput) -> f64 {
                0.0
            }
        }
        let s = sphere(0.0);
        let r = reference(&NoDrag, &s, 0.02);
        assert!(r.terminal.is_none());
        let free_fall = s.weight() / s.inertia() * 0.02;
        assert!((r.history.at(0.02) / free_fall - 1.0).abs() < 1e-9);
        let rows = rows(&sampled(&r.history, 0.02, 1.0), &r, Err("-".into()), "NoDrag", "NoDrag (drag/)");
        assert!(rows[0].passed() && rows[1].not_evaluated.is_some() && rows[2].not_evaluated.is_some());
    }

    #[test]
    fn a_sphere_lighter_than_the_fluid_has_a_rising_reference_with_every_row() {
        // 200 um, rho_p 400 in water: net weight (400 - 1000) Vp g < 0, it rises at the speed
        // where the drag balances |net weight|
        let light = Sphere { rho_p: 400.0, d: 2e-4, rho_f: 1000.0, nu: 1e-6, g: 9.81, buoyancy: true, cvm: 0.0 };
        assert!(light.weight() < 0.0);
        let law = di_felice();
        let r = reference(law.as_ref(), &light, 0.05);
        let vt = r.terminal.expect("a terminal rise speed");
        let drag = law.coefficient(&DragInput { d: light.d, eps: 1.0, ur: [0.0, vt, 0.0], rho_f: light.rho_f, nu: light.nu }) * vt;
        assert!((drag / light.weight().abs() - 1.0).abs() < 1e-9);
        let l = published_drag::law("DiFeliceDrag", &LawParams::new()).unwrap();
        let v_pub = balance_speed(light.weight().abs(), &|v| l.force(1.0, v, light.d, light.rho_f, light.nu)).unwrap();
        // a run that follows the reference exactly (its t63, 0.6 ms, needs samples finer than 1 ms)
        let run = History { t: r.history.t.clone(), v: r.history.v.clone() };
        let rows = rows(&run, &r, Ok(("Di Felice".into(), v_pub)), "DiFeliceDrag", "DiFeliceDrag (drag/)");
        for row in &rows {
            assert!(row.not_evaluated.is_none() && row.passed() && row.run.is_finite(), "{row:?}");
        }
    }

    #[test]
    fn effects_are_named_and_the_reference_follows_them() {
        let (b, cvm, notes) = effect_notes(&[ForceModel::GradP, ForceModel::Visc, ForceModel::VirtualMass { cvm: 0.5 }]);
        assert!(!b && cvm == 0.5);
        let text = notes.join("\n");
        assert!(text.contains("gradPForce") && text.contains("viscForce") && text.contains("added mass") && text.contains("no Archimedes"), "{text}");
        let no_buoyancy = Sphere { buoyancy: false, ..sphere(0.0) };
        assert!((no_buoyancy.weight() / sphere(0.0).weight() - 3000.0 / 2990.0).abs() < 1e-12);
    }
}
