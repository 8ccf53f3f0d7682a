// SPDX-License-Identifier: GPL-3.0-or-later
//! What the scene is made of, gathered once from the case, its fluid mesh, the first DEM state
//! and (when running) the first fluid state, into plain numbers the rules read.

use super::stability::Scheme;
use crate::case::{Case, ModelType, Momentum};
use crate::coupling::{FluidState, Particles};
use crate::drag::DragLaw;
use crate::mesh::{CellLocator, PolyMesh};
use crate::models::{self, ForceModel};
use crate::voidfraction::{self, SphereCellMap, Spheres, VoidFractionFields};
use std::path::Path;

/// One free sphere at the start.
#[derive(Debug, Clone, Copy)]
pub struct SphereFact {
    pub d: f64,
    pub rho_p: f64,
    /// The fluid fraction its drag sees (the case's void-fraction model).
    pub eps: f64,
    /// Cube root of its cell's volume, m, and the volume.
    pub cell: f64,
    pub cell_volume: f64,
    /// Fluid fraction of its cell and how many sphere centres lie in it.
    pub cell_eps: f64,
    pub in_cell: usize,
    /// Speed, slip to the fluid at the start, spin, m/s, m/s, rad/s.
    pub speed: f64,
    pub slip: f64,
    pub spin: f64,
    /// |curl U| of its cell at the start, 1/s (0 when the fluid is not known).
    pub vorticity: f64,
}

/// One clump at the start.
#[derive(Debug, Clone, Copy)]
pub struct ClumpFact {
    pub spheres: usize,
    /// Volume-equivalent diameter and the largest extent (diameter of its bounding sphere), m.
    pub d_v: f64,
    pub extent: f64,
    pub rho_p: f64,
    /// Cube root of the cell holding its centre of mass, m, and that cell's volume, m^3.
    pub cell: f64,
    pub cell_volume: f64,
    /// Fluid fraction its spheres see (mean over them) and that of its centre's cell.
    pub eps: f64,
    pub cell_eps: f64,
    /// Clump centres in that cell (they share its fluid).
    pub in_cell: usize,
    pub speed: f64,
}

/// Which effects the case lists.
#[derive(Debug, Clone, Default)]
pub struct Effects {
    pub archimedes: bool,
    pub grad_p: bool,
    pub visc: bool,
    pub virtual_mass: Option<f64>,
    pub lift: bool,
    pub torque: bool,
}

pub struct Scene {
    pub name: String,
    pub rho_f: f64,
    pub nu: f64,
    pub g: f64,
    pub dt_cfd: f64,
    pub dt_dem: f64,
    pub end_time: f64,
    pub scheme: Scheme,
    pub model_type: ModelType,
    pub void_fraction: String,
    pub eps_floor: f64,
    pub self_induced: bool,
    pub effects: Effects,
    /// The drag law's case-file word and the law (for a clump law: its word and the standard
    /// sphere curve at the clumps' d_v, an estimate).
    pub drag_word: Option<String>,
    pub drag: Option<Box<dyn DragLaw>>,
    /// Where the drag law holds: its paper's range (validity.rs) or, for a calibrated law, the
    /// Re range its coefficient file was fitted on; None when neither is known.
    pub drag_validity: Option<super::validity::Validity>,
    pub spheres: Vec<SphereFact>,
    pub clumps: Vec<ClumpFact>,
    /// Smallest and largest cell (cube root of the volume), m; domain extent, m.
    pub cell_min: f64,
    pub cell_max: f64,
    pub domain: f64,
    /// Largest fluid speed the case sets (initial field, boundary values), m/s.
    pub fluid_speed: f64,
    /// Whether the first fluid state was known (else vorticity is unknown, not zero).
    pub fluid_known: bool,
    /// Young's modulus and Poisson's ratio of the DEM script, when it states them as numbers.
    pub contact: Option<(f64, f64)>,
    /// Smallest fluid fraction the particles leave in any cell before the lower bound.
    pub eps_min_unclamped: f64,
    pub clamped_cells: usize,
    /// What could not be read, said in the report.
    pub unknown: Vec<String>,
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The largest |vector| written in a field file (internal field and boundary values, tables
/// included; comments removed), m/s for U.
pub fn largest_vector_in(path: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let no_block = regex::Regex::new(r"(?s)/\*.*?\*/").ok()?.replace_all(&text, "");
    let no_line = regex::Regex::new(r"//[^\n]*").ok()?.replace_all(&no_block, "");
    let body = no_line.split_once("internalField").map(|(_, b)| b.to_string()).unwrap_or_default();
    let vec = regex::Regex::new(r"\(\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\)").ok()?;
    let mut max = 0.0f64;
    for c in vec.captures_iter(&body) {
        let v: Option<Vec<f64>> = (1..4).map(|i| c[i].parse::<f64>().ok()).collect();
        if let Some(v) = v {
            max = max.max(norm([v[0], v[1], v[2]]));
        }
    }
    Some(max)
}

/// The first numbers after `youngsModulus peratomtype` and `poissonsRatio peratomtype`, in the
/// script or the files it `include`s (LIGGGHTS reads those relative to its working directory,
/// the script's own; followed 8 deep at most, against include cycles).
fn contact_of(script: &Path) -> Option<(f64, f64)> {
    fn lines_of(file: &Path, depth: usize, out: &mut Vec<String>) {
        let Ok(text) = std::fs::read_to_string(file) else { return };
        let dir = file.parent().unwrap_or(Path::new("."));
        for l in text.lines() {
            let w: Vec<&str> = l.split('#').next().unwrap_or("").split_whitespace().collect();
            if w.first() == Some(&"include") && depth < 8 {
                if let Some(name) = w.get(1) {
                    lines_of(&dir.join(name), depth + 1, out);
                }
            } else {
                out.push(l.to_string());
            }
        }
    }
    let mut lines = vec![];
    lines_of(script, 0, &mut lines);
    let first = |key: &str| -> Option<f64> {
        lines.iter().find_map(|l| {
            let w: Vec<&str> = l.split('#').next()?.split_whitespace().collect();
            let i = w.iter().position(|x| *x == key)?;
            w.get(i + 2)?.parse::<f64>().ok().filter(|_| w.get(i + 1) == Some(&"peratomtype"))
        })
    };
    Some((first("youngsModulus")?, first("poissonsRatio")?))
}

/// Builds the scene. `fluid` is the first fluid state when the run has one (its viscosity and
/// velocity are then the solver's), else the case's files are read.
pub fn gather(case: &Case, mesh: &PolyMesh, p: &Particles, fluid: Option<&FluidState>, dt_cfd: f64, dt_dem: f64) -> Scene {
    let spec = &case.spec;
    let mut unknown = vec![];
    let nu = fluid.and_then(|f| f.nu.first().copied()).filter(|n| *n > 0.0).or_else(|| crate::fluid_case::read_nu(&case.fluid_dir).ok());
    let nu = nu.unwrap_or_else(|| {
        unknown.push(format!("kinematic viscosity: not read from {}/constant/transportProperties (taken as 1e-5 m^2/s)", case.fluid_dir.display()));
        1e-5
    });
    let g = crate::coupling::read_gravity(&case.fluid_dir).map(norm).unwrap_or_else(|_| {
        unknown.push("gravity: constant/g not readable (taken as 9.81 m/s^2)".into());
        9.81
    });
    let mut effects = Effects::default();
    let (mut drag_word, mut drag, mut drag_validity) = (None, None, None);
    for f in &spec.forces {
        match models::resolve(f) {
            Ok(ForceModel::Drag { word, law, params }) => {
                drag = models::build_drag(&law, spec.coupling.model_type, &params).ok();
                drag_validity = super::validity::of(&word);
                drag_word = Some(word);
            }
            Ok(ForceModel::ClumpDrag { word, params }) => {
                drag = Some(Box::new(crate::drag::Clift { model: models::drag_model_type(spec.coupling.model_type) }));
                let fitted = models::build_clump_drag(word, spec.coupling.model_type, &params, &case.dir).ok().and_then(|l| l.fitted_range());
                drag_validity = match fitted {
                    Some((re, source)) => Some(super::validity::fitted(re, source)),
                    None => super::validity::of(word),
                };
                drag_word = Some(word.to_string());
            }
            Ok(ForceModel::Archimedes) => effects.archimedes = true,
            Ok(ForceModel::GradP) => effects.grad_p = true,
            Ok(ForceModel::Visc) => effects.visc = true,
            Ok(ForceModel::VirtualMass { cvm }) => effects.virtual_mass = Some(cvm),
            Ok(ForceModel::MeiLift { .. }) => effects.lift = true,
            Ok(ForceModel::ViscousTorque) => effects.torque = true,
            Err(_) => {}
        }
    }
    // where each sphere is and what the void fraction model makes of it
    let n = p.len();
    let locator = CellLocator::new(mesh);
    let mut cells = vec![None; n];
    locator.locate_many(&p.x, &mut cells);
    let kinds = models::clump_kinds(case).ok().flatten();
    let in_clump = |i: usize| p.molecule.get(i).is_some_and(|m| *m >= 0);
    let volume_scale: Vec<f64> = (0..n)
        .map(|i| match (&kinds, in_clump(i)) {
            (Some(k), true) => {
                let tag = p.molecule[i];
                let kind = p.clumps.tag.iter().position(|t| *t == tag).and_then(|c| p.clumps.kind.get(c)).map(|k| *k as usize);
                kind.and_then(|t| k.get(t.wrapping_sub(1))).map(|k| k.volume_scale).unwrap_or(1.0)
            }
            _ => 1.0,
        })
        .collect();
    let spheres = Spheres { x: &p.x, v: &p.v, r: &p.radius, volume_scale: Some(&volume_scale), id: None };
    let (mut map, mut vf) = (SphereCellMap::default(), VoidFractionFields::default());
    let (mut eps_min_unclamped, mut clamped_cells) = (1.0, 0);
    match voidfraction::by_name(&spec.void_fraction.model, spec.void_fraction.min) {
        Ok(model) => match model.compute(mesh, &locator, &spheres, &cells, &mut map, &mut vf) {
            Ok(r) => {
                eps_min_unclamped = r.min_eps_unclamped;
                clamped_cells = r.clamped_cells;
            }
            Err(e) => unknown.push(format!("void fraction: {e}")),
        },
        Err(e) => unknown.push(format!("void fraction: {e}")),
    }
    if vf.eps.len() != mesh.n_cells() {
        vf.resize(mesh.n_cells(), n);
    }
    let vols = mesh.cell_volumes();
    let mut centres_in = vec![0usize; mesh.n_cells()];
    for c in cells.iter().flatten() {
        centres_in[*c] += 1;
    }
    let vorticity: Vec<[f64; 3]> = match fluid {
        Some(f) if f.u.len() == mesh.n_cells() && f.u.iter().any(|u| norm(*u) > 0.0) => {
            let grad = crate::mesh::GaussGradient::new(mesh);
            let (mut scratch, mut out) = (vec![], vec![]);
            grad.curl(mesh, &f.u, &mut scratch, &mut out);
            out
        }
        _ => vec![],
    };
    let density = |mass: Option<f64>, volume: f64| -> Option<f64> { mass.filter(|m| *m > 0.0).map(|m| m / volume) };
    let check_density = match &spec.check {
        Some(crate::case::CheckSpec::Settling { particle_density, .. }) | Some(crate::case::CheckSpec::PackedBed { particle_density, .. }) | Some(crate::case::CheckSpec::ClumpSettling { particle_density }) => Some(*particle_density),
        // The spout bed's check names no particle density.
        Some(crate::case::CheckSpec::SpoutBed(_)) | None => None,
    };
    let mut no_density = false;
    let mut sphere_facts = vec![];
    for i in 0..n {
        if in_clump(i) {
            continue;
        }
        let Some(c) = cells[i] else { continue };
        let r = p.radius[i];
        let vp = voidfraction::sphere_volume(r);
        let rho_p = density(p.mass.get(i).copied(), vp).or(check_density).unwrap_or_else(|| {
            no_density = true;
            2500.0
        });
        let u = fluid.and_then(|f| f.u.get(c).copied()).unwrap_or([0.0; 3]);
        let v = p.v[i];
        sphere_facts.push(SphereFact {
            d: 2.0 * r,
            rho_p,
            eps: vf.sphere_eps.get(i).copied().unwrap_or(1.0),
            cell: vols[c].cbrt(),
            cell_volume: vols[c],
            cell_eps: vf.eps[c],
            in_cell: centres_in[c],
            speed: norm(v),
            slip: norm([u[0] - v[0], u[1] - v[1], u[2] - v[2]]),
            spin: p.omega.get(i).map(|w| norm(*w)).unwrap_or(0.0),
            vorticity: vorticity.get(c).map(|w| norm(*w)).unwrap_or(0.0),
        });
    }
    if no_density {
        unknown.push("particle density: the DEM published no masses and the case has no [check] density (taken as 2500 kg/m^3)".into());
    }
    let mut clump_facts = vec![];
    if let Some(kinds) = &kinds {
        let mut centre_cells = vec![None; p.clumps.len()];
        locator.locate_many(&p.clumps.xcm, &mut centre_cells);
        let mut clumps_in = vec![0usize; mesh.n_cells()];
        for c in centre_cells.iter().flatten() {
            clumps_in[*c] += 1;
        }
        for c in 0..p.clumps.len() {
            let Some(kind) = kinds.get((p.clumps.kind[c] as usize).wrapping_sub(1)) else { continue };
            let centroid = kind.props.centroid;
            let reach = kind.template.spheres.iter().map(|s| norm([s.x[0] - centroid[0], s.x[1] - centroid[1], s.x[2] - centroid[2]]) + s.r).fold(0.0, f64::max);
            let home = centre_cells[c];
            let tag = p.clumps.tag[c];
            let own: Vec<f64> = (0..n).filter(|i| p.molecule.get(*i) == Some(&tag)).filter_map(|i| vf.sphere_eps.get(i).copied()).collect();
            clump_facts.push(ClumpFact {
                spheres: kind.template.spheres.len(),
                d_v: kind.props.d_v,
                extent: 2.0 * reach,
                rho_p: density(p.clumps.mass.get(c).copied(), kind.props.volume).or(check_density).unwrap_or(2500.0),
                cell: home.map(|k| vols[k].cbrt()).unwrap_or(f64::NAN),
                cell_volume: home.map(|k| vols[k]).unwrap_or(f64::NAN),
                eps: if own.is_empty() { 1.0 } else { own.iter().sum::<f64>() / own.len() as f64 },
                cell_eps: home.and_then(|k| vf.eps.get(k).copied()).unwrap_or(1.0),
                in_cell: home.map(|k| clumps_in[k]).unwrap_or(1),
                speed: norm(p.clumps.vcm[c]),
            });
        }
    }
    let cell_sizes = vols.iter().map(|v| v.cbrt());
    let (cell_min, cell_max) = cell_sizes.fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let b = mesh.bounds();
    let domain = (0..3).map(|k| b.max[k] - b.min[k]).fold(0.0, f64::max);
    let from_files = largest_vector_in(&case.fluid_dir.join("0/U")).unwrap_or(0.0);
    let from_state = fluid.map(|f| f.u.iter().map(|u| norm(*u)).fold(0.0, f64::max)).unwrap_or(0.0);
    let contact = contact_of(&case.dem_script);
    if contact.is_none() {
        unknown.push(format!("contact stiffness: {} states no numeric youngsModulus/poissonsRatio peratomtype", case.dem_script.display()));
    }
    Scene {
        name: spec.case.name.clone(),
        rho_f: spec.fluid.rho,
        nu,
        g,
        dt_cfd,
        dt_dem,
        end_time: spec.coupling.end_time,
        scheme: match spec.coupling.momentum {
            Momentum::Implicit => Scheme::Implicit,
            Momentum::Explicit => Scheme::Explicit,
            Momentum::ImplicitParticle => Scheme::ImplicitParticle,
        },
        model_type: spec.coupling.model_type,
        void_fraction: spec.void_fraction.model.clone(),
        eps_floor: spec.void_fraction.min,
        self_induced: spec.coupling.self_induced != crate::case::SelfInduced::Off,
        effects,
        drag_word,
        drag_validity,
        drag,
        spheres: sphere_facts,
        clumps: clump_facts,
        cell_min,
        cell_max,
        domain,
        fluid_speed: from_files.max(from_state),
        fluid_known: !vorticity.is_empty() || fluid.is_some(),
        contact,
        eps_min_unclamped,
        clamped_cells,
        unknown,
    }
}
