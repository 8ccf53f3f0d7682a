// SPDX-License-Identifier: GPL-3.0-or-later
//! Force models chosen by name in the case file (CFDEM's forceModels words), their parameters,
//! and the consistency rules between them and the model type.

use crate::case::{Case, CaseError, CaseSpec, ForceSpec, ModelType};
use crate::drag::{self, LawParams, ParamValue};
use crate::forces::{self, ParticleForce};
use serde::Deserialize;

/// A drag law word and the name of the law in [`crate::drag`].
const DRAG_WORDS: &[(&str, &str)] = &[
    ("SchillerNaumannDrag", "SchillerNaumann"),
    ("DiFeliceDrag", "DiFelice"),
    ("GidaspowDrag", "Gidaspow"),
    ("GidaspowBlendedDrag", "GidaspowBlended"),
    ("KochHillDrag", "KochHill"),
    ("BeetstraDrag", "Beetstra"),
    ("RongDrag", "Rong"),
    ("WenYuDrag", "WenYu"),
    ("ErgunDrag", "Ergun"),
    ("HaiderLevenspielDrag", "HaiderLevenspiel"),
    ("GanserDrag", "Ganser"),
    ("MorrisonDrag", "Morrison"),
    ("CliftDrag", "Clift"),
];
const OTHER_WORDS: &[&str] = &["Archimedes", "gradPForce", "viscForce", "virtualMassForce", "MeiLift", "viscousTorque"];

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct NoParams {}

/// Forces read at the sphere's cell; CFDEM's `interpolation` switch is accepted for parity but
/// only `false` is implemented (the coupler has cell values, no cell-point interpolation yet).
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CellValueParams {
    #[serde(default)]
    interpolation: bool,
}

fn half() -> f64 {
    0.5
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct VirtualMassParams {
    /// Added-mass coefficient (CFDEM `Cadd`), 0.5 for a sphere.
    #[serde(default = "half", alias = "Cadd")]
    cvm: f64,
    #[serde(default)]
    interpolation: bool,
}

#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct MeiLiftParams {
    #[serde(default)]
    interpolation: bool,
    /// Loth & Dorgan (2009) second-order terms (CFDEM `useSecondOrderTerms`).
    #[serde(default, alias = "useSecondOrderTerms")]
    second_order_terms: bool,
}

fn no_interpolation(f: &ForceSpec, interpolation: bool) -> Result<(), String> {
    if interpolation {
        return Err(format!(
            "model {}: parameter 'interpolation' = true (cell-point interpolation) is not implemented: the coupler uses the value of the sphere's cell; remove it or set false",
            f.model
        ));
    }
    Ok(())
}

/// What the case asks for, resolved.
#[derive(Debug, Clone)]
pub enum ForceModel {
    /// `law` is the name in [`crate::drag::REGISTRY`]; its parameters are checked by the law.
    Drag { word: String, law: String, params: LawParams },
    /// A clump drag law ([`crate::clumps::drag`]), per clump or per sphere of a clump.
    ClumpDrag { word: &'static str, params: LawParams },
    Archimedes,
    /// `gradPForce`: -Vp grad p.
    GradP,
    /// `viscForce`: +Vp div(tau).
    Visc,
    /// `virtualMassForce`: Cvm rho Vp d(U - v)/dt.
    VirtualMass { cvm: f64 },
    /// `MeiLift`: Saffman-Mei shear lift.
    MeiLift { second_order_terms: bool },
    /// `viscousTorque`: 8 pi mu r^3 (curl U / 2 - omega_p).
    ViscousTorque,
}

pub fn known_words() -> Vec<&'static str> {
    DRAG_WORDS.iter().map(|(w, _)| *w).chain(crate::clumps::drag::words()).chain(OTHER_WORDS.iter().copied()).collect()
}

fn law_params(f: &ForceSpec) -> Result<LawParams, String> {
    let mut params = LawParams::new();
    for (k, v) in &f.params {
        let pv = match v {
            toml::Value::Boolean(b) => ParamValue::Bool(*b),
            toml::Value::Float(x) => ParamValue::Number(*x),
            toml::Value::Integer(i) => ParamValue::Number(*i as f64),
            toml::Value::String(t) => ParamValue::Text(t.clone()),
            other => return Err(format!("model {}: parameter '{k}': unsupported value {other}", f.model)),
        };
        params.insert(k.clone(), pv);
    }
    Ok(params)
}

fn params<T: for<'de> Deserialize<'de>>(f: &ForceSpec) -> Result<T, String> {
    let table: toml::Table = f.params.clone().into_iter().collect();
    T::deserialize(toml::Value::Table(table)).map_err(|e| format!("model {}: {}", f.model, e.message().trim()))
}

pub fn resolve(f: &ForceSpec) -> Result<ForceModel, String> {
    if let Some((word, law)) = DRAG_WORDS.iter().find(|(w, _)| *w == f.model) {
        return Ok(ForceModel::Drag { word: word.to_string(), law: law.to_string(), params: law_params(f)? });
    }
    if let Some(word) = crate::clumps::drag::words().find(|w| *w == f.model) {
        return Ok(ForceModel::ClumpDrag { word, params: law_params(f)? });
    }
    match f.model.as_str() {
        "Archimedes" => {
            params::<NoParams>(f)?;
            Ok(ForceModel::Archimedes)
        }
        "gradPForce" | "viscForce" => {
            let p = params::<CellValueParams>(f)?;
            no_interpolation(f, p.interpolation)?;
            Ok(if f.model == "gradPForce" { ForceModel::GradP } else { ForceModel::Visc })
        }
        "virtualMassForce" => {
            let p = params::<VirtualMassParams>(f)?;
            no_interpolation(f, p.interpolation)?;
            if !(p.cvm.is_finite() && p.cvm >= 0.0) {
                return Err(format!("model {}: parameter 'cvm' = {}: expected a finite number >= 0 (0.5 for a sphere)", f.model, p.cvm));
            }
            Ok(ForceModel::VirtualMass { cvm: p.cvm })
        }
        "MeiLift" => {
            let p = params::<MeiLiftParams>(f)?;
            no_interpolation(f, p.interpolation)?;
            Ok(ForceModel::MeiLift { second_order_terms: p.second_order_terms })
        }
        "viscousTorque" => {
            params::<NoParams>(f)?;
            Ok(ForceModel::ViscousTorque)
        }
        other => Err(format!("unknown force model '{other}'; expected one of: {}", known_words().join(", "))),
    }
}

/// Reads a case file and checks its models: what every command that takes a case calls.
pub fn load_case(file: &std::path::Path) -> Result<Case, CaseError> {
    let case = Case::load(file)?;
    check_case(&case)?;
    Ok(case)
}

/// The model side of a case's validation: every force word with its parameters, and the rules
/// between them and the model type; errors name the case file and the key.
pub fn check_case(case: &Case) -> Result<(), CaseError> {
    let s = &case.spec;
    let vf = &s.void_fraction;
    if let Err(e) = crate::voidfraction::by_name(&vf.model, vf.min) {
        return Err(case.invalid("void_fraction.model", e.to_string()));
    }
    for (i, f) in s.forces.iter().enumerate() {
        check_force(f, s.coupling.model_type, &case.dir).map_err(|what| case.invalid(&format!("forces[{i}]"), what))?;
    }
    check_consistency(s).map_err(|(key, what)| case.invalid(&key, what))?;
    clump_kinds(case)?;
    Ok(())
}

/// The clump templates of a case with a [clumps] section, one per multisphere type (index t - 1
/// for type t), from the case's files or, when it lists none, from the LIGGGHTS script itself.
/// Every template the case names must be the one the script defines for that type.
pub fn clump_kinds(case: &Case) -> Result<Option<Vec<crate::clumps::bookkeeping::ClumpKind>>, CaseError> {
    use crate::clumps::{ClumpProperties, ClumpTemplate, TemplateSphere};
    use crate::dem_script::{self, ScriptSpheres};
    let Some(spec) = &case.spec.clumps else { return Ok(None) };
    if spec.shading_resolution < 2 {
        return Err(case.invalid("clumps.shading_resolution", format!("expected at least 2 directions per cube-face edge, got {}", spec.shading_resolution)));
    }
    let script_file = &case.dem_script;
    let script = std::fs::read_to_string(script_file).map_err(|e| case.invalid("dem.script", format!("cannot read {}: {e}", script_file.display())))?;
    dem_script::check_fix_order(script_file, &script).map_err(|e| case.invalid("dem.script", e.to_string()))?;
    let in_script = dem_script::templates(script_file, &script).map_err(|e| case.invalid("dem.script", e.to_string()))?;
    let from_script = |t: &dem_script::ScriptTemplate| -> Result<ClumpTemplate, String> {
        let r = match &t.spheres {
            ScriptSpheres::File { path, scale } => ClumpTemplate::from_multisphere_file(path, *scale),
            ScriptSpheres::Inline(v) => ClumpTemplate::from_inline_numbers(v, &format!("{}:{}", script_file.display(), t.line)),
        };
        r.map_err(|e| e.to_string())
    };
    let mut templates: Vec<(u32, ClumpTemplate, String)> = vec![];
    if spec.templates.is_empty() {
        for t in &in_script {
            let tpl = from_script(t).map_err(|e| case.invalid("dem.script", e))?;
            templates.push((t.kind, tpl, format!("{}:{}", script_file.display(), t.line)));
        }
        if templates.is_empty() {
            return Err(case.invalid("clumps.templates", format!("the case lists no templates and {} defines none (no particletemplate/multisphere): name each multisphere type's template file", script_file.display())));
        }
    } else {
        for (i, t) in spec.templates.iter().enumerate() {
            let key = format!("clumps.templates[{i}]");
            let path = case.dir.join(&t.file);
            if !(t.scale.is_finite() && t.scale > 0.0) {
                return Err(case.invalid(&format!("{key}.scale"), format!("expected a factor > 0, got {}", t.scale)));
            }
            let read = if path.extension().is_some_and(|e| e == "multisphere") {
                ClumpTemplate::from_multisphere_file(&path, t.scale)
            } else {
                ClumpTemplate::from_file(&path).and_then(|tpl| {
                    let scaled = tpl.spheres.iter().map(|s| TemplateSphere { x: s.x.map(|c| c * t.scale), r: s.r * t.scale }).collect();
                    ClumpTemplate::from_spheres(scaled, &path.display().to_string())
                })
            };
            let tpl = read.map_err(|e| case.invalid(&format!("{key}.file"), e.to_string()))?;
            if let Some(st) = in_script.iter().find(|s| s.kind == t.kind) {
                if let Ok(theirs) = from_script(st) {
                    if !same_spheres(&tpl, &theirs) {
                        return Err(case.invalid(&format!("{key}.file"), format!(
                            "the template of type {} ({}) is not the one {}:{} gives LIGGGHTS ({} vs {} spheres, or other positions/radii)",
                            t.kind, path.display(), script_file.display(), st.line, tpl.spheres.len(), theirs.spheres.len()
                        )));
                    }
                }
            }
            templates.push((t.kind, tpl, key));
        }
        if let Some(missing) = in_script.iter().find(|s| !spec.templates.iter().any(|t| t.kind == s.kind)) {
            return Err(case.invalid("clumps.templates", format!("{}:{} defines multisphere type {}, which the case has no template for", script_file.display(), missing.line, missing.kind)));
        }
    }
    templates.sort_by_key(|t| t.0);
    for (i, (kind, _, at)) in templates.iter().enumerate() {
        if *kind as usize != i + 1 {
            return Err(case.invalid("clumps.templates", format!("multisphere types must be 1, 2, ... without gaps or repeats (as LIGGGHTS requires); {at} has type {kind} where {} was expected", i + 1)));
        }
    }
    if let Some(f) = spec.resolution {
        // the same rebuild the run copy's scripts get (rundir::rebuild_clump_templates)
        for (_, t, at) in templates.iter_mut() {
            *t = crate::clumps::resolution::rebuild(t, f, at).map_err(|e| case.invalid("clumps.resolution", e.to_string()))?;
        }
    }
    Ok(Some(templates.into_iter().map(|(_, t, _)| {
        let props = ClumpProperties::of(&t);
        crate::clumps::bookkeeping::ClumpKind::new(t, props)
    }).collect()))
}

/// Whether two templates have the same spheres, in any order (to 1e-9 of the largest radius).
fn same_spheres(a: &crate::clumps::ClumpTemplate, b: &crate::clumps::ClumpTemplate) -> bool {
    let scale = a.spheres.iter().chain(&b.spheres).map(|s| s.r).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    a.spheres.len() == b.spheres.len()
        && a.spheres.iter().all(|s| {
            b.spheres.iter().any(|t| (s.r - t.r).abs() <= tol && (0..3).all(|k| (s.x[k] - t.x[k]).abs() <= tol))
        })
}

/// Resolves and builds the model of `f` (relative paths in its parameters from `base_dir`).
pub fn check_force(f: &ForceSpec, model_type: ModelType, base_dir: &std::path::Path) -> Result<(), String> {
    match resolve(f)? {
        ForceModel::Drag { law, params, .. } => {
            build_drag(&law, model_type, &params).map_err(|e| e.to_string())?;
        }
        ForceModel::ClumpDrag { word, params } => {
            build_clump_drag(word, model_type, &params, base_dir).map_err(|e| e.to_string())?;
        }
        _ => {}
    }
    Ok(())
}

pub fn build_clump_drag(word: &str, model_type: ModelType, params: &LawParams, base_dir: &std::path::Path) -> Result<crate::clumps::drag::ClumpDrag, crate::clumps::drag::ClumpDragError> {
    crate::clumps::drag::by_name(word, drag_model_type(model_type), params, base_dir)
}

pub fn drag_model_type(m: ModelType) -> drag::ModelType {
    match m {
        ModelType::A => drag::ModelType::A,
        ModelType::B | ModelType::Bfull => drag::ModelType::B,
    }
}

pub fn build_drag(law: &str, model_type: ModelType, params: &LawParams) -> Result<Box<dyn drag::DragLaw>, drag::DragError> {
    drag::by_name(law, drag_model_type(model_type), params)
}

/// The particle force (non-drag) of a resolved model; `None` for a drag law (built by
/// [`build_drag`]).
pub fn build_force(m: &ForceModel, model_type: ModelType) -> Option<Box<dyn ParticleForce>> {
    Some(match m {
        ForceModel::Drag { .. } | ForceModel::ClumpDrag { .. } => return None,
        ForceModel::Archimedes => Box::new(forces::Buoyancy),
        ForceModel::GradP => Box::new(forces::GradPForce),
        ForceModel::Visc => Box::new(forces::ViscForce),
        ForceModel::VirtualMass { cvm } => Box::new(forces::VirtualMass { cvm: *cvm }),
        ForceModel::MeiLift { second_order_terms } => Box::new(forces::MeiLift {
            second_order_terms: *second_order_terms,
            divide_by_eps: model_type == ModelType::B,
        }),
        ForceModel::ViscousTorque => Box::new(forces::ViscousTorque),
    })
}

/// CFDEM's consistency rules between modelType and the force list (its `checkModelType.H`,
/// Zhou et al. 2010), checked when the case is read:
/// - B: Archimedes required; gradPForce and viscForce not allowed (the fluid sees -grad p).
/// - Bfull: Archimedes, gradPForce and viscForce all required.
/// - A: gradPForce and viscForce required (the fluid sees -eps grad p). Archimedes is allowed
///   (CFDEM only warns): tandemPisoFoam has no gravity term, so p holds no hydrostatic part and
///   buoyancy must come from Archimedes in model A too.
///
/// The requirements apply when any force is listed (an uncoupled case lists none).
pub fn check_consistency(spec: &CaseSpec) -> Result<(), (String, String)> {
    let models: Vec<ForceModel> = spec.forces.iter().filter_map(|f| resolve(f).ok()).collect();
    let drags = models.iter().filter(|m| matches!(m, ForceModel::Drag { .. } | ForceModel::ClumpDrag { .. })).count();
    if drags > 1 {
        return Err(("forces".into(), format!("{drags} drag laws listed; expected at most one")));
    }
    if let Some(ForceModel::ClumpDrag { word, .. }) = models.iter().find(|m| matches!(m, ForceModel::ClumpDrag { .. })) {
        if spec.clumps.is_none() {
            return Err(("forces".into(), format!("model = \"{word}\" is a clump drag law, but the case has no [clumps] section (no multi-sphere templates): use a sphere law, or add [[clumps.templates]]")));
        }
    }
    if spec.clumps.is_some() {
        if spec.coupling.momentum == crate::case::Momentum::ImplicitParticle {
            return Err(("coupling.momentum".into(), "\"implicit_particle\" lets LIGGGHTS integrate each sphere's drag itself, which fix multisphere does not take (each sphere's rmass is the whole clump's): use \"implicit\" or \"explicit\" with clumps".into()));
        }
        if spec.dem.run_style == crate::case::RunStyle::Fast {
            return Err(("dem.run_style".into(), "\"fast\" compensates the force lag for single spheres only: use \"full\" (the default) with clumps".into()));
        }
    }
    if models.is_empty() {
        return Ok(());
    }
    let has_buoyancy = models.iter().any(|m| matches!(m, ForceModel::Archimedes));
    let has_grad_p = models.iter().any(|m| matches!(m, ForceModel::GradP));
    let has_visc = models.iter().any(|m| matches!(m, ForceModel::Visc));
    let missing = |need: &[(bool, &str)]| -> Vec<String> {
        need.iter().filter(|(has, _)| !has).map(|(_, w)| format!("model = \"{w}\"")).collect()
    };
    let err = |what: String| Err(("forces".to_string(), what));
    match spec.coupling.model_type {
        ModelType::B => {
            if has_grad_p || has_visc {
                return err("model type B puts only buoyancy (Archimedes) on the particles: gradPForce and viscForce are not valid with it (CFDEM refuses them too); remove them, or use model_type = \"Bfull\" or \"A\"".into());
            }
            if !has_buoyancy {
                return err("model type B puts the fluid pressure gradient on the particles as buoyancy: add a force with model = \"Archimedes\"".into());
            }
            Ok(())
        }
        ModelType::Bfull => {
            let m = missing(&[(has_buoyancy, "Archimedes"), (has_grad_p, "gradPForce"), (has_visc, "viscForce")]);
            if m.is_empty() {
                Ok(())
            } else {
                err(format!("model type Bfull needs Archimedes, gradPForce and viscForce on the particles (as in CFDEM); add: {}", m.join(", ")))
            }
        }
        ModelType::A => {
            let m = missing(&[(has_grad_p, "gradPForce"), (has_visc, "viscForce")]);
            if m.is_empty() {
                Ok(())
            } else {
                err(format!("model type A (fluid sees -eps grad p) needs the pressure-gradient and viscous forces on the particles; add: {}", m.join(", ")))
            }
        }
    }
}

#[cfg(test)]
#[path = "models_tests.rs"]
mod tests;
