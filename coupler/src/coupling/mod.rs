// SPDX-License-Identifier: GPL-3.0-or-later
//! One coupling step's Rust work, as a pipeline of stages, each its own module and timer:
//!
//!   locate -> void fraction -> fluid at particles -> drag -> other forces -> exchange
//!
//! Only what the case lists is computed, and only the arrays it needs are put in the channels.
//! The physics lives in `mesh`, `voidfraction`, `drag`, `forces` and `clumps`; the stages wire it
//! to the channel rows. Which stages exist and which implementation runs (e.g. a sphere law or a
//! clump law for the drag) is decided once, in [`Coupling::new`], not in every step.

mod clump_stage;
mod decomposed;
mod drag_stage;
mod exchange_stage;
mod fluid_at;
mod other_forces;
mod saved;
mod self_induced_stage;
mod state;
mod timing;

pub use state::{ClumpState, FluidState, Particles};
pub use timing::StageTimes;

use crate::case::{CaseSpec, Momentum};
use crate::clumps::bookkeeping::{Book, ClumpKind, ClumpRows, SphereRows};
use crate::forces::ForceContext;
use crate::mesh::{CellLocator, PolyMesh};
use crate::models::{self, ForceModel};
use crate::rows::RowMatch;
use crate::voidfraction::{self, SphereCellMap, Spheres, VoidFractionFields, VoidFractionModel};
use clump_stage::ClumpStage;
use drag_stage::{DragInputs, DragOutput, DragStage, SphereDrag};
use exchange_stage::{ExchangeStage, ParticleSide};
use fluid_at::FluidAt;
use other_forces::{ForceSinks, OtherForces};
use self_induced_stage::SelfInducedStage;
use state::{write_f64, write_vec3};
use tandem_channel::{ArrayId, Segment};
use timing::timed;

#[derive(Debug, thiserror::Error)]
pub enum CouplingError {
    #[error("force model: {0}")]
    Model(String),
    #[error("void fraction: {0}")]
    VoidFraction(#[from] voidfraction::VoidFractionError),
    #[error("forces: {0}")]
    Force(#[from] crate::forces::ForceError),
    #[error("{0}")]
    Gravity(String),
    #[error("clumps: {0}")]
    Clumps(#[from] crate::clumps::bookkeeping::BookError),
}

/// What a case with clumps adds to the coupling step.
pub struct ClumpSetup {
    /// `kinds[t - 1]`: the template of LIGGGHTS multisphere type t.
    pub kinds: Vec<ClumpKind>,
    /// Directions per cube-face edge of the shading tables.
    pub shading_resolution: usize,
    /// Where relative paths in clump-law parameters (a coefficient file) start: the case's
    /// directory.
    pub base_dir: std::path::PathBuf,
}

/// Per-step diagnostics.
#[derive(Debug, Default, Clone, Copy)]
pub struct StepStats {
    pub outside_mesh: usize,
    pub eps_min: f64,
    pub eps_mean: f64,
    /// Smallest eps before the lower bound was applied (what the particles really fill).
    pub eps_min_unclamped: f64,
    /// Cells whose eps was raised to the lower bound.
    pub clamped: usize,
    /// Cells whose Ksl was capped at `coupling.ksl_limit` or switched off below
    /// `coupling.min_solid_fraction` (that part of the drag went to the explicit source).
    pub ksl_limited: usize,
}

/// One step's force budget summed over the spheres (|F| of each sphere added), N.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceMagnitudes {
    /// Per listed non-drag force, in [`Coupling::other_force_words`] order.
    pub others: Vec<f64>,
    pub drag: f64,
    /// The particles' weight m |g| (without buoyancy).
    pub weight: f64,
}

pub struct Coupling {
    mesh: PolyMesh,
    locator: CellLocator,
    void_fraction: Box<dyn VoidFractionModel>,
    /// Present in a case with clumps: which spheres form which clump, each step.
    book: Option<Book>,
    fluid_at: FluidAt,
    /// `coupling.self_induced`: the drag of a lone sphere sees the fluid without its own
    /// disturbance (part of the fluid-at-particles stage).
    self_induced: Option<SelfInducedStage>,
    /// The eps each sphere's drag sees (the void fraction's, or 1 for a corrected lone sphere).
    drag_eps: Vec<f64>,
    drag: Option<Box<dyn DragStage>>,
    others: OtherForces,
    /// The case-file word of each of `others`' forces, in the same order.
    other_words: Vec<String>,
    exchange: ExchangeStage,
    /// Coupling interval (CFD time step), s; set by the scheduler once the fluid has said it.
    dt: f64,
    gravity: [f64; 3],
    rho: f64,
    // per sphere, reused between steps
    cell: Vec<Option<usize>>,
    /// This step's rows -> the last step's, by sphere id (for the cell hints).
    rows: RowMatch,
    /// The hints in this step's row order, when the rows were reordered (scratch).
    hints: Vec<Option<usize>>,
    map: SphereCellMap,
    vf: VoidFractionFields,
    rho_at: Vec<f64>,
    drag_out: DragOutput,
    /// Total fluid force on each sphere, N.
    force: Vec<[f64; 3]>,
    /// The force without the drag (momentum = "implicit_particle": the DEM integrates the drag).
    nondrag_force: Vec<[f64; 3]>,
    /// Forces whose reaction goes to the fluid explicitly in the implicit schemes, N.
    reacting: Vec<[f64; 3]>,
    torque: Vec<[f64; 3]>,
    times: StageTimes,
}

impl Coupling {
    /// The coupling step of a case of spheres.
    pub fn new(spec: &CaseSpec, mesh: PolyMesh, gravity: [f64; 3]) -> Result<Coupling, CouplingError> {
        Coupling::build(spec, mesh, gravity, None)
    }

    /// The coupling step of a case with clumps.
    pub fn with_clumps(spec: &CaseSpec, mesh: PolyMesh, gravity: [f64; 3], clumps: ClumpSetup) -> Result<Coupling, CouplingError> {
        Coupling::build(spec, mesh, gravity, Some(clumps))
    }

    fn build(spec: &CaseSpec, mesh: PolyMesh, gravity: [f64; 3], clumps: Option<ClumpSetup>) -> Result<Coupling, CouplingError> {
        let void_fraction = voidfraction::by_name(&spec.void_fraction.model, spec.void_fraction.min)?;
        let model_type = spec.coupling.model_type;
        let mut sphere_law = None;
        let mut clump_law = None;
        let mut forces = vec![];
        let mut other_words = vec![];
        for f in &spec.forces {
            match models::resolve(f).map_err(CouplingError::Model)? {
                ForceModel::Drag { law: name, params, .. } => {
                    sphere_law = Some(models::build_drag(&name, model_type, &params).map_err(|e| CouplingError::Model(e.to_string()))?)
                }
                ForceModel::ClumpDrag { word, params } => {
                    let Some(c) = &clumps else {
                        return Err(CouplingError::Model(format!("{word} is a clump drag law; the case has no clumps")));
                    };
                    clump_law = Some(models::build_clump_drag(word, model_type, &params, &c.base_dir).map_err(|e| CouplingError::Model(e.to_string()))?)
                }
                other => {
                    if let Some(force) = models::build_force(&other, model_type) {
                        forces.push(force);
                        other_words.push(f.model.clone());
                    }
                }
            }
        }
        let has_drag = sphere_law.is_some() || clump_law.is_some();
        let mut others = OtherForces::new(forces);
        if spec.output.monitors.contains(&crate::case::Monitor::ForceMagnitudes) {
            others.measure();
        }
        let exchange = ExchangeStage::new(spec.coupling.momentum, spec.coupling.ksl_limit, spec.coupling.min_solid_fraction)?;
        let fluid_at = FluidAt::new(&mesh, spec.coupling.interpolation, others.needs, has_drag, spec.fluid.rho);
        let self_induced = match spec.coupling.self_induced {
            crate::case::SelfInduced::Off => None,
            crate::case::SelfInduced::TransientStokeslet if has_drag && clumps.is_none() => Some(SelfInducedStage::new(&mesh, spec.coupling.momentum, spec.fluid.rho)),
            crate::case::SelfInduced::TransientStokeslet => {
                return Err(CouplingError::Model("coupling.self_induced needs a sphere drag law and no clumps".into()));
            }
        };
        // A corrected velocity differs from what the implicit term sees: the rest goes explicit.
        let reconstructs = fluid_at.reconstructs() || self_induced.is_some();
        let resolution = clumps.as_ref().map_or(0, |c| c.shading_resolution);
        let book = clumps.map(|c| Book::new(c.kinds));
        let drag: Option<Box<dyn DragStage>> = match (sphere_law, clump_law, &book) {
            (_, Some(law), Some(book)) => Some(Box::new(ClumpStage::new(law, book, resolution, reconstructs))),
            (Some(law), _, _) => Some(Box::new(SphereDrag { law, reconstructs })),
            _ => None,
        };
        let mut vf = VoidFractionFields::default();
        vf.resize(mesh.n_cells(), 0);
        vf.eps.iter_mut().for_each(|e| *e = 1.0);
        Ok(Coupling {
            locator: CellLocator::new(&mesh),
            void_fraction,
            book,
            fluid_at,
            self_induced,
            drag_eps: vec![],
            drag,
            others,
            other_words,
            exchange,
            dt: 0.0,
            gravity,
            rho: spec.fluid.rho,
            cell: vec![],
            rows: RowMatch::default(),
            hints: vec![],
            map: SphereCellMap::default(),
            vf,
            rho_at: vec![],
            drag_out: DragOutput::default(),
            force: vec![],
            nondrag_force: vec![],
            reacting: vec![],
            torque: vec![],
            times: StageTimes::default(),
            mesh,
        })
    }

    pub fn n_cells(&self) -> usize {
        self.mesh.n_cells()
    }

    pub fn mesh(&self) -> &PolyMesh {
        &self.mesh
    }

    /// Sets the coupling interval (the CFD time step, s) that rate-based forces (virtual mass)
    /// divide by; the scheduler calls it once the fluid solver has reported its deltaT.
    pub fn set_coupling_dt(&mut self, dt: f64) {
        self.dt = dt;
    }

    /// Wall time spent in each stage so far.
    pub fn stage_times(&self) -> StageTimes {
        self.times
    }

    fn momentum(&self) -> Momentum {
        self.exchange.momentum
    }

    fn drag_has_remainder(&self) -> bool {
        self.drag.as_ref().is_some_and(|d| d.has_remainder())
    }

    fn has_reacting(&self) -> bool {
        self.others.has_reacting() || self.drag_has_remainder()
    }

    fn has_torque(&self) -> bool {
        self.others.has_torque() || self.drag.as_ref().is_some_and(|d| d.has_torque())
    }

    /// Whether any listed effect reads the fluid (else the CFD need not run at all).
    pub fn needs_fluid(&self) -> bool {
        let n = self.others.needs;
        self.drag.is_some() || n.u || n.nu || n.grad_p || n.div_tau || n.vorticity || n.slip_old
    }

    fn fluid_coupled(&self) -> bool {
        self.drag.is_some() || self.has_reacting()
    }

    fn drag_on_dem_side(&self) -> bool {
        self.drag.is_some() && self.momentum() == Momentum::ImplicitParticle
    }

    /// Arrays in the fluid channel: only what the listed effects exchange (the solver computes
    /// an output only when its array is present).
    pub fn fluid_arrays(&self) -> Vec<ArrayId> {
        let needs = self.others.needs;
        let mut a = vec![ArrayId::U, ArrayId::PKinematic, ArrayId::VoidFraction];
        if needs.grad_p {
            a.push(ArrayId::GradPKinematic);
        }
        if needs.div_tau {
            a.push(ArrayId::DivTauKinematic);
        }
        if self.drag.is_some() || needs.nu {
            a.push(ArrayId::Nu);
        }
        if self.drag.is_some() {
            match self.momentum() {
                Momentum::Implicit | Momentum::ImplicitParticle => a.extend([ArrayId::Ksl, ArrayId::Us]),
                Momentum::Explicit => a.push(ArrayId::FExplicit),
            }
        }
        if (self.has_reacting() || self.exchange.can_limit(self.drag.is_some())) && !a.contains(&ArrayId::FExplicit) {
            a.push(ArrayId::FExplicit);
        }
        a
    }

    /// Arrays in the DEM channel; Omega and Torque only when a torque model is listed; the
    /// drag coefficient and fluid velocity with momentum = "implicit_particle" and a drag law
    /// (Force then carries every other force).
    pub fn dem_arrays(&self) -> Vec<ArrayId> {
        // Mass: the scene reads the particles' density from the first state.
        let mut a = vec![ArrayId::Id, ArrayId::Radius, ArrayId::Mass, ArrayId::X, ArrayId::V, ArrayId::Force];
        if self.book.is_some() {
            a.push(ArrayId::Molecule);
            a.extend(ArrayId::CLUMP);
        }
        if self.has_torque() {
            a.extend([ArrayId::Omega, ArrayId::Torque]);
        }
        if self.drag_on_dem_side() {
            a.extend([ArrayId::DragCoefficient, ArrayId::FluidVelocity]);
        }
        a
    }

    /// The fluid torque on each sphere from the last compute, N m (empty without a torque model).
    pub fn particle_torques(&self) -> &[[f64; 3]] {
        &self.torque
    }

    /// The fluid force on each sphere from the last compute, N.
    pub fn particle_forces(&self) -> &[[f64; 3]] {
        &self.force
    }

    /// The case-file words of the listed forces other than the drag, in case-file order.
    pub fn other_force_words(&self) -> &[String] {
        &self.other_words
    }

    /// What the last compute measured (only with the `force_magnitudes` monitor): per listed
    /// non-drag force, the drag and the weight, each summed over the spheres as |F|, N.
    pub fn force_magnitudes(&self, p: &Particles) -> Option<ForceMagnitudes> {
        let others = self.others.magnitudes()?.to_vec();
        let norm = |f: &[f64; 3]| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
        let drag = self.drag_out.force.iter().map(norm).sum();
        // A clump's spheres each hold the whole clump's mass (LIGGGHTS): count the clumps'
        // masses once and the free spheres' own.
        let free: f64 = p.mass.iter().enumerate().filter(|(i, _)| p.molecule.get(*i).map_or(true, |m| *m < 0)).map(|(_, m)| m).sum();
        let weight = (free + p.clumps.mass.iter().sum::<f64>()) * norm(&self.gravity);
        Some(ForceMagnitudes { others, drag, weight })
    }

    pub fn voidfraction(&self) -> &[f64] {
        &self.vf.eps
    }

    pub fn compute(&mut self, p: &Particles, f: &FluidState) -> Result<StepStats, CouplingError> {
        let n = p.len();
        if let Some(book) = self.book.as_mut() {
            let c = &p.clumps;
            let rows = ClumpRows { tag: &c.tag, kind: &c.kind, xcm: &c.xcm, vcm: &c.vcm, omega: &c.omega, quat: &c.quat };
            timed(&mut self.times.clumps, || book.update(SphereRows { id: &p.id, molecule: &p.molecule, x: &p.x }, rows))?;
        }
        let volume_scale = self.book.as_ref().map(|b| &b.volume_scale[..]);
        let spheres = Spheres { x: &p.x, v: &p.v, r: &p.radius, volume_scale, id: Some(&p.id) };
        let (has_torque, drag_torque) = (self.has_torque(), self.drag.as_ref().is_some_and(|d| d.has_torque()));
        let remainder_to_fluid = self.momentum() != Momentum::Explicit && self.drag_has_remainder();
        let t = &mut self.times;

        // Previous cells are the hints, followed by sphere id when LIGGGHTS has re-sorted its
        // rows (a wrong hint is only slower, never wrong). Each point's cell is found
        // independently: rayon gives the serial answer.
        self.rows.update(Some(&p.id), n);
        if self.rows.reordered() {
            self.rows.carry(&self.cell, None, &mut self.hints);
            std::mem::swap(&mut self.cell, &mut self.hints);
        }
        self.cell.resize(n, None);
        let outside = timed(&mut t.locate, || self.locator.par_locate_many(&p.x, &mut self.cell));
        spheres.check()?;

        // Two pairs of stages that do not read each other's output run side by side (rayon::join:
        // in turn on one thread), so that a thread left idle by one's serial part or uneven split
        // takes the other: the points' cells beside the per-cell gradients of U (both need only
        // the centre cells), then the cells' eps beside the fluid values at each sphere (both
        // need only the points' cells). Each stage's time is its own wall time.
        let has_drag = self.drag.is_some();
        let (mesh, locator, cell, model) = (&self.mesh, &self.locator, &self.cell[..], &*self.void_fraction);
        let (map, vf, fluid_at) = (&mut self.map, &mut self.vf, &mut self.fluid_at);
        let (t_vf, t_fluid) = (&mut t.void_fraction, &mut t.fluid_at_particles);
        let ((), prepared) = rayon::join(
            || timed(t_vf, || model.distribute(mesh, locator, &spheres, cell, map)),
            || match has_drag {
                true => timed(t_fluid, || fluid_at.prepare(mesh, f, cell)),
                false => Ok(()),
            },
        );
        prepared?;
        let needs = self.others.needs;
        let (report, at_spheres) = rayon::join(
            || timed(t_vf, || voidfraction::accumulate(mesh, &spheres, map, model.eps_min(), vf)),
            || {
                timed(t_fluid, || {
                    if has_drag {
                        fluid_at.for_drag(mesh, f, &p.x, cell, map)?;
                    }
                    fluid_at.for_forces(mesh, needs, f, &p.id, cell)
                })
            },
        );
        let report = report?;
        at_spheres?;

        self.drag_out.reset(n, drag_torque);
        if let Some(drag) = self.drag.as_mut() {
            let sphere_eps = match self.self_induced.as_mut() {
                Some(si) => {
                    let (fluid_at, drag_eps, vf, map, dt) = (&mut self.fluid_at, &mut self.drag_eps, &self.vf, &self.map, self.dt);
                    timed(&mut t.fluid_at_particles, || si.correct(&p.id, &spheres, map, vf, &f.u, dt, fluid_at, drag_eps));
                    &self.drag_eps[..]
                }
                None => &self.vf.sphere_eps[..],
            };
            let inp = DragInputs { spheres, cells: &self.cell, sphere_eps, fluid: &self.fluid_at, rho: self.rho, clumps: self.book.as_ref() };
            timed(&mut t.drag, || drag.compute(&inp, &mut self.drag_out))?;
        }

        self.force.clear();
        self.force.resize(n, [0.0; 3]);
        self.reacting.clear();
        self.reacting.resize(n, [0.0; 3]);
        if remainder_to_fluid {
            // The implicit term gives the fluid K (u_cells - v); the rest of the drag reaches it
            // explicitly.
            self.reacting.copy_from_slice(&self.drag_out.remainder);
        }
        self.torque.clear();
        if has_torque {
            self.torque.resize(n, [0.0; 3]);
        }
        self.rho_at.clear();
        self.rho_at.resize(n, self.rho);
        let base = ForceContext { dt: self.dt, ..ForceContext::new(spheres, &self.cell, &self.rho_at, &self.vf.sphere_eps, self.gravity) };
        let sinks = ForceSinks { force: &mut self.force, reacting: &mut self.reacting, torque: &mut self.torque };
        timed(&mut t.forces, || self.others.apply(base, &self.fluid_at.at, &p.omega, sinks))?;
        if needs.slip_old {
            self.fluid_at.remember_slip(&p.id, &self.cell, &p.v);
        }

        // The non-drag forces are in `force` so far: keep them apart for a DEM that integrates
        // the drag itself, then add the drag (and its torques).
        self.nondrag_force.clear();
        if self.drag_on_dem_side() {
            self.nondrag_force.extend_from_slice(&self.force);
        }
        for (total, d) in self.force.iter_mut().zip(&self.drag_out.force) {
            for k in 0..3 {
                total[k] += d[k];
            }
        }
        for (total, d) in self.torque.iter_mut().zip(&self.drag_out.torque) {
            for k in 0..3 {
                total[k] += d[k];
            }
        }

        let mut ksl_limited = 0;
        if self.fluid_coupled() {
            let reacting: &[[f64; 3]] = if self.has_reacting() { &self.reacting } else { &[] };
            let side = ParticleSide { k: &self.drag_out.k, v: &p.v, drag: &self.drag_out.force, reacting };
            let has_drag = self.drag.is_some();
            ksl_limited = timed(&mut self.times.exchange, || self.exchange.form(&self.mesh, &self.map, side, &self.vf.eps, &f.u, has_drag))?;
        }
        if let Some(si) = self.self_induced.as_mut() {
            si.record(&self.mesh, &p.id, &self.map, &self.vf, &self.drag_out.k, &p.v, &self.drag_out.force, &self.reacting);
        }
        let vols = self.mesh.cell_volumes();
        let (mut eps_min, mut eps_sum, mut vol_sum) = (1.0f64, 0.0, 0.0);
        for (e, v) in self.vf.eps.iter().zip(vols) {
            eps_min = eps_min.min(*e);
            eps_sum += e * v;
            vol_sum += v;
        }
        Ok(StepStats { outside_mesh: outside, eps_min, eps_mean: eps_sum / vol_sum, eps_min_unclamped: report.min_eps_unclamped, clamped: report.clamped_cells, ksl_limited })
    }

    /// Force (and, with momentum = "implicit_particle", the drag coefficient, the fluid velocity
    /// at each sphere and Force without the drag, which LIGGGHTS integrates itself) and Torque.
    pub fn write_dem(&self, seg: &mut Segment) {
        self.write_dem_rows(seg, 0..self.force.len());
    }

    /// As [`Coupling::write_dem`] for the spheres `rows` of the last compute, into rows 0.. of
    /// `seg` (one DEM rank's channel).
    pub fn write_dem_rows(&self, seg: &mut Segment, rows: std::ops::Range<usize>) {
        if self.drag_on_dem_side() {
            write_vec3(seg, ArrayId::Force, clip(&self.nondrag_force, &rows));
            write_f64(seg, ArrayId::DragCoefficient, clip(&self.drag_out.k, &rows));
            write_vec3(seg, ArrayId::FluidVelocity, clip(&self.fluid_at.uf, &rows));
        } else {
            write_vec3(seg, ArrayId::Force, clip(&self.force, &rows));
        }
        write_vec3(seg, ArrayId::Torque, clip(&self.torque, &rows));
    }

    pub fn write_fluid(&self, seg: &mut Segment) {
        write_f64(seg, ArrayId::VoidFraction, &self.vf.eps);
        write_f64(seg, ArrayId::Ksl, &self.exchange.fields.ksl);
        write_vec3(seg, ArrayId::Us, &self.exchange.fields.us);
        write_vec3(seg, ArrayId::FExplicit, &self.exchange.fields.f_explicit);
    }
}

/// `v[rows]`, cut to what `v` has (an array the case does not fill is empty).
fn clip<'a, T>(v: &'a [T], rows: &std::ops::Range<usize>) -> &'a [T] {
    &v[rows.start.min(v.len())..rows.end.min(v.len())]
}

pub use voidfraction::sphere_volume;

/// Gravity from the fluid case's constant/g (`value ( gx gy gz );`).
pub fn read_gravity(case: &std::path::Path) -> Result<[f64; 3], CouplingError> {
    let path = case.join("constant/g");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| CouplingError::Gravity(format!("{}: cannot read: {e}", path.display())))?;
    let bad = || CouplingError::Gravity(format!("{}: key 'value': expected a vector like ( 0 -9.81 0 )", path.display()));
    let line = text.lines().find(|l| l.trim_start().starts_with("value")).ok_or_else(bad)?;
    let inner = line.split('(').nth(1).and_then(|r| r.split(')').next()).ok_or_else(bad)?;
    let v: Vec<f64> = inner.split_whitespace().map(|t| t.parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    if v.len() != 3 {
        return Err(bad());
    }
    Ok([v[0], v[1], v[2]])
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_clumps;
