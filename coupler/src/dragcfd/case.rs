// SPDX-License-Identifier: GPL-3.0-or-later
//! One fixed-particle drag case: write it, mesh it (blockMesh, snappyHexMesh), solve it
//! (simpleFoam, or pimpleFoam and a time average) and read the forces: Cd, lift and torque of
//! the clump, drag of each sphere.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use nalgebra::Vector3;

use super::body::{place, sphere_patch, stl, Orientation, PlacedBody};
use super::dicts::{case_files, transient_end, FORCES_PREFIX, U_INF};
use super::foam::{self, FoamError};
use super::settings::{CaseSettings, FlowSolver, MeshPlan};
use super::shape::ShapeSpec;
use crate::clumps::ClumpProperties;
use crate::drag::Clift;

/// What to compute.
#[derive(Debug, Clone)]
pub struct CaseSpec {
    pub shape: ShapeSpec,
    pub orientation: Orientation,
    /// Reynolds number on the volume-equivalent diameter d_v and the inflow speed.
    pub re: f64,
    pub settings: CaseSettings,
}

impl CaseSpec {
    /// The case directory's name, e.g. `chain2-xz-re10`.
    pub fn name(&self) -> String {
        let o: String = self.orientation.label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
        format!("{}-{o}-re{}", self.shape.tag, self.re)
    }
}

/// What a case gave. Vectors are in the template frame (the flow direction is the
/// orientation's); coefficients use d_v: A = pi/4 d_v^2, torque about the centroid over
/// 1/2 rho U^2 A d_v.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub cd: f64,
    /// Force coefficient normal to the flow (lift), template frame.
    pub lift: [f64; 3],
    pub torque: [f64; 3],
    /// Per sphere: drag (along the flow) over 1/2 rho U^2 pi/4 d_s^2 (the sphere's own area).
    pub sphere_cd: Vec<f64>,
    /// Share of the drag from the viscous stresses.
    pub viscous_share: f64,
    pub cells: u64,
    pub iterations: u64,
    /// Whether Cd settled: steady, the run stopped before the iteration limit; transient, the
    /// two halves of the averaging window agree ([`super::TransientSettings::tolerance`]).
    pub converged: bool,
    /// Transient only: Cd averaged over the first and the second half of the averaging window.
    pub cd_halves: Option<[f64; 2]>,
    pub mesh_seconds: f64,
    pub solve_seconds: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error("{}: patch {patch} has no faces after snappyHexMesh: the mesh missed the particle (background cells too coarse?); see log.snappyHexMesh", dir.display())]
    EmptyPatch { dir: PathBuf, patch: String },
    #[error("{}: patch {patch} is missing from the mesh; see log.snappyHexMesh", dir.display())]
    MissingPatch { dir: PathBuf, patch: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CaseError + '_ {
    move |source| CaseError::Foam(FoamError::Io { path: path.into(), source })
}

/// Writes the case into `dir` (created; an old one is removed first).
pub fn write_case(spec: &CaseSpec, dir: &Path) -> Result<(PlacedBody, MeshPlan), CaseError> {
    let props = ClumpProperties::of(&spec.shape.template);
    let body = place(&spec.shape.template, &props, &spec.orientation.dir);
    let plan = MeshPlan::new(&spec.settings, body.extent, spec.re);
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(io(dir))?;
    }
    for sub in ["system", "constant/triSurface", "0"] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).map_err(io(&d))?;
    }
    // Facets at most half a surface cell: snapping then follows the sphere, not the facets.
    let facet = 0.5 / f64::from(spec.settings.cells_per_diameter);
    let stl_path = dir.join("constant/triSurface/particle.stl");
    std::fs::write(&stl_path, stl(&body, facet)).map_err(io(&stl_path))?;
    for (rel, text) in case_files(&body, &plan, &spec.settings, spec.re, Clift::cd(spec.re)) {
        let p = dir.join(rel);
        std::fs::write(&p, text).map_err(io(&p))?;
    }
    Ok((body, plan))
}

/// Writes, meshes and solves the case in `dir`.
pub fn run_case(spec: &CaseSpec, dir: &Path) -> Result<CaseResult, CaseError> {
    let (body, _plan) = write_case(spec, dir)?;
    let t0 = Instant::now();
    foam::run("blockMesh", dir, &[])?;
    foam::run("snappyHexMesh", dir, &["-overwrite"])?;
    let faces = foam::patch_faces(dir)?;
    for i in 0..body.centres.len() {
        let patch = sphere_patch(i);
        match faces.iter().find(|(n, _)| *n == patch) {
            None => return Err(CaseError::MissingPatch { dir: dir.into(), patch }),
            Some((_, 0)) => return Err(CaseError::EmptyPatch { dir: dir.into(), patch }),
            Some(_) => {}
        }
    }
    let cells = foam::cell_count(dir)?;
    let mesh_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    foam::run(spec.settings.solver.application(), dir, &[])?;
    let solve_seconds = t1.elapsed().as_secs_f64();
    let mut r = read_result(spec, &body, dir)?;
    r.cells = cells;
    r.mesh_seconds = mesh_seconds;
    r.solve_seconds = solve_seconds;
    Ok(r)
}

/// Reads the forces of a solved case (cells and timings left 0): steady, the last iteration's;
/// transient, their time average over the averaging window.
pub fn read_result(spec: &CaseSpec, body: &PlacedBody, dir: &Path) -> Result<CaseResult, CaseError> {
    let q = 0.5 * U_INF * U_INF;
    let area = 0.25 * PI * body.d_v * body.d_v;
    let window = match spec.settings.solver {
        FlowSolver::SteadyLaminar => None,
        FlowSolver::TransientLaminar => {
            let end = transient_end(body, &spec.settings);
            Some((spec.settings.transient.average_from * end, end))
        }
    };
    // Transient: the rows' time average over (from, to] (steady runs take the last row).
    let average = |path: &Path, rows: &[foam::ForceRow], from: f64, to: f64| -> Result<foam::ForceRow, CaseError> {
        foam::time_average(rows, from, to)
            .ok_or_else(|| CaseError::Foam(FoamError::Output { path: path.into(), msg: format!("no time step between t = {from} and {to}: did the run end early?") }))
    };
    let mut force = Vector3::zeros();
    let mut moment = Vector3::zeros();
    let mut viscous = 0.0;
    let mut sphere_cd = Vec::new();
    let mut iterations = 0.0f64;
    let mut halves = [0.0; 2];
    for (i, r) in body.radii.iter().enumerate() {
        let object = format!("{FORCES_PREFIX}{}", sphere_patch(i));
        let force_file = foam::post_file(dir, &object, "force.dat");
        let moment_file = foam::post_file(dir, &object, "moment.dat");
        let (f, m) = match window {
            None => {
                let f = foam::last_force_row(&force_file)?;
                iterations = iterations.max(f.iteration);
                (f, foam::last_force_row(&moment_file)?)
            }
            Some((from, to)) => {
                let rows = foam::force_rows(&force_file)?;
                iterations = iterations.max(rows.len() as f64);
                let mid = 0.5 * (from + to);
                halves[0] += average(&force_file, &rows, from, mid)?.total[0];
                halves[1] += average(&force_file, &rows, mid, to)?.total[0];
                (average(&force_file, &rows, from, to)?, average(&moment_file, &foam::force_rows(&moment_file)?, from, to)?)
            }
        };
        force += Vector3::from(f.total);
        moment += Vector3::from(m.total);
        viscous += f.viscous[0];
        sphere_cd.push(f.total[0] / (q * PI * r * r));
    }
    let back = body.rotation.inverse();
    let lift = back * (Vector3::new(0.0, force.y, force.z) / (q * area));
    let torque = back * (moment / (q * area * body.d_v));
    let iterations = iterations.round() as u64;
    let cd = force.x / (q * area);
    let cd_halves = window.map(|_| halves.map(|h| h / (q * area)));
    let converged = match cd_halves {
        None => iterations < u64::from(spec.settings.max_iterations),
        Some([a, b]) => ((a - b) / cd).abs() < spec.settings.transient.tolerance,
    };
    Ok(CaseResult {
        cd,
        lift: lift.into(),
        torque: torque.into(),
        sphere_cd,
        viscous_share: viscous / force.x,
        cells: 0,
        iterations,
        converged,
        cd_halves,
        mesh_seconds: 0.0,
        solve_seconds: 0.0,
    })
}
