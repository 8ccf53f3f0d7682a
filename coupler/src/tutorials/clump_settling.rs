// SPDX-License-Identifier: GPL-3.0-or-later
//! One clump settling from rest in a quiescent fluid (tutorials/clumpSettling).
//!
//! Reference: (m + Cvm rho_f V) dv/dt = (m - rho_f V) g - F(v), integrated with RK4, and its
//! terminal velocity by bisection of the force balance, with F the case's drag law for the
//! clump at the orientation it fell in, evaluated at eps = 1 with the exact (not tabulated)
//! shading geometry. The orientation is read back from the run's particle positions (a fit of
//! the template onto them, independent of the coupling's bookkeeping); the check also asserts
//! that the clump did not turn, since the 1D reference holds only then.
//! The rows are the settling check's (terminal velocity 1 %, t63 5 %, and for Hoelzer-Sommerfeld
//! the terminal velocity from the paper's formula, written apart in tutorials/published_drag.rs,
//! with the exact sphericities). A clump that turned by more than 2 degrees is an error: the
//! reference does not hold for it.

use super::published_drag::hoelzer_sommerfeld_cd;
use super::settling::{balance_speed, effect_notes, read_nu, rows, run_history};
use crate::drag::motion::from_rest;
use super::{CheckError, Verdict};
use crate::case::Case;
use crate::clumps::drag::{ClumpDrag, ClumpFlow, SphereFlow};
use crate::clumps::shading::directional_shading;
use crate::clumps::NeighbourTensors;
use crate::compare::readers::read_tandem_vtk;
use crate::drag::{DragInput, DragLaw};
use crate::models::{self, ForceModel};
use nalgebra::{Matrix3, Unit, Vector3};
use std::path::Path;

/// The clump may not turn by more than this (degrees) for the 1D reference to hold.
pub const TURN_TOL_DEG: f64 = 2.0;

/// The drag of the case, as the reference evaluates it.
enum Law {
    Clump(ClumpDrag),
    Sphere(Box<dyn DragLaw>),
}

/// Sphere centres of a snapshot in template order (ascending id), relative to their mean.
fn arms(run_dir: &Path, file: &str, n: usize) -> Result<Vec<Vector3<f64>>, CheckError> {
    let path = run_dir.join("particles").join(file);
    let snap = read_tandem_vtk(&path).map_err(|e| CheckError::Data { path: path.clone(), what: e.to_string() })?;
    let mut rows: Vec<(i64, Vector3<f64>)> = snap.id.iter().zip(&snap.x).map(|(i, x)| (*i, Vector3::from(*x))).collect();
    rows.sort_by_key(|r| r.0);
    if rows.len() != n {
        return Err(CheckError::Data { path, what: format!("{} spheres, expected one clump of {n}", rows.len()) });
    }
    let c = rows.iter().fold(Vector3::zeros(), |s, r| s + r.1) / n as f64;
    Ok(rows.into_iter().map(|r| r.1 - c).collect())
}

/// Rotation template -> space taking the template's arms (about their mean) onto `seen` (Kabsch).
/// For a template on one line, the rotation about that line is not determined, and need not be:
/// the geometry is the same.
fn orientation(rel: &[Vector3<f64>], seen: &[Vector3<f64>]) -> Matrix3<f64> {
    let ct = rel.iter().fold(Vector3::zeros(), |s, r| s + r) / rel.len() as f64;
    let h = rel.iter().zip(seen).fold(Matrix3::zeros(), |h, (t, r)| h + (t - ct) * r.transpose());
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else { return Matrix3::identity() };
    let mut d = Matrix3::identity();
    if (vt.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    vt.transpose() * d * u.transpose()
}

/// The largest angle any sphere's arm turned by between two snapshots, degrees (well defined
/// also where a rotation is not, e.g. about a chain's axis).
fn turned(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter().zip(b).filter(|(x, _)| x.norm() > 0.0).map(|(x, y)| x.angle(y).to_degrees()).fold(0.0, f64::max)
}

/// The particle snapshots of a run, first and last.
fn first_and_last_vtk(run_dir: &Path) -> Result<(String, String), CheckError> {
    let dir = run_dir.join("particles");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| CheckError::Data { path: dir.clone(), what: e.to_string() })?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("particles_") && n.ends_with(".vtk"))
        .collect();
    names.sort();
    match (names.first(), names.last()) {
        (Some(a), Some(b)) => Ok((a.clone(), b.clone())),
        _ => Err(CheckError::Data { path: dir, what: "no particles_*.vtk".into() }),
    }
}

pub fn check(case: &Case, run_dir: &Path, rho_p: f64) -> Result<Verdict, CheckError> {
    let kinds = models::clump_kinds(case).map_err(|e| CheckError::Model(e.to_string()))?.ok_or_else(|| CheckError::Model("the clump settling check needs a case with [clumps]".into()))?;
    let [kind] = &kinds[..] else { return Err(CheckError::Model(format!("the clump settling check follows one clump of one template; the case has {} templates", kinds.len()))) };
    let (t, p) = (&kind.template, &kind.props);
    let model_type = case.spec.coupling.model_type;
    let resolved: Vec<ForceModel> = case.spec.forces.iter().filter_map(|f| models::resolve(f).ok()).collect();
    let mut law = None;
    for m in &resolved {
        match m {
            ForceModel::ClumpDrag { word, params } => {
                law = Some((word.to_string(), "clumps/drag/", Law::Clump(models::build_clump_drag(word, model_type, params, &case.dir).map_err(|e| CheckError::Model(e.to_string()))?)))
            }
            ForceModel::Drag { word, law: name, params } => law = Some((word.clone(), "drag/, per sphere", Law::Sphere(models::build_drag(name, model_type, params).map_err(|e| CheckError::Model(e.to_string()))?))),
            _ => {}
        }
    }
    let (word, code, law) = law.ok_or_else(|| CheckError::Model("the clump settling check needs a drag law in the case".into()))?;
    let (buoyancy, cvm, mut notes) = effect_notes(&resolved);

    let fluid = run_dir.join("CFD");
    let gravity = crate::coupling::read_gravity(&fluid).map_err(|e| CheckError::Model(e.to_string()))?;
    let g = Vector3::from(gravity);
    let nu = read_nu(&fluid)?;
    let rho = case.spec.fluid.rho;

    let c0 = Vector3::from(p.centroid);
    let rel: Vec<Vector3<f64>> = t.spheres.iter().map(|s| Vector3::from(s.x) - c0).collect();
    let (first, last) = first_and_last_vtk(run_dir)?;
    let (a0, a1) = (arms(run_dir, &first, rel.len())?, arms(run_dir, &last, rel.len())?);
    let turn_deg = turned(&a0, &a1);
    if !(turn_deg <= TURN_TOL_DEG) {
        return Err(CheckError::Model(format!(
            "the clump turned by {turn_deg:.2} degrees between {first} and {last}: the reference (a clump falling at a fixed orientation) does not hold"
        )));
    }
    // The slip of a clump falling in a quiescent fluid points against gravity.
    let dir = Unit::new_normalize(orientation(&rel, &a1).transpose() * (-g));
    let shade = directional_shading(t, p, &dir);
    let neighbours = NeighbourTensors::of(t);

    let flow = |v: f64| ClumpFlow { d_v: p.d_v, sphericity: p.sphericity, phi_perp: shade.phi_perp, phi_par: shade.phi_par, eps: 1.0, ur: [0.0, 0.0, v], rho_f: rho, nu };
    let coefficient = |v: f64| -> f64 {
        match &law {
            Law::Clump(ClumpDrag::PerClump(l)) => l.coefficient(&flow(v)),
            Law::Clump(ClumpDrag::PerSphere(l)) => {
                let spheres: Vec<SphereFlow> = (0..t.spheres.len())
                    .map(|j| {
                        let (n_perp, n_par) = neighbours.sums(j, dir.as_ref());
                        SphereFlow { d: 2.0 * t.spheres[j].r, a_sh: shade.a_sh[j], a_bs: shade.a_bs[j], a_f: p.free_surface_fraction[j], s: shade.s[j], n_perp, n_par, eps: 1.0, ur: [0.0, 0.0, v] }
                    })
                    .collect();
                let mut k = vec![0.0; spheres.len()];
                l.coefficients(&flow(v), &spheres, &mut k);
                k.iter().sum()
            }
            Law::Sphere(l) => t.spheres.iter().map(|s| l.coefficient(&DragInput { d: 2.0 * s.r, eps: 1.0, ur: [0.0, 0.0, v], rho_f: rho, nu })).sum(),
        }
    };
    let vol = p.volume;
    let weight = (rho_p - if buoyancy { rho } else { 0.0 }) * vol * g.norm();
    let inertia = (rho_p + cvm * rho) * vol;
    let run = run_history(run_dir, gravity)?;
    let t_end = *run.t.last().unwrap_or(&0.0);
    let reference = from_rest(weight, inertia, coefficient(0.0), &|v| coefficient(v) * v, t_end);
    let independent = if word == "HoelzerSommerfeldDrag" {
        let area = std::f64::consts::PI / 4.0 * p.d_v * p.d_v;
        let drag = |v: f64| if v > 0.0 { hoelzer_sommerfeld_cd(v * p.d_v / nu, p.sphericity, shade.phi_perp, shade.phi_par) * 0.5 * rho * v * v * area } else { 0.0 };
        balance_speed(weight, &drag).map(|v| ("Hoelzer & Sommerfeld (2008) eq. 20 with the exact sphericities".to_string(), v)).ok_or_else(|| "no balance".to_string())
    } else {
        Err(format!("{word}: no published form in tutorials/published_drag.rs for a clump law other than Hoelzer-Sommerfeld"))
    };
    notes.push(format!("the clump turned by {turn_deg:.2} degrees (at most {TURN_TOL_DEG} for a 1D reference)"));
    Ok(Verdict {
        title: format!(
            "clump settling check ({word}; {} spheres, d_v = {:.4e} m, phi_perp = {:.4}, phi_par = {:.4}; reference: m_eff dv/dt = weight - drag at the clump's orientation, fluid at rest, eps = 1{})",
            t.spheres.len(),
            p.d_v,
            shade.phi_perp,
            shade.phi_par,
            if cvm > 0.0 { format!(", added mass Cvm = {cvm}") } else { String::new() }
        ),
        rows: rows(&run, &reference, independent, &word, &format!("{word} ({code}) with the exact shading geometry")),
        notes,
    })
}
