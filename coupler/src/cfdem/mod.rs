// SPDX-License-Identifier: GPL-3.0-or-later
//! CFDEMcoupling cases as they are: a CFD/ OpenFOAM case with constant/couplingProperties and
//! constant/liggghtsCommands, and a DEM/ folder of LIGGGHTS scripts. [`import`] maps every CFDEM
//! word onto tandem's models with CFDEM's meaning (read from its source, CFDEMcoupling-PUBLIC
//! 3.8.1, cited as `cfdemParticle/...` for src/lagrangian/cfdemParticle/) and lists every word it
//! cannot map, with file and line, before anything starts. The user's files are only read.

mod commands;
mod ranks;
mod words;

use crate::case::{
    CaseMeta, CaseSpec, CouplingSpec, DdtVoidfraction, DemSpec, FluidSpec, ForceSpec, Interpolation, ModelType, Momentum, Monitor, OutputSpec,
    ParticleLossPolicy, VoidFractionSpec,
};
use crate::foamdict::{Dict, FoamDictError, Origin};
use std::collections::{BTreeMap, HashSet};
use std::path::{Component, Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error(transparent)]
    Dict(#[from] FoamDictError),
    #[error("{}: not a CFDEM case (expected CFD/constant/couplingProperties and a DEM/ directory)", .0.display())]
    NotCfdem(PathBuf),
    #[error("{}: {what}", path.display())]
    Missing { path: PathBuf, what: String },
    #[error("the CFDEM case has {} thing(s) tandem cannot import (as asked):\n{}", .0.len(), .0.iter().map(|(o, w)| format!("  {o}: {w}")).collect::<Vec<_>>().join("\n"))]
    Unsupported(Vec<(Origin, String)>),
}

/// The case file equivalent of a CFDEM case, and what was decided on the way.
#[derive(Debug, Clone)]
pub struct Imported {
    pub spec: CaseSpec,
    pub fluid_dir: PathBuf,
    pub dem_script: PathBuf,
    /// Words accepted with a different meaning or as no-ops, with where they stand.
    pub notes: Vec<String>,
}

/// What the import found on its way: mapped words (notes), words it cannot map (bad), the
/// <Model>Props dictionaries of models not selected (CFDEM does not read them either).
#[derive(Default)]
struct Found {
    bad: Vec<(Origin, String)>,
    notes: Vec<String>,
    inactive: Vec<String>,
    /// runLiggghts preNo false: every interval with LIGGGHTS' setup.
    full_setup: bool,
}

impl Found {
    fn bad(&mut self, at: Origin, what: impl Into<String>) {
        self.bad.push((at, what.into()));
    }
    fn note(&mut self, what: impl Into<String>) {
        self.notes.push(what.into());
    }
    fn inactive(&mut self, what: String) {
        self.inactive.push(what);
    }
}

pub fn is_cfdem_case(dir: &Path) -> bool {
    dir.join("CFD/constant/couplingProperties").is_file() && dir.join("DEM").is_dir()
}

/// A word or string entry as text.
fn text(d: &Dict, key: &str) -> Result<String, FoamDictError> {
    let v = d.single(key)?;
    Ok(match (v.as_word(), v) {
        (Some(w), _) => w.to_string(),
        (None, other) => other.describe().trim_matches('"').to_string(),
    })
}

fn origin(d: &Dict, key: &str) -> Origin {
    d.get(key).map(|e| e.origin.clone()).unwrap_or_else(|| Origin::new(std::sync::Arc::from(Path::new("?")), 0))
}

/// A value as written, for messages (a word or number as is, anything else described).
fn shown(v: &crate::foamdict::Value) -> String {
    v.as_word().map(str::to_string).or_else(|| v.as_f64().map(|x| x.to_string())).unwrap_or_else(|| v.describe())
}

/// `a/b/../c` -> `a/c` without touching the file system (the path may not exist yet).
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// The couplingProperties sub-dictionary `name`, marking its entry as read.
fn props<'a>(cp: &'a Dict, name: &str, used: &mut HashSet<String>) -> Option<&'a Dict> {
    let e = cp.get(name)?;
    used.insert(e.key.as_str().to_string());
    e.as_dict()
}

/// The file the first `read_restart` of a LIGGGHTS script reads, relative to `dem_dir`.
fn restart_read_by(script: &Path, dem_dir: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(script).ok()?;
    text.lines().find_map(|l| {
        let w: Vec<&str> = l.split('#').next().unwrap_or("").split_whitespace().collect();
        (w.first() == Some(&"read_restart") && w.len() >= 2).then(|| normalize(&dem_dir.join(w[1])))
    })
}

pub use ranks::ImportRanks;

/// [`import_with`] serially (one rank for each code).
pub fn import(dir: &Path) -> Result<Imported, ImportError> {
    import_with(dir, ImportRanks::Serial)
}

/// The case file equivalent of the CFDEM case in `dir`, on the ranks `ranks` asks for.
pub fn import_with(dir: &Path, ranks: ImportRanks) -> Result<Imported, ImportError> {
    if !is_cfdem_case(dir) {
        return Err(ImportError::NotCfdem(dir.into()));
    }
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    let cfd = dir.join("CFD");
    let cp = Dict::read(cfd.join("constant/couplingProperties"))?;
    let mut found = Found::default();
    let mut used: HashSet<String> = HashSet::new();

    let model_type = match text(&cp, "modelType")?.as_str() {
        "A" => ModelType::A,
        "B" => ModelType::B,
        "Bfull" => ModelType::Bfull,
        other => {
            found.bad(origin(&cp, "modelType"), format!("modelType '{other}' (expected A, B or Bfull)"));
            ModelType::B
        }
    };
    used.insert("modelType".to_string());
    let interval = cp.label("couplingInterval")?;
    used.insert("couplingInterval".to_string());
    let interval = if interval > 0 {
        interval as u64
    } else {
        found.bad(origin(&cp, "couplingInterval"), format!("couplingInterval {interval} (expected a positive number of DEM steps)"));
        1
    };

    // Selections tandem replaces by its own machinery, and their Props.
    for (key, accepted, meaning) in words::ACCEPTED_SETTINGS {
        if let Ok(w) = text(&cp, key) {
            used.insert(key.to_string());
            if accepted.contains(&w.as_str()) {
                found.note(format!("{}: {key} {w}: {meaning}", origin(&cp, key)));
                if let Some(p) = props(&cp, &format!("{w}Props"), &mut used) {
                    for e in p.iter() {
                        match (*key, e.key.as_str()) {
                            ("locateModel", "treeSearch") | (_, "verbose") => {}
                            ("dataExchangeModel", "liggghtsPath") => {}
                            ("dataExchangeModel", "maxNumberOfParticles") => {
                                found.note(format!("{}: {w}Props maxNumberOfParticles: no-op (tandem's channel holds dem.max_spheres)", e.origin))
                            }
                            (_, k) => found.bad(e.origin.clone(), format!("{w}Props {k} (tandem does not support this option)")),
                        }
                    }
                }
            } else {
                found.bad(origin(&cp, key), format!("{key} '{w}' (tandem supports: {})", accepted.join(", ")));
            }
        }
    }
    for (key, default, source) in words::DEFAULT_ONLY_SWITCHES {
        if let Some(e) = cp.get_exact(key) {
            used.insert(key.to_string());
            if e.value.as_switch() != Some(*default) {
                found.bad(e.origin.clone(), format!("{key} {} (only {default} is supported; {source})", shown(&e.value)));
            }
        }
    }
    for (key, why) in words::NO_OP_KEYS {
        if let Some(e) = cp.get_exact(key) {
            used.insert(key.to_string());
            found.note(format!("{}: {key}: no-op ({why})", e.origin));
        }
    }
    if let Some(e) = cp.get_exact("imExSplitFactor") {
        used.insert("imExSplitFactor".to_string());
        if e.value.as_f64() != Some(1.0) {
            found.bad(e.origin.clone(), format!("imExSplitFactor {} (tandem splits nothing: only 1; cfdemCloud/cfdemCloud.C:323)", shown(&e.value)));
        }
    }
    if let Some(e) = cp.get_exact("ignore") {
        used.insert("ignore".to_string());
        found.bad(e.origin.clone(), "ignore (cfdemCloud/cfdemCloud.C:333; no equivalent in tandem)");
    }

    // useDDTvoidfraction: cfdemCloud/cfdemCloud.C:340-357 accepts a, b, off (absent = off) and
    // refuses anything else; calcDdtVoidfraction (cfdemCloud.C:892) takes "a" as div(Us (1 -
    // eps)) and "b" as fvc::ddt(eps).
    let ddt = match cp.get_exact("useDDTvoidfraction") {
        None => DdtVoidfraction::Off,
        Some(e) => {
            used.insert("useDDTvoidfraction".to_string());
            match e.value.as_word() {
                Some("a") => {
                    found.note(format!("{}: useDDTvoidfraction a: d(eps)/dt = div(Us (1 - eps)) in continuity (coupling.ddt_voidfraction = \"particle_flux\")", e.origin));
                    DdtVoidfraction::ParticleFlux
                }
                Some("b") => {
                    found.note(format!("{}: useDDTvoidfraction b: d(eps)/dt = fvc::ddt(eps) in continuity (coupling.ddt_voidfraction = \"time_derivative\")", e.origin));
                    DdtVoidfraction::TimeDerivative
                }
                Some("off") => DdtVoidfraction::Off,
                _ => {
                    found.bad(e.origin.clone(), format!("useDDTvoidfraction {} (CFDEM accepts a, b or off and refuses the rest: cfdemCloud/cfdemCloud.C:351)", shown(&e.value)));
                    DdtVoidfraction::Off
                }
            }
        }
    };
    // solveFlow: cfdemCloud/cfdemCloud.C:319; cfdemSolverPiso.C:120 skips the PISO loop.
    let solve_flow = match cp.get_exact("solveFlow") {
        None => true,
        Some(e) => {
            used.insert("solveFlow".to_string());
            match e.value.as_switch() {
                Some(s) => {
                    if !s {
                        found.note(format!("{}: solveFlow off: the fluid keeps its initial state; time advances and is written (coupling.solve_flow = false)", e.origin));
                    }
                    s
                }
                None => {
                    found.bad(e.origin.clone(), format!("solveFlow {} (expected a switch)", shown(&e.value)));
                    true
                }
            }
        }
    };

    // Void fraction (cfdemParticle/subModels/voidFractionModel/).
    let vf_model = text(&cp, "voidFractionModel")?;
    used.insert("voidFractionModel".to_string());
    let mut vf = VoidFractionSpec { model: vf_model.clone(), min: VoidFractionSpec::default().min };
    if !crate::voidfraction::NAMES.contains(&vf_model.as_str()) {
        found.bad(origin(&cp, "voidFractionModel"), format!("voidFractionModel '{vf_model}' (tandem supports: {})", crate::voidfraction::NAMES.join(", ")));
    }
    if let Some(p) = props(&cp, &format!("{vf_model}Props"), &mut used) {
        for e in p.iter() {
            match e.key.as_str() {
                "alphaMin" => match e.value.as_f64() {
                    Some(a) => vf.min = a,
                    None => found.bad(e.origin.clone(), "alphaMin: expected a number"),
                },
                "verbose" | "cfdemUseOnly" => {}
                "maxCellsPerParticle" => found.note(format!("{}: {vf_model}Props maxCellsPerParticle: no-op (tandem samples each sphere with 200 points)", e.origin)),
                "weight" | "porosity" if e.value.as_f64() == Some(1.0) => {}
                "interpolation" | "procBoundaryCorrection" if e.value.as_switch() == Some(false) => {}
                k => found.bad(e.origin.clone(), format!("{vf_model}Props {k} {} (tandem does not support this option)", shown(&e.value))),
            }
        }
        if !p.contains("alphaMin") {
            found.note(format!("{vf_model}Props: no alphaMin: {} (CFDEM's default, e.g. dividedVoidFraction.C:67)", vf.min));
        }
    }

    // Forces (cfdemParticle/subModels/forceModel/).
    let mut forces = Vec::new();
    let mut interpolation = Interpolation::Cell;
    let mut implicit_dem = false;
    let mut explicit_drag = false;
    for (word, at) in cp.words_list_located("forceModels")? {
        used.insert("forceModels".to_string());
        let p = props(&cp, &format!("{word}Props"), &mut used);
        if words::NO_OPS.contains(&word) {
            found.note(format!("{at}: forceModel {word}: a diagnostic in CFDEM; tandem's run.json and series.csv cover it, so it is a no-op"));
            continue;
        }
        if !crate::models::known_words().contains(&word) {
            found.bad(at, format!("forceModel '{word}' (tandem has: {})", crate::models::known_words().join(", ")));
            continue;
        }
        let mut params = BTreeMap::new();
        if word == "SchillerNaumannDrag" {
            // SchillerNaumannDrag.C:204: Cd = max(0.44, 24/Re (1 + 0.15 Re^0.687)).
            params.insert("floor".to_string(), toml::Value::Boolean(true));
            found.note(format!("{at}: SchillerNaumannDrag: Cd >= 0.44 as in CFDEM (SchillerNaumannDrag.C:204; floor = true, set false to opt out)"));
        }
        for e in p.iter().flat_map(|p| p.iter()) {
            let k = e.key.as_str();
            let switch = e.value.as_switch();
            match k {
                "interpolation" => {
                    if switch == Some(true) {
                        if word.ends_with("Drag") {
                            interpolation = Interpolation::Linear;
                            found.note(format!("{}: {word}Props interpolation true: the drag sees tandem's limited linear reconstruction of U at the particle (not OpenFOAM's cellPoint)", e.origin));
                        } else {
                            found.note(format!("{}: {word}Props interpolation true: tandem uses the cell value of the sphere's cell for this force", e.origin));
                        }
                    }
                }
                "implForceDEM" => implicit_dem |= switch == Some(true),
                "treatForceExplicit" => explicit_drag |= switch == Some(true),
                "scalarViscosity" => {
                    if switch == Some(true) {
                        found.note(format!("{}: {word}Props scalarViscosity: no-op (tandem reads the laminar nu the fluid publishes, the same constant for a Newtonian fluid)", e.origin));
                    }
                }
                "Cadd" if word == "virtualMassForce" => match e.value.as_f64() {
                    Some(x) => {
                        params.insert("cvm".to_string(), toml::Value::Float(x));
                    }
                    None => found.bad(e.origin.clone(), "virtualMassForceProps Cadd: expected a number"),
                },
                "useSecondOrderTerms" if word == "MeiLift" => {
                    params.insert("second_order_terms".to_string(), toml::Value::Boolean(switch == Some(true) || e.value.as_word().is_none()));
                }
                "phi" if word == "GidaspowDrag" => match e.value.as_f64() {
                    Some(x) => {
                        params.insert("phi".to_string(), toml::Value::Float(x));
                    }
                    None => found.bad(e.origin.clone(), "GidaspowDragProps phi: expected a number"),
                },
                "switchingVoidfraction" if word == "GidaspowDrag" => match e.value.as_f64() {
                    Some(x) => {
                        params.insert("switching_voidfraction".to_string(), toml::Value::Float(x));
                    }
                    None => found.bad(e.origin.clone(), "GidaspowDragProps switchingVoidfraction: expected a number"),
                },
                _ if words::IGNORED_PROPS.contains(&k) => {}
                _ if words::UNSUPPORTED_WHEN_ON.contains(&k) && switch == Some(false) => {}
                _ if words::UNIT_SCALES.contains(&k) && e.value.as_f64() == Some(1.0) => {}
                _ => found.bad(e.origin.clone(), format!("{word}Props {k} {} (tandem does not support this option)", shown(&e.value))),
            }
        }
        forces.push(ForceSpec { model: word.to_string(), params });
    }

    // Momentum coupling (cfdemParticle/subModels/momCoupleModel/).
    let mut momentum = Momentum::Implicit;
    // implicitCouple.C:72: KslLimit defaults to 1e10 kg/(m^3 s).
    let mut ksl_limit = f64::INFINITY;
    let mut min_solid_fraction = 0.0;
    for (word, at) in cp.words_list_located("momCoupleModels")? {
        used.insert("momCoupleModels".to_string());
        let p = props(&cp, &format!("{word}Props"), &mut used);
        match word {
            "implicitCouple" => {
                momentum = Momentum::Implicit;
                ksl_limit = 1e10;
                for e in p.iter().flat_map(|p| p.iter()) {
                    match (e.key.as_str(), e.value.as_f64()) {
                        ("KslLimit", Some(l)) => ksl_limit = l,
                        ("minAlphaP", Some(a)) => min_solid_fraction = a,
                        (k, _) if words::IGNORED_PROPS.contains(&k) => {}
                        (k, _) => found.bad(e.origin.clone(), format!("implicitCoupleProps {k} {} (tandem does not support this option)", shown(&e.value))),
                    }
                }
                found.note(format!("{at}: implicitCouple: Ksl limited to {ksl_limit:e} kg/(m^3 s) (CFDEM's KslLimit, implicitCouple.C:72), the rest explicitly"));
            }
            "explicitCouple" => {
                momentum = Momentum::Explicit;
                for e in p.iter().flat_map(|p| p.iter()) {
                    found.bad(e.origin.clone(), format!("explicitCoupleProps {} (no force limit or void-cell option in tandem)", e.key.as_str()));
                }
            }
            "off" => {}
            other => found.bad(at, format!("momCoupleModel '{other}' (tandem supports: implicitCouple, explicitCouple)")),
        }
    }
    if explicit_drag {
        momentum = Momentum::Explicit;
        found.note("treatForceExplicit true: drag exchanged explicitly (momentum = explicit)");
    }
    if implicit_dem && momentum == Momentum::Implicit {
        momentum = Momentum::ImplicitParticle;
        found.note("implForceDEM true: LIGGGHTS integrates the drag (momentum = implicit_particle)");
    }

    // Fluid: density from 0/rho (cfdemSolverPiso reads it there), times from controlDict.
    let rho_file = cfd.join("0/rho");
    let rho = read_uniform(&rho_file).ok_or_else(|| ImportError::Missing { path: rho_file.clone(), what: "expected 'internalField uniform <density>;' (cfdemSolverPiso's rho field)".into() })?;
    let control = Dict::read(cfd.join("system/controlDict"))?;
    let end_time = control.scalar("endTime")?;
    let dt_cfd = control.scalar("deltaT")?;
    let write_every = match (text(&control, "writeControl").unwrap_or_default().as_str(), control.scalar("writeInterval")) {
        ("timeStep", Ok(n)) => n.round().max(1.0) as u64,
        (_, Ok(t)) => (t / dt_cfd).round().max(1.0) as u64,
        _ => 0,
    };

    // DEM: the coupled script is the data exchange model's liggghtsPath (twoWayMPI.C:74),
    // relative to CFD/ where CFDEM runs.
    let dem_dir = dir.join("DEM");
    let exchange_word = text(&cp, "dataExchangeModel").unwrap_or_default();
    let liggghts_path = cp.sub(&format!("{exchange_word}Props")).and_then(|p| text(p, "liggghtsPath").ok().map(|t| (t, origin(p, "liggghtsPath"))));
    let dem_script = match &liggghts_path {
        Some((p, at)) => {
            let script = normalize(&cfd.join(p));
            if !script.is_file() {
                found.bad(at.clone(), format!("liggghtsPath \"{p}\": no file at {}", script.display()));
            } else if script.parent() != Some(dem_dir.as_path()) {
                found.bad(at.clone(), format!("liggghtsPath \"{p}\": tandem runs LIGGGHTS scripts from the case's DEM/ directory, not {}", script.parent().unwrap_or(Path::new("/")).display()));
            } else {
                found.note(format!("{at}: liggghtsPath \"{p}\": the coupled LIGGGHTS script is DEM/{}", script.file_name().unwrap_or_default().to_string_lossy()));
            }
            script
        }
        None => {
            found.note(format!("{exchange_word}Props has no liggghtsPath: DEM/in.liggghts_run is the coupled script"));
            dem_dir.join("in.liggghts_run")
        }
    };
    if !dem_script.is_file() && liggghts_path.is_none() {
        return Err(ImportError::Missing { path: dem_script, what: "expected CFDEM's coupled LIGGGHTS script".into() });
    }
    // The init script runs when the coupled script reads a restart that is not there yet, as
    // CFDEM's Allrun does ("LIGGGHTS init was run before - using existing restart file").
    let init = dem_dir.join("in.liggghts_init");
    let init_script = match (init.is_file(), restart_read_by(&dem_script, &dem_dir)) {
        (true, Some(r)) if r.is_file() => {
            found.note(format!("DEM/in.liggghts_init not run: the coupled script reads {}, which exists (as CFDEM's Allrun)", r.display()));
            None
        }
        (true, Some(_)) => Some(init),
        (true, None) => {
            found.note("DEM/in.liggghts_init not run: the coupled script reads no restart file");
            None
        }
        (false, _) => None,
    };
    let mut commands = Vec::new();
    let lc_path = cfd.join("constant/liggghtsCommands");
    if lc_path.is_file() {
        let lc = Dict::read(&lc_path)?;
        commands = commands::import(&lc, write_every, &mut found)?;
    }

    // Whatever couplingProperties holds beyond this is either the Props of a model not selected
    // (CFDEM reads those only for the selected model) or a word tandem does not know.
    for e in cp.iter() {
        let k = e.key.as_str();
        if used.contains(k) {
            continue;
        }
        if k.contains("Props") {
            found.inactive(format!("{k} ({})", e.origin));
        } else {
            found.bad(e.origin.clone(), format!("couplingProperties entry '{k}' (not a CFDEM-PUBLIC 3.8.1 setting tandem knows)"));
        }
    }
    if !found.inactive.is_empty() {
        let list = std::mem::take(&mut found.inactive).join(", ");
        found.note(format!("not read, their models are not selected (CFDEM does not read them either): {list}"));
    }

    let (fluid_ranks, dem_ranks) = ranks::choose(ranks, &cfd, &dem_script, &mut found);
    if !found.bad.is_empty() {
        return Err(ImportError::Unsupported(found.bad));
    }
    // CFDEM runs each interval as `run N pre no post no`; tandem's bridge does the same with the
    // half-kick lag compensated ("fast"), which holds for spheres with forces held over the
    // interval: clumps, LIGGGHTS-side implicit drag and preNo false get the full setup.
    let clumps = std::fs::read_to_string(&dem_script).map(|t| t.contains("multisphere")).unwrap_or(true);
    let run_style = if clumps || momentum == Momentum::ImplicitParticle || found.full_setup {
        crate::case::RunStyle::Full
    } else {
        found.note("runLiggghts: each interval as 'run N pre no post no' with the force lag compensated (dem.run_style = fast)");
        crate::case::RunStyle::Fast
    };
    found.note("particles outside the fluid mesh are counted and warned about, not fatal (coupling.on_particle_loss = \"warn\"), as CFDEM leaves them uncoupled");
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "cfdem".into());
    let spec = CaseSpec {
        case: CaseMeta { name: name.clone(), description: format!("CFDEM case {} run unchanged", dir.display()) },
        fluid: FluidSpec { case_dir: cfd.clone(), rho, dt: None, mesh_refinement: None, ranks: fluid_ranks, hostfile: None },
        dem: DemSpec { run_style, script: dem_script.clone(), max_spheres: 1 << 20, init_script, commands, resume_script: None, ranks: dem_ranks, hostfile: None },
        coupling: CouplingSpec {
            interval,
            end_time,
            model_type,
            momentum,
            ksl_limit,
            min_solid_fraction,
            interpolation,
            ddt_voidfraction: ddt,
            solve_flow,
            timeout_s: None,
            startup_timeout_s: 600.0,
            on_particle_loss: ParticleLossPolicy::Warn,
            scheme: Default::default(),
            self_induced: Default::default(),
            transport: Default::default(),
            threads: Default::default(),
        },
        void_fraction: vf,
        forces,
        output: OutputSpec {
            monitors: vec![Monitor::ParticleCount, Monitor::ParticleMeanVelocity, Monitor::ParticleMeanPosition, Monitor::FluidForceTotal, Monitor::VoidFraction],
            ..OutputSpec::default()
        },
        clumps: None,
        check: None,
    };
    Ok(Imported { spec, fluid_dir: cfd, dem_script, notes: found.notes })
}

/// `internalField uniform <x>;` of a field file.
fn read_uniform(path: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.trim_start().starts_with("internalField"))?;
    let mut it = line.split_whitespace().skip(1);
    if it.next()? != "uniform" {
        return None;
    }
    it.next()?.trim_end_matches(';').parse().ok()
}

/// The imported case as a commented TOML file (`tandem import-cfdem`).
pub fn to_toml(imp: &Imported) -> Result<String, toml::ser::Error> {
    let mut s = String::from("# Generated by `tandem import-cfdem` from a CFDEM case; what was mapped how:\n");
    for n in &imp.notes {
        s.push_str(&format!("#   {n}\n"));
    }
    s.push('\n');
    s.push_str(&toml::to_string(&imp.spec)?);
    Ok(s)
}
