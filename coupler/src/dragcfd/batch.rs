// SPDX-License-Identifier: GPL-3.0-or-later
//! A dataset generation: every (shape, orientation, Re) case of a plan, `jobs` at a time (each
//! case runs serially: two serial cases use two cores better than one case on two ranks,
//! which is ~1.6x faster, ../shared/facts/openfoam.md), skipping the cases the dataset already
//! holds, appending each finished one at once, with one progress line per case.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use super::body::Orientation;
use super::case::{run_case, CaseError, CaseResult, CaseSpec};
use super::dataset::{self, DatasetError, Row};
use super::settings::CaseSettings;
use super::shape::ShapeSpec;
use crate::clumps::ClumpProperties;

/// What to compute.
#[derive(Debug, Clone)]
pub struct Plan {
    pub shapes: Vec<ShapeSpec>,
    pub orientations: Vec<Orientation>,
    pub reynolds: Vec<f64>,
    pub settings: CaseSettings,
}

impl Plan {
    /// The cases, Reynolds number by Reynolds number in the order given (so a stopped
    /// generation has covered every shape at the first Re values), then shape by shape; a lone
    /// sphere gets the first orientation only (all are alike).
    pub fn cases(&self) -> Vec<CaseSpec> {
        let mut out = Vec::new();
        for &re in &self.reynolds {
            for shape in &self.shapes {
                let orientations = if shape.template.len() == 1 { &self.orientations[..1.min(self.orientations.len())] } else { &self.orientations[..] };
                for o in orientations {
                    out.push(CaseSpec { shape: shape.clone(), orientation: o.clone(), re, settings: self.settings.clone() });
                }
            }
        }
        out
    }
}

/// The dataset row of a finished case.
pub fn row_of(spec: &CaseSpec, r: &CaseResult) -> Row {
    let props = ClumpProperties::of(&spec.shape.template);
    let body = super::body::place(&spec.shape.template, &props, &spec.orientation.dir);
    let plan = super::settings::MeshPlan::new(&spec.settings, body.extent, spec.re);
    let d = spec.orientation.dir;
    Row {
        shape: spec.shape.tag.clone(),
        spheres: spec.shape.template.len(),
        orientation: spec.orientation.label.clone(),
        dir_x: d.x,
        dir_y: d.y,
        dir_z: d.z,
        re: spec.re,
        re_sphere: spec.re * body.d_s / body.d_v,
        d_v: body.d_v,
        extent: body.extent,
        cells_per_d: spec.settings.cells_per_diameter,
        layers: spec.settings.layers,
        domain_widths: spec.settings.widths_at(spec.re),
        domain: plan.width,
        solver: spec.settings.solver.word().into(),
        cells: r.cells,
        iterations: r.iterations,
        converged: r.converged,
        cd: r.cd,
        lift_x: r.lift[0],
        lift_y: r.lift[1],
        lift_z: r.lift[2],
        torque_x: r.torque[0],
        torque_y: r.torque[1],
        torque_z: r.torque[2],
        viscous_share: r.viscous_share,
        sphere_cd: r.sphere_cd.iter().map(|c| format!("{c:.8e}")).collect::<Vec<_>>().join(";"),
        mesh_s: r.mesh_seconds,
        solve_s: r.solve_seconds,
    }
}

/// The key a case's row will have (to skip finished cases).
fn key_of(spec: &CaseSpec) -> dataset::CaseKey {
    dataset::CaseKey {
        shape: spec.shape.tag.clone(),
        orientation: spec.orientation.label.clone(),
        re: spec.re,
        cells_per_d: spec.settings.cells_per_diameter,
        layers: spec.settings.layers,
        domain_widths: spec.settings.widths_at(spec.re),
        solver: spec.settings.solver.word().into(),
    }
}

#[derive(Debug, Clone)]
pub struct BatchOptions {
    pub dataset: PathBuf,
    /// Case directories go under it, one per case ([`CaseSpec::name`]).
    pub work_dir: PathBuf,
    pub jobs: usize,
    /// Keep the mesh and fields of finished cases (default: keep dictionaries, logs and the
    /// forces output only; a torus case's mesh is ~100 MB).
    pub keep_fields: bool,
}

#[derive(Debug)]
pub struct BatchSummary {
    pub planned: usize,
    pub skipped: usize,
    pub done: Vec<Row>,
    pub failed: Vec<(String, String)>,
    pub seconds: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error("cannot set up {jobs} worker threads: {msg}")]
    Pool { jobs: usize, msg: String },
}

/// Runs the plan's cases that `opts.dataset` does not hold yet. `log` gets one line per event.
pub fn run(plan: &Plan, opts: &BatchOptions, log: &(dyn Fn(&str) + Sync)) -> Result<BatchSummary, BatchError> {
    let existing = dataset::read(&opts.dataset)?;
    let all = plan.cases();
    let todo: Vec<CaseSpec> = all.iter().filter(|c| !existing.iter().any(|r| r.key() == key_of(c))).cloned().collect();
    let skipped = all.len() - todo.len();
    log(&format!("{} cases planned, {} already in {}, {} to run on {} job(s)", all.len(), skipped, opts.dataset.display(), todo.len(), opts.jobs));
    let start = Instant::now();
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let done = Mutex::new(Vec::new());
    let failed = Mutex::new(Vec::new());
    let write_err: Mutex<Option<DatasetError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(spec) = todo.get(i) else { break };
                if write_err.lock().map(|e| e.is_some()).unwrap_or(true) {
                    break;
                }
                let dir = opts.work_dir.join(spec.name());
                let t = Instant::now();
                let outcome = run_case(spec, &dir);
                let k = finished.fetch_add(1, Ordering::SeqCst) + 1;
                let elapsed = start.elapsed().as_secs_f64();
                let eta = elapsed / k as f64 * (todo.len() - k) as f64;
                match outcome {
                    Ok(r) => {
                        let row = row_of(spec, &r);
                        let halves = r.cd_halves.map(|[a, b]| format!(" (halves of the average {a:.5} / {b:.5})")).unwrap_or_default();
                        let line = format!(
                            "[{k}/{}] {}: Cd {:.5}{halves}, {} cells, {} {}{}, {:.0} s (ETA {:.0} min)",
                            todo.len(),
                            spec.name(),
                            r.cd,
                            r.cells,
                            r.iterations,
                            if r.cd_halves.is_some() { "time steps" } else { "iterations" },
                            if r.converged { "" } else { " (NOT settled)" },
                            t.elapsed().as_secs_f64(),
                            eta / 60.0
                        );
                        let appended = {
                            let _guard = done.lock();
                            dataset::append(&opts.dataset, &row)
                        };
                        match appended {
                            Ok(()) => {
                                log(&line);
                                if !opts.keep_fields {
                                    strip(&dir);
                                }
                                if let Ok(mut d) = done.lock() {
                                    d.push(row);
                                }
                            }
                            Err(e) => {
                                if let Ok(mut w) = write_err.lock() {
                                    *w = Some(e);
                                }
                            }
                        }
                    }
                    Err(e) => {
                        log(&format!("[{k}/{}] {}: FAILED: {e}", todo.len(), spec.name()));
                        if let Ok(mut f) = failed.lock() {
                            f.push((spec.name(), e.to_string()));
                        }
                    }
                }
            });
        }
    });
    if let Some(e) = write_err.into_inner().ok().flatten() {
        return Err(e.into());
    }
    Ok(BatchSummary {
        planned: all.len(),
        skipped,
        done: done.into_inner().unwrap_or_default(),
        failed: failed.into_inner().unwrap_or_default(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Removes the mesh and the solution of a finished case (dictionaries, STL, logs and forces
/// stay, so the case can be rerun or inspected).
fn strip(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir.join("constant/polyMesh"));
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name != "0" && name.parse::<f64>().is_ok() {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

/// A single case outside a dataset (for tests and checks): runs it in `dir`.
pub fn single(spec: &CaseSpec, dir: &Path) -> Result<(CaseResult, Row), CaseError> {
    let r = run_case(spec, dir)?;
    let row = row_of(spec, &r);
    Ok((r, row))
}
