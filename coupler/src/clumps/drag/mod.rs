// SPDX-License-Identifier: GPL-3.0-or-later
//! Clump drag laws, chosen by a word in the case file like the sphere laws in [`crate::drag`].
//!
//! Two kinds, because they act in different places:
//! - [`PerClumpLaw`]: one force on the whole clump from its shape and orientation
//!   (Hoelzer-Sommerfeld, Ganser, Haider-Levenspiel): F = K * ur_clump, applied at the centre
//!   of mass (the coupling step distributes it to the spheres without a spurious torque);
//! - [`PerSphereLaw`]: one force per sphere (the seed's multi-sphere model with its shading
//!   factor W, and W = 1, the seed's "single particle drag" baseline): F_i = K_i * ur_i.
//!
//! Both return drag coefficients K (N s/m), like [`crate::drag::DragLaw`], so implicit coupling
//! works unchanged. Model B divides by eps (CFDEM's convention, [`crate::drag::ModelType`]).
//! A law says which direction-dependent geometry it reads ([`ShapeNeeds`]); the coupling step
//! computes nothing else (an effect not asked for costs nothing).
//!
//! Laws ([`REGISTRY`], built by [`by_name`] from a case-file word and its parameters):
//!
//! | word | kind | Cd from | parameters |
//! |---|---|---|---|
//! | `HoelzerSommerfeldDrag` | per clump | sphericity, phi_perp, phi_par ([`hoelzer_sommerfeld`]) | `voidage` |
//! | `GanserClumpDrag` | per clump | sphericity, d_n / d_v = 1/sqrt(phi_perp) ([`ganser`]) | `dn` (`projected`, `isometric`), `voidage` |
//! | `HaiderLevenspielClumpDrag` | per clump | sphericity ([`haider_levenspiel`]) | `voidage` |
//! | `MultiSphereDrag` | per sphere | the seed's shading factor W (optionally times the neighbour factor, [`neighbour_factor`]) times a sphere curve ([`multi_sphere`]) | `coefficients` (file, `unity`, `placeholder`), `sphere_curve` (`Morrison`, `Clift`, `DallaValle`), `voidage` |
//! | `SphereLawDrag` | per sphere | any sphere law of [`crate::drag`] on each sphere ([`sphere_law`]) | `law`, `voidage`, the sphere law's own |
//!
//! Reynolds numbers: per clump Re = d_v |ur| / nu with the clump's interstitial slip; per sphere
//! the sphere's own, Re_s = d_s |ur_s| / nu. `voidage = "DiFelice"` replaces the interstitial
//! slip by the superficial one in every Re and multiplies the force by eps^-chi ([`voidage`]).
//! Model B divides K by eps: the clump's for per-clump laws, each sphere's for per-sphere laws.

mod coefficients;
pub mod ganser;
pub mod haider_levenspiel;
pub mod hoelzer_sommerfeld;
pub mod multi_sphere;
mod neighbour_factor;
mod shading_factor;
mod sphere_curve;
pub mod sphere_law;
pub mod voidage;

use std::path::{Path, PathBuf};

use crate::drag::{DragError, LawParams, ModelType, ParamReader};

pub use coefficients::{ShadingCoefficients, LETTERS as COEFFICIENT_LETTERS};
pub use ganser::GanserClump;
pub use haider_levenspiel::HaiderLevenspielClump;
pub use hoelzer_sommerfeld::HoelzerSommerfeld;
pub use multi_sphere::MultiSphere;
pub use neighbour_factor::NeighbourCoefficients;
pub use shading_factor::{ShadingFactor, ShapeTerms};
pub use sphere_curve::SphereCurve;
pub use sphere_law::SphereLaw;
pub use voidage::Voidage;

/// One clump as a per-clump law sees it, for the current slip direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpFlow {
    /// Volume-equivalent diameter of the union of the spheres, m.
    pub d_v: f64,
    /// Sphericity (Wadell): surface of the volume-equivalent sphere over the union's surface.
    pub sphericity: f64,
    /// Crosswise sphericity: cross-section of the volume-equivalent sphere over the clump's
    /// projected area normal to the slip (Hoelzer-Sommerfeld's phi_perp). Valid when the law's
    /// [`ShapeNeeds::directional`] is set, else 0.
    pub phi_perp: f64,
    /// Lengthwise sphericity (Hoelzer-Sommerfeld's phi_par). Valid as `phi_perp`.
    pub phi_par: f64,
    /// Fluid volume fraction at the clump (volume-weighted over its spheres).
    pub eps: f64,
    /// Slip of the clump: fluid velocity at the clump minus its centre-of-mass velocity, m/s.
    pub ur: [f64; 3],
    /// Fluid density, kg/m^3.
    pub rho_f: f64,
    /// Kinematic viscosity, m^2/s.
    pub nu: f64,
}

/// One sphere of a clump as a per-sphere law sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereFlow {
    /// Sphere diameter, m.
    pub d: f64,
    /// Fraction of the sphere's frontal area shadowed by upstream spheres of the same clump,
    /// looking along the clump's slip direction (0 for a lone sphere). Valid when
    /// [`ShapeNeeds::shading`] is set, else 0 (as are `a_bs` and `s`).
    pub a_sh: f64,
    /// The same with the slip direction reversed.
    pub a_bs: f64,
    /// Free (not buried in neighbouring spheres) fraction of the sphere's surface (1 alone).
    pub a_f: f64,
    /// Distance from the clump's leading (most upstream) sphere along the slip, over `d`.
    pub s: f64,
    /// Neighbour sums across and along the slip ([`crate::clumps::neighbours`]; 0 for a lone
    /// sphere). Valid when [`ShapeNeeds::neighbours`] is set, else 0.
    pub n_perp: f64,
    pub n_par: f64,
    /// Fluid volume fraction at the sphere.
    pub eps: f64,
    /// Slip of the sphere: fluid velocity at the sphere minus the sphere's velocity, m/s.
    pub ur: [f64; 3],
}

/// Which direction-dependent geometry a law reads.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ShapeNeeds {
    /// Crosswise and lengthwise sphericity ([`ClumpFlow::phi_perp`], [`ClumpFlow::phi_par`]).
    pub directional: bool,
    /// a_sh, a_bs and s per sphere ([`SphereFlow`]).
    pub shading: bool,
    /// n_perp and n_par per sphere ([`SphereFlow`]).
    pub neighbours: bool,
}

pub trait PerClumpLaw: Send + Sync + std::fmt::Debug {
    /// Case-file word.
    fn name(&self) -> &'static str;
    fn needs(&self) -> ShapeNeeds;
    /// K of the clump in N s/m, F = K * ur on the clump; finite and >= 0, also for ur = 0.
    fn coefficient(&self, c: &ClumpFlow) -> f64;
    /// One line on the law's settings for logs and run.json (e.g. the voidage correction).
    fn summary(&self) -> String {
        self.name().to_string()
    }
}

pub trait PerSphereLaw: Send + Sync + std::fmt::Debug {
    /// Case-file word.
    fn name(&self) -> &'static str;
    fn needs(&self) -> ShapeNeeds;
    /// K of each sphere in N s/m (`out.len() == spheres.len()`), F_i = K_i * ur_i; finite and
    /// >= 0, also for ur = 0. `c` is the clump the spheres form (same slip direction).
    fn coefficients(&self, c: &ClumpFlow, spheres: &[SphereFlow], out: &mut [f64]);
    /// One line on the law's settings for logs and run.json (coefficient set, sphere curve, ...).
    fn summary(&self) -> String {
        self.name().to_string()
    }
    /// How many sphere evaluations, since the law was built, had a negative shading factor W
    /// that was clamped to 0 (a calibration that leaves its range shows here; 0 for laws
    /// without W).
    fn clamped_weights(&self) -> u64 {
        0
    }
    /// The clump Reynolds numbers (on d_v) of the data the law's coefficients were fitted on,
    /// and where that range is stated; None when the law does not know one.
    fn fitted_range(&self) -> Option<((f64, f64), String)> {
        None
    }
}

/// A clump law as built from the case file.
#[derive(Debug)]
pub enum ClumpDrag {
    PerClump(Box<dyn PerClumpLaw>),
    PerSphere(Box<dyn PerSphereLaw>),
}

impl ClumpDrag {
    pub fn name(&self) -> &'static str {
        match self {
            ClumpDrag::PerClump(l) => l.name(),
            ClumpDrag::PerSphere(l) => l.name(),
        }
    }
    pub fn needs(&self) -> ShapeNeeds {
        match self {
            ClumpDrag::PerClump(l) => l.needs(),
            ClumpDrag::PerSphere(l) => l.needs(),
        }
    }
    pub fn summary(&self) -> String {
        match self {
            ClumpDrag::PerClump(l) => l.summary(),
            ClumpDrag::PerSphere(l) => l.summary(),
        }
    }
    /// See [`PerSphereLaw::fitted_range`] (the per-clump laws are published laws: their ranges
    /// are in scene/validity.rs).
    pub fn fitted_range(&self) -> Option<((f64, f64), String)> {
        match self {
            ClumpDrag::PerClump(_) => None,
            ClumpDrag::PerSphere(l) => l.fitted_range(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ClumpDragError {
    #[error("unknown clump drag law '{name}'; known clump drag laws: {known}")]
    UnknownLaw { name: String, known: String },
    /// Unknown, mistyped or out-of-range parameter (the law and the key are named).
    #[error(transparent)]
    Param(#[from] DragError),
    #[error("clump drag law '{law}': cannot read coefficient file {}: {source}", path.display())]
    CoefficientRead {
        law: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Syntax, unknown key or missing provenance in a coefficient file.
    #[error("coefficient file {}: {msg}", path.display())]
    CoefficientFile { path: PathBuf, msg: String },
    /// One coefficient missing, not a number, or out of its allowed range.
    #[error("coefficient file {}: coefficient '{letter}' {msg}", path.display())]
    Coefficient {
        path: PathBuf,
        letter: char,
        msg: String,
    },
}

/// What every law's constructor gets: the parameters (through a reader that refuses unknown
/// keys) and the directory relative paths are taken from (the case file's).
pub struct BuildContext<'a, 'r> {
    pub params: &'r mut ParamReader<'a>,
    pub base_dir: &'r Path,
}

type Builder = fn(&mut BuildContext<'_, '_>) -> Result<ClumpDrag, ClumpDragError>;

/// Every clump law, by case-file word.
pub const REGISTRY: &[(&str, Builder)] = &[
    ("HoelzerSommerfeldDrag", hoelzer_sommerfeld::build),
    ("GanserClumpDrag", ganser::build),
    ("HaiderLevenspielClumpDrag", haider_levenspiel::build),
    ("MultiSphereDrag", multi_sphere::build),
    ("SphereLawDrag", sphere_law::build),
];

/// The case-file words of all clump laws.
pub fn words() -> impl Iterator<Item = &'static str> {
    REGISTRY.iter().map(|(n, _)| *n)
}

/// Builds a clump law from its case-file word, the coupling model (A/B), its parameters and the
/// directory that relative paths in them (a coefficient file) are taken from.
pub fn by_name(
    word: &str,
    model: ModelType,
    params: &LawParams,
    base_dir: &Path,
) -> Result<ClumpDrag, ClumpDragError> {
    let (law, build) =
        REGISTRY
            .iter()
            .find(|(n, _)| *n == word)
            .ok_or_else(|| ClumpDragError::UnknownLaw {
                name: word.into(),
                known: words().collect::<Vec<_>>().join(", "),
            })?;
    let mut reader = ParamReader::new(law, model, params);
    let built = build(&mut BuildContext {
        params: &mut reader,
        base_dir,
    })?;
    reader.finish()?;
    Ok(built)
}

/// Reads a text parameter that must be one of `choices` (`default` when absent).
pub(crate) fn choice<T: Copy>(
    r: &mut ParamReader<'_>,
    law: &'static str,
    key: &'static str,
    default: T,
    choices: &[(&str, T)],
) -> Result<T, DragError> {
    match r.text(key)? {
        None => Ok(default),
        Some(t) => choices
            .iter()
            .find(|(w, _)| *w == t)
            .map(|(_, v)| *v)
            .ok_or_else(|| DragError::BadParam {
                law,
                key: key.into(),
                msg: format!(
                    "must be one of {}, got '{t}'",
                    choices
                        .iter()
                        .map(|(w, _)| format!("'{w}'"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
    }
}

/// Reads `voidage` (default `none`), the parameter every clump law has.
pub(crate) fn read_voidage(
    r: &mut ParamReader<'_>,
    law: &'static str,
) -> Result<Voidage, DragError> {
    choice(r, law, "voidage", Voidage::None, Voidage::CHOICES)
}

#[inline]
pub(crate) fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// K of a single-particle shape law applied to a whole clump: Re from d_v and the clump's slip
/// (superficial under a voidage correction), the correction, then model B's division by eps.
/// `cd_re` is the law's Cd Re as a function of Re (finite at 0).
#[inline]
pub(crate) fn clump_coefficient(
    model: ModelType,
    voidage: Voidage,
    c: &ClumpFlow,
    cd_re: impl FnOnce(f64) -> f64,
) -> f64 {
    let re = c.d_v * norm(c.ur) * voidage.slip_scale(c.eps) / c.nu;
    let k = crate::drag::k_of_cd_re(c.rho_f, c.nu, c.d_v, cd_re(re)) * voidage.factor(c.eps, re);
    model.from_model_a(k, c.eps)
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_sphere;
