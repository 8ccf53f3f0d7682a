// SPDX-License-Identifier: GPL-3.0-or-later
//! The rules: each reads the scene's numbers and says what follows, with the number that says
//! it. One function per rule; `assess` runs them all.

use super::facts::{Scene, SphereFact};
use super::numbers as num;
use super::report::{Finding, Kind, SceneReport};
use super::settling_map::{self, Faller};
use super::stability::{self, Pair, Scheme};
use crate::case::ModelType;
use crate::drag::DragInput;
use crate::drag::motion::balance_speed;
use std::f64::consts::PI;

/// Below this share of the drag or the weight an effect is negligible, above it needed.
pub const NEGLIGIBLE: f64 = 0.01;
/// DEM step over the Hertz contact time above which impacts are flagged: the threshold of
/// LIGGGHTS' `fix check/timestep/gran` documentation example (0.1).
pub const HERTZ_SHARE: f64 = 0.1;
/// A transient (t63) off by more than this is flagged: the settling tutorial's tolerance.
pub const TRANSIENT_TOL: f64 = 0.05;

/// A sphere's numbers once the drag law is applied to it.
#[derive(Debug, Clone, Copy)]
pub struct Derived {
    pub fact: SphereFact,
    pub mass: f64,
    /// Buoyant (with Archimedes) weight, N.
    pub weight: f64,
    /// Terminal slip at its eps (the largest steady slip a free sphere reaches), m/s.
    pub terminal: Option<f64>,
    /// The largest slip it can see: terminal, the fluid's speed over eps, its slip at the start.
    pub slip_high: f64,
    pub re_high: f64,
    /// dF/dslip at rest and at slip_high, N s/m.
    pub k0: f64,
    pub k_high: f64,
    /// Fluid mass of its cell per sphere in it, kg.
    pub m_fluid: f64,
}

impl Derived {
    /// Response time m / (dF/dslip), the fastest of at rest and at its largest slip.
    pub fn tau(&self) -> f64 {
        self.mass / self.k0.max(self.k_high)
    }
}

pub(super) fn fmt(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.is_infinite() {
        "inf".into()
    } else if (1e-3..1e4).contains(&x.abs()) {
        format!("{:.3}", x).trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:.2e}")
    }
}

fn pct(x: f64) -> String {
    if x.abs() >= 0.1 {
        format!("{:.0} %", 100.0 * x)
    } else {
        format!("{:.2} %", 100.0 * x)
    }
}

/// The drag force of the scene's law on sphere `s` at slip `u` (eps of the sphere).
fn drag_force(sc: &Scene, s: &SphereFact, u: f64) -> f64 {
    match &sc.drag {
        Some(law) => law.coefficient(&DragInput { d: s.d, eps: s.eps, ur: [u, 0.0, 0.0], rho_f: sc.rho_f, nu: sc.nu }) * u,
        None => 0.0,
    }
}

pub fn derive(sc: &Scene) -> Vec<Derived> {
    sc.spheres.iter().map(|s| derive_one(sc, s)).collect()
}

/// The clumps as their volume-equivalent spheres (d_v, the clump's density and mass) under the
/// scene's drag estimate for clumps (the standard sphere curve at d_v: facts.rs). A clump that
/// is not a sphere drags more than its volume-equivalent sphere (Stokes shape factors 1.1-1.7
/// for chains of 2-7 spheres), so its true response time is shorter by up to that factor: the
/// coupling-interval verdict is an estimate on the unsafe side by that much, said in the report.
pub fn derive_clumps(sc: &Scene) -> Vec<Derived> {
    sc.clumps
        .iter()
        .map(|c| {
            let s = SphereFact {
                d: c.d_v,
                rho_p: c.rho_p,
                eps: c.eps,
                cell: c.cell,
                cell_volume: c.cell_volume,
                cell_eps: c.cell_eps,
                in_cell: c.in_cell,
                speed: c.speed,
                // the fluid at the clump is not gathered: its speed stands for its slip
                slip: c.speed,
                spin: 0.0,
                vorticity: 0.0,
            };
            derive_one(sc, &s)
        })
        .collect()
}

/// The clump rules' topics: the sphere rules' own, named for clumps.
fn clump_topic(topic: &'static str) -> &'static str {
    match topic {
        "drag law range" => "clump drag law range",
        "drag law voidage" => "clump drag law voidage",
        "coupling interval" => "clump coupling interval",
        "settling, stepped" => "clump settling, stepped",
        "transient" => "clump transient",
        "virtual mass" => "clump virtual mass",
        "buoyancy" => "clump buoyancy",
        "fluid acceleration" => "clump fluid acceleration",
        "history force" => "clump history force",
        other => other,
    }
}

/// Drag range, coupling interval and density ratio for the clumps (volume-equivalent spheres).
pub fn clump_rules(sc: &Scene, dc: &[Derived]) -> Vec<Finding> {
    if dc.is_empty() {
        return vec![];
    }
    let mut out = drag_range(sc, dc);
    out.extend(coupling_interval(sc, dc));
    out.extend(density_ratio(sc, dc));
    for f in &mut out {
        f.topic = clump_topic(f.topic);
        f.number = format!("clumps as volume-equivalent spheres: {}", f.number);
    }
    out
}

fn derive_one(sc: &Scene, s: &SphereFact) -> Derived {
    let vp = PI / 6.0 * s.d.powi(3);
    let mass = s.rho_p * vp;
    let weight = (s.rho_p - if sc.effects.archimedes { sc.rho_f } else { 0.0 }) * vp * sc.g;
    let terminal = if sc.drag.is_some() { balance_speed(weight.abs(), &|u| drag_force(sc, s, u)) } else { None };
    let slip_high = terminal.unwrap_or(0.0).max(sc.fluid_speed / s.eps.max(1e-3)).max(s.slip);
    let slope = |u: f64| {
        let du = (1e-4 * u).max(1e-9);
        (drag_force(sc, s, u + du) - drag_force(sc, s, (u - du).max(0.0))) / (u + du - (u - du).max(0.0))
    };
    Derived {
        fact: *s,
        mass,
        weight,
        terminal,
        slip_high,
        re_high: num::particle_re(s.d, slip_high, sc.nu),
        k0: slope(0.0),
        k_high: slope(slip_high),
        m_fluid: sc.rho_f * s.cell_eps * s.cell_volume / s.in_cell.max(1) as f64,
    }
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)))
}

/// Particle Reynolds numbers and fluid fractions against the drag law's range.
pub fn drag_range(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    let Some(word) = &sc.drag_word else { return vec![] };
    if d.is_empty() {
        return vec![];
    }
    let (re_lo, re_hi) = range(d.iter().map(|x| x.re_high));
    let (eps_lo, eps_hi) = range(d.iter().map(|x| x.fact.eps));
    let mut out = vec![];
    let Some(v) = &sc.drag_validity else {
        out.push(Finding::new("drag law range", Kind::Note, format!("Re_p up to {} (steady slip), eps {}..{}", fmt(re_hi), fmt(eps_lo), fmt(eps_hi)), if word == "MultiSphereDrag" { format!("{word}: no fitted range known (its coefficient file has no re_range; tandem calibrate writes one; the built-in sets were not fitted)") } else { format!("{word}: no published range known to tandem") }));
        return out;
    };
    let re_number = format!("Re_p {}..{} at the steady slip (terminal, or fluid speed / eps)", fmt(re_lo), fmt(re_hi));
    if re_hi > v.re.1 || re_lo < v.re.0 {
        out.push(Finding::new("drag law range", Kind::Warn, re_number, format!("outside {word}'s range Re {}..{} ({}): the law extrapolates there; pick a law made for these Re", fmt(v.re.0), fmt(v.re.1), v.source)));
    } else {
        out.push(Finding::new("drag law range", Kind::Fine, re_number, format!("within {word}'s range ({})", v.source)));
    }
    let eps_number = format!("eps {}..{} at the spheres (solid fraction up to {})", fmt(eps_lo), fmt(eps_hi), fmt(1.0 - eps_lo));
    if eps_lo < v.eps.0 || eps_hi > v.eps.1 + 1e-12 {
        out.push(Finding::new("drag law voidage", Kind::Warn, eps_number, format!("outside {word}'s range eps {}..{} ({}): {}", fmt(v.eps.0), fmt(v.eps.1), v.source, if eps_lo < v.eps.0 { "a dense region with a law without (enough) hindrance: use a dense-suspension law" } else { "a dilute region with a packed-bed law" })));
    } else {
        out.push(Finding::new("drag law voidage", Kind::Fine, eps_number, format!("within {word}'s range")));
    }
    out
}

/// The sphere with the most restrictive coupling: the largest spectral radius at the case's
/// interval and scheme.
fn worst(sc: &Scene, d: &[Derived]) -> Option<(Derived, Pair, f64)> {
    let h = sc.dt_cfd;
    d.iter()
        .filter(|x| x.k0.max(x.k_high) > 0.0)
        .map(|x| {
            let pair = Pair { m: x.mass, m_added: added_mass(sc, x), k: x.k0.max(x.k_high), m_fluid: x.m_fluid };
            (*x, pair, stability::spectral_radius(&pair, sc.scheme, h, sc.dt_dem.min(h)))
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

fn added_mass(sc: &Scene, x: &Derived) -> f64 {
    sc.effects.virtual_mass.map_or(0.0, |c| c * sc.rho_f * PI / 6.0 * x.fact.d.powi(3))
}

/// Coupling interval and DEM step against the particles' response time, per momentum scheme;
/// for a lone settling sphere the stepped fall itself (oscillation, t63).
pub fn coupling_interval(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    let Some((x, pair, rho)) = worst(sc, d) else { return vec![] };
    let h = sc.dt_cfd;
    let tau = x.tau();
    // largest_stable_interval answers its smallest scanned interval when even that is unstable
    let smallest_scanned = 1e-3 * pair.m / pair.k;
    let limits: Vec<String> = Scheme::ALL
        .iter()
        .map(|s| match stability::largest_stable_interval(&pair, *s, sc.dt_dem) {
            Some(l) if l <= smallest_scanned * (1.0 + 1e-9) => format!("{} none", s.word()),
            Some(l) => format!("{} < {} s", s.word(), fmt(l)),
            None => format!("{} any", s.word()),
        })
        .collect();
    let number = format!("h = {} s = {} tau_p (tau_p = {} s; spectral radius {:.3} with {})", fmt(h), fmt(h / tau), fmt(tau), rho, sc.scheme.word());
    let mut out = vec![];
    if rho >= 1.0 - 1e-9 && pair.m_added > pair.m {
        // The virtual mass force is formed from the slip change between two computes and held
        // over the interval: explicit in the particle's acceleration, it feeds back m_a / m of
        // each disturbance, so no interval is stable once the added mass outweighs the particle.
        out.push(Finding::new(
            "coupling interval",
            Kind::Unstable,
            format!("{number}; added mass {} kg > particle mass {} kg", fmt(pair.m_added), fmt(pair.m)),
            format!("unstable at any coupling interval: virtualMassForce acts explicitly (from the slip change between computes) and its added mass outweighs the particle (rho_p < Cvm rho_f); stable intervals: {}. tandem has no implicit added mass yet: without virtualMassForce the run is stable but its accelerations are too fast (by up to m_a / m)", limits.join(", ")),
        ));
    } else if rho >= 1.0 - 1e-9 {
        out.push(Finding::new("coupling interval", Kind::Unstable, number, format!("unstable with {}: the drag of each compute overshoots (a two-step oscillation that grows, or stays bounded where the drag law stiffens); largest stable intervals: {}", sc.scheme.word(), limits.join(", "))));
    } else {
        out.push(Finding::new("coupling interval", Kind::Fine, number, format!("stable; largest stable intervals: {}", limits.join(", "))));
    }
    // A lone sphere that falls freely (the fluid of its cell is much heavier): step its fall.
    if x.m_fluid > 10.0 * x.mass && x.terminal.is_some() && sc.drag.is_some() {
        let s = x.fact;
        let k = |v: f64| if v > 0.0 { drag_force(sc, &s, v) / v } else { x.k0 };
        // drag is odd in the slip: a particle lighter than the fluid rises as a heavy one falls
        let faller = Faller { weight: x.weight.abs(), mass: x.mass, m_added: added_mass(sc, &x), k: &k };
        // 40 response times hold the transient and the end state; a long run adds nothing
        let o = settling_map::compare(&faller, sc.scheme, h, sc.dt_dem, sc.end_time.min(40.0 * (x.mass + added_mass(sc, &x)) / x.k0));
        let vt = o.terminal;
        if !o.mean_end.is_finite() || o.swing > 0.01 * vt {
            out.push(Finding::new(
                "settling, stepped",
                Kind::Unstable,
                if o.mean_end.is_finite() { format!("a sphere from rest swings between {} and {} m/s (terminal {} m/s)", fmt(o.min_end), fmt(o.max_end), fmt(vt)) } else { format!("a sphere from rest diverges (terminal {} m/s)", fmt(vt)) },
                format!("with {} at h = {} s; {}", sc.scheme.word(), fmt(h), limits.join(", ")),
            ));
        } else {
            let err = o.t63_stepped / o.t63_continuous - 1.0;
            let n = format!("t63 {} s stepped vs {} s (h/tau_p = {})", fmt(o.t63_stepped), fmt(o.t63_continuous), fmt(h / tau));
            if err.abs() > TRANSIENT_TOL {
                out.push(Finding::new("transient", Kind::Warn, n, format!("the transient is {} off: each interval applies the drag of its start; use a shorter interval or momentum = \"implicit_particle\"", pct(err))));
            } else {
                out.push(Finding::new("transient", Kind::Fine, n, format!("{} off", pct(err))));
            }
        }
    }
    out
}

/// Density ratio: virtual mass, buoyancy, the fluid's acceleration force, Basset.
pub fn density_ratio(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    if d.is_empty() || sc.drag.is_none() {
        return vec![];
    }
    let ratio = d.iter().map(|x| sc.rho_f / x.fact.rho_p).fold(0.0, f64::max);
    let number = format!("rho_f / rho_p up to {}", fmt(ratio));
    let mut out = vec![];
    let cvm = sc.effects.virtual_mass.unwrap_or(0.5);
    let am = num::added_mass_share(cvm, ratio, 1.0);
    match (sc.effects.virtual_mass.is_some(), am > NEGLIGIBLE) {
        (false, true) => out.push(Finding::new("virtual mass", Kind::Missing, format!("{number}: added mass {} of the particle's", pct(am)), "add model = \"virtualMassForce\": the transient (acceleration, t63) needs it").effect("virtualMassForce")),
        (true, false) => out.push(Finding::new("virtual mass", Kind::Negligible, format!("{number}: added mass {} of the particle's", pct(am)), "virtualMassForce changes accelerations by less than 1 %: it may be pruned").effect("virtualMassForce")),
        (true, true) => out.push(Finding::new("virtual mass", Kind::Fine, format!("added mass {} of the particle's", pct(am)), "listed, and needed")),
        (false, false) => out.push(Finding::new("virtual mass", Kind::Fine, format!("added mass {} of the particle's", pct(am)), "not listed, rightly")),
    }
    if !sc.effects.archimedes && ratio > NEGLIGIBLE {
        out.push(Finding::new("buoyancy", Kind::Missing, number.to_string(), "no Archimedes: every particle is too heavy by rho_f / rho_p (tandemPisoFoam's pressure has no hydrostatic part)").effect("Archimedes"));
    }
    if sc.model_type == ModelType::B && ratio > 0.1 && sc.fluid_speed > 0.0 {
        out.push(Finding::new("fluid acceleration", Kind::Note, number.clone(), "model B gives the particles buoyancy only: in an accelerating flow the pressure-gradient force (~rho_f/rho_p of the fluid's acceleration) is left out; Bfull or A include it"));
    }
    let basset = num::basset_over_drag(ratio, 1.0);
    if basset > 0.1 {
        out.push(Finding::new("history force", Kind::Note, format!("Basset ~ {} of the drag at t = tau_p", pct(basset)), "tandem has no Basset force: accelerations (t63) are faster than in reality by up to that; steady states are unaffected"));
    }
    out
}

/// Cell size against particle size: the void-fraction model, lone spheres' eps, dense beds on
/// fine cells, clumps larger than a cell, the self-induced velocity.
pub fn cells(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    let mut out = vec![];
    if let Some(x) = d.iter().min_by(|a, b| (a.fact.cell / a.fact.d).total_cmp(&(b.fact.cell / b.fact.d))) {
        let ratio = x.fact.cell / x.fact.d;
        let number = format!("cells {}..{} m, smallest cell / d = {}", fmt(sc.cell_min), fmt(sc.cell_max), fmt(ratio));
        let (min_ratio, instead) = match sc.void_fraction.as_str() {
            "centre" => (3.0, "divided, trilinear or bigParticle"),
            "divided" | "trilinear" => (1.0, "bigParticle"),
            _ => (0.0, ""),
        };
        if ratio < min_ratio {
            out.push(Finding::new("void fraction model", Kind::Warn, number, format!("\"{}\" needs cells >= {} d: a sphere's volume jumps between cells as it moves; use {instead}", sc.void_fraction, fmt(min_ratio))));
        } else {
            out.push(Finding::new("void fraction model", Kind::Fine, number, format!("\"{}\" suits cells of {} d", sc.void_fraction, fmt(ratio))));
        }
        let lone = num::lone_sphere_eps(PI / 6.0 * x.fact.d.powi(3), x.fact.cell_volume);
        if lone < sc.eps_floor {
            out.push(Finding::new("void fraction floor", Kind::Warn, format!("one sphere alone in its cell leaves eps = {}", fmt(lone)), format!("below void_fraction.min = {}: the cell is clamped, its particle volume and drag misrepresented; use bigParticle", fmt(sc.eps_floor))));
        }
    }
    let dense = 1.0 - sc.eps_min_unclamped;
    let small = d.iter().filter(|x| x.fact.cell < 2.0 * x.fact.d).count();
    if dense > 0.3 && small > 0 {
        out.push(Finding::new(
            "dense bed on fine cells",
            Kind::Warn,
            format!("solid fraction up to {} in cells under 2 d ({} spheres)", fmt(dense), small),
            "the void fraction scatters from cell to cell (and with it Ksl): noisy pressure, eps clamped where a cell overfills, and ddt(eps) a source of instability; use cells of >= 2-3 d, or bigParticle",
        ));
    }
    if sc.clamped_cells > 0 {
        out.push(Finding::new("void fraction floor", Kind::Warn, format!("{} cells below void_fraction.min = {} at the start (eps {} before the bound)", sc.clamped_cells, fmt(sc.eps_floor), fmt(sc.eps_min_unclamped)), "the particles overfill these cells: their volume is not conserved there; coarser cells or bigParticle"));
    }
    for c in sc.clumps.iter().filter(|c| c.extent > c.cell).take(1) {
        let n = sc.clumps.iter().filter(|c| c.extent > c.cell).count();
        out.push(Finding::new(
            "clump larger than a cell",
            Kind::Warn,
            format!("{n} clump(s) of extent {} m in cells of {} m ({} cells across)", fmt(c.extent), fmt(c.cell), fmt(c.extent / c.cell)),
            "the fluid varies over the clump: a per-clump law sees it at the clump's spheres' cells; spread its volume (divided or bigParticle) and prefer a per-sphere law (MultiSphereDrag)",
        ));
    }
    out.extend(self_induced(sc, d));
    out
}

/// The sphere's own disturbance of the fluid it samples: estimated for a lone sphere falling at
/// its terminal velocity through cells of its size (the model of `self_induced/`).
fn self_induced(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    // the lone-sphere estimate: not for a sphere in a bed (its neighbours' feedback dominates)
    if sc.eps_min_unclamped < 0.9 {
        return vec![];
    }
    let Some(x) = d.iter().filter(|x| x.fact.in_cell == 1 && x.fact.cell_eps > 0.9 && x.terminal.is_some()).min_by(|a, b| (a.fact.cell / a.fact.d).total_cmp(&(b.fact.cell / b.fact.d))) else {
        return vec![];
    };
    let ratio = x.fact.cell / x.fact.d;
    if ratio > 30.0 {
        return vec![];
    }
    let vt = x.terminal.unwrap_or(0.0);
    let share = lone_disturbance(sc, x) / vt.max(1e-300);
    let number = format!("a lone sphere in cells of {} d: its own disturbance ~{} of its terminal velocity", fmt(ratio), pct(share));
    let f = if sc.self_induced {
        Finding::new("self-induced velocity", Kind::Fine, number, "corrected (coupling.self_induced)")
    } else if share > NEGLIGIBLE {
        Finding::new("self-induced velocity", Kind::Warn, number, "the sphere's drag sees its own wake: it falls faster by about that; set coupling.self_induced = \"transient_stokeslet\" (lone spheres) or coarser cells")
    } else {
        Finding::new("self-induced velocity", Kind::Fine, number, "small")
    };
    vec![f]
}

/// The disturbance (m/s) a sphere falling steadily at its terminal velocity along one axis of
/// cubic cells sees of its own feedback: the weight, given each step to the cell it is in.
fn lone_disturbance(sc: &Scene, x: &Derived) -> f64 {
    use crate::self_induced::{Cells, Deposit, Estimator, SourceCell};
    let (dx, h, vt) = (x.fact.cell, sc.dt_cfd, x.terminal.unwrap_or(0.0));
    let steps = 300usize;
    let cell_of = |k: usize| ((0.37 * dx - vt * h * k as f64) / dx).floor() as i64;
    let lo = cell_of(steps);
    let n_cells = (cell_of(0) - lo + 1) as usize;
    let centre: Vec<[f64; 3]> = (0..n_cells).map(|j| [0.0, (lo + j as i64) as f64 * dx, 0.0]).collect();
    let dims = vec![[dx; 3]; n_cells];
    let inv_mass = 1.0 / x.m_fluid.max(1e-300);
    let idx = |k: usize| (cell_of(k) - lo) as u32;
    let deposits: Vec<Deposit> = (0..steps).map(|k| Deposit { cells: vec![SourceCell { cell: idx(k), weight: 1.0, inv_mass }], impulse: [0.0, -x.weight * h, 0.0] }).collect();
    // Impulses along y, velocity read along y: the y-y kernel alone gives the same number.
    let mut e = Estimator::along(1);
    let cells = Cells { centre: &centre, dims: &dims };
    // average over the last cell crossing (the phase of the sphere within its cell matters)
    let per_cell = ((dx / (vt * h)).ceil() as usize).clamp(1, 100);
    let mut sum = 0.0;
    for k in steps - per_cell..steps {
        let hist = deposits[..k].iter().rev();
        sum += -e.velocity(&[(idx(k) as usize, 1.0)], hist, cells, sc.nu, h, sc.rho_f)[1];
    }
    sum / per_cell as f64
}

/// Shear and rotation: lift and viscous torque.
pub fn shear_and_spin(sc: &Scene, d: &[Derived]) -> Vec<Finding> {
    if d.is_empty() || sc.drag.is_none() {
        return vec![];
    }
    let mut out = vec![];
    let re_s = d.iter().map(|x| num::shear_re(x.fact.d, x.fact.vorticity, sc.nu)).fold(0.0, f64::max);
    let lift = num::saffman_over_drag(re_s);
    if !sc.fluid_known || (re_s == 0.0 && sc.fluid_speed > 0.0) {
        let f = Finding::new("shear lift", Kind::Note, "shear unknown before the flow develops", "run `tandem scene --probe` to measure the lift against the drag");
        out.push(if sc.effects.lift { f.effect("MeiLift") } else { f });
    } else {
        let number = format!("Re_shear up to {}: Saffman lift ~{} of the drag", fmt(re_s), pct(lift));
        out.push(match (sc.effects.lift, lift > NEGLIGIBLE) {
            (false, true) => Finding::new("shear lift", Kind::Missing, number, "add model = \"MeiLift\"").effect("MeiLift"),
            (true, false) => Finding::new("shear lift", Kind::Negligible, number, "MeiLift is below 1 % of the drag: it may be pruned").effect("MeiLift"),
            _ => Finding::new("shear lift", Kind::Fine, number, if sc.effects.lift { "listed, and needed" } else { "not listed, rightly" }),
        });
    }
    let re_r = d.iter().map(|x| num::rotation_re(x.fact.d, x.fact.spin, sc.nu)).fold(0.0, f64::max);
    let mu = sc.nu * sc.rho_f;
    let t_spin = d.iter().map(|x| num::spin_relaxation_time(x.fact.rho_p, x.fact.d, mu)).fold(f64::INFINITY, f64::min);
    let number = format!("Re_rotation up to {} at the start; the fluid stops a spin in {} s", fmt(re_r), fmt(t_spin));
    let spinning = re_r > 0.1 || sc.contact.is_some() && d.len() > 1;
    out.push(match (sc.effects.torque, spinning && t_spin < sc.end_time) {
        (true, false) if re_r == 0.0 && d.len() == 1 => Finding::new("viscous torque", Kind::Negligible, number, "a lone sphere that does not spin: viscousTorque does nothing here").effect("viscousTorque"),
        (false, true) if re_r > 0.1 => Finding::new("viscous torque", Kind::Missing, number, "the particles spin and the fluid would slow them within the run: add model = \"viscousTorque\"").effect("viscousTorque"),
        _ => Finding::new("viscous torque", Kind::Fine, number, if sc.effects.torque { "listed" } else { "not listed" }),
    });
    out
}

/// Stokes number, CFD Courant number, DEM step against the Rayleigh time.
/// `dc`: the clumps as volume-equivalent spheres (their speed counts in the Courant number).
pub fn time_scales(sc: &Scene, d: &[Derived], dc: &[Derived]) -> Vec<Finding> {
    let mut out = vec![];
    let u = sc.fluid_speed.max(d.iter().chain(dc).map(|x| x.slip_high).fold(0.0, f64::max));
    if let Some(x) = d.iter().min_by(|a, b| a.tau().total_cmp(&b.tau())) {
        let st = num::stokes_number(x.tau(), u, sc.domain);
        out.push(Finding::new("Stokes number", Kind::Note, format!("St = tau_p U / L = {} (U = {} m/s, L = {} m)", fmt(st), fmt(u), fmt(sc.domain)), if st < 0.1 { "the particles follow the flow" } else if st > 10.0 { "the particles cross the flow ballistically" } else { "the particles partly follow the flow" }));
    }
    let co = num::courant(u, sc.dt_cfd, sc.cell_min);
    let number = format!("Co = U dt_CFD / dx_min = {} (U = {} m/s)", fmt(co), fmt(u));
    out.push(if co > 1.0 {
        Finding::new("CFD Courant number", Kind::Warn, number, "above 1: PISO loses accuracy and may lose stability; shorten fluid.dt")
    } else {
        Finding::new("CFD Courant number", Kind::Fine, number, "below 1")
    });
    match sc.contact {
        Some((e, nu_p)) if !d.is_empty() || !sc.clumps.is_empty() => {
            let small = d.iter().map(|x| (x.fact.d, x.fact.rho_p)).chain(sc.clumps.iter().map(|c| (c.d_v / (c.spheres as f64).cbrt(), c.rho_p))).min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((dmin, rho)) = small {
                let tr = num::rayleigh_time(dmin / 2.0, rho, e, nu_p);
                let share = sc.dt_dem / tr;
                let number = format!("dt_DEM = {} s = {} of the Rayleigh time {} s", fmt(sc.dt_dem), pct(share), fmt(tr));
                let lone = d.len() + sc.clumps.len() <= 1;
                out.push(if share > 0.2 && lone {
                    Finding::new("DEM step", Kind::Note, number, "above 20 % of the Rayleigh time, but a lone particle has no contacts to resolve (a wall contact would be)")
                } else if share > 0.2 {
                    Finding::new("DEM step", Kind::Unstable, number, "above 20 % of the Rayleigh time: contacts are not resolved (overlaps, energy gain); shorten the DEM timestep")
                } else {
                    Finding::new("DEM step", Kind::Fine, number, "below 20 %")
                });
                // Impacts at the fastest speed the scene allows (the fluid's plus a terminal
                // velocity: a jet throws particles at each other): their Hertz contact time.
                let v_impact = sc.fluid_speed.max(d.iter().chain(dc).map(|x| x.slip_high).fold(0.0, f64::max));
                if v_impact > 0.0 && !lone {
                    let th = num::hertz_time(dmin / 2.0, rho, e, nu_p, v_impact);
                    let share = sc.dt_dem / th;
                    let number = format!("dt_DEM = {} of the Hertz contact time {} s at impacts of {} m/s", pct(share), fmt(th), fmt(v_impact));
                    out.push(if share > HERTZ_SHARE {
                        Finding::new("DEM step at impact speed", Kind::Unstable, number, "above 10 % of the contact time (LIGGGHTS' check/timestep/gran example threshold): fast impacts overlap too deep within one step (energy gain, particles through each other); shorten the DEM timestep")
                    } else {
                        Finding::new("DEM step at impact speed", Kind::Fine, number, "below 10 %")
                    });
                }
            }
        }
        _ => {}
    }
    out
}

/// Particle speed above which the coupled solution is taken as diverging: 10 x the fastest a
/// particle can move (fluid speed over eps + terminal velocity at eps = 1 + its speed at the
/// start): drag cannot take a particle beyond the fluid's speed plus its own terminal velocity.
pub fn speed_bound(sc: &Scene, d: &[Derived]) -> Option<f64> {
    sc.drag.as_ref()?;
    let eps_min = d.iter().map(|x| x.fact.eps).fold(1.0, f64::min).max(sc.eps_floor);
    let vt = d
        .iter()
        .filter_map(|x| {
            let s = SphereFact { eps: 1.0, ..x.fact };
            balance_speed(x.weight.abs(), &|u| drag_force(sc, &s, u))
        })
        .fold(0.0, f64::max);
    let v0 = d.iter().map(|x| x.fact.speed).chain(sc.clumps.iter().map(|c| c.speed)).fold(0.0, f64::max);
    let clump_free_fall = if sc.clumps.is_empty() { 0.0 } else { sc.g * sc.end_time };
    Some(10.0 * (sc.fluid_speed / eps_min + vt + v0 + clump_free_fall))
}

pub fn assess(sc: &Scene) -> SceneReport {
    let d = derive(sc);
    let mut numbers = vec![];
    if !d.is_empty() {
        let (dl, dh) = range(d.iter().map(|x| x.fact.d));
        let (rl, rh) = range(d.iter().map(|x| x.fact.rho_p));
        numbers.push(format!("particles: {} sphere(s), d {}..{} m, rho_p {}..{} kg/m^3", d.len(), fmt(dl), fmt(dh), fmt(rl), fmt(rh)));
        let (tl, th) = range(d.iter().map(|x| x.tau()));
        numbers.push(format!("response time tau_p = m / (dF/dslip): {}..{} s; coupling interval {} s, DEM step {} s ({})", fmt(tl), fmt(th), fmt(sc.dt_cfd), fmt(sc.dt_dem), sc.scheme.word()));
        if let Some(vt) = d.iter().filter_map(|x| x.terminal).reduce(f64::max) {
            numbers.push(format!("terminal slip at each sphere's eps: up to {} m/s; fluid speed set by the case: {} m/s", fmt(vt), fmt(sc.fluid_speed)));
        }
    }
    let dc = derive_clumps(sc);
    if !sc.clumps.is_empty() {
        let c = &sc.clumps[0];
        numbers.push(format!("clumps: {} of {} spheres, d_v {} m, extent {} m", sc.clumps.len(), c.spheres, fmt(c.d_v), fmt(c.extent)));
        let (tl, th) = range(dc.iter().map(|x| x.tau()));
        numbers.push(format!("clump response time as volume-equivalent spheres on the standard drag curve: {}..{} s (a clump's own drag is higher by its shape factor, its tau_p shorter)", fmt(tl), fmt(th)));
    }
    numbers.push(format!("fluid: rho {} kg/m^3, nu {} m^2/s; drag {}; model {:?}; void fraction {}", fmt(sc.rho_f), fmt(sc.nu), sc.drag_word.as_deref().unwrap_or("none"), sc.model_type, sc.void_fraction));
    let mut findings = vec![];
    findings.extend(drag_range(sc, &d));
    findings.extend(coupling_interval(sc, &d));
    findings.extend(density_ratio(sc, &d));
    findings.extend(clump_rules(sc, &dc));
    findings.extend(cells(sc, &d));
    findings.extend(shear_and_spin(sc, &d));
    findings.extend(time_scales(sc, &d, &dc));
    SceneReport { case: sc.name.clone(), numbers, findings, speed_bound: speed_bound(sc, &d), unknown: sc.unknown.clone() }
}
