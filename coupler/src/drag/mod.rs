// SPDX-License-Identifier: GPL-3.0-or-later
//! Drag laws: one trait, one file per law, one registry line per law.
//!
//! A law returns the per-sphere coefficient K (N s/m) with `F_drag = K * Ur` on the particle,
//! `Ur = Uf - Up` the interstitial fluid velocity at the particle minus the particle velocity.
//! K (rather than F) is what implicit coupling needs: the fluid sees `-Ksl (U - Us)` with
//! `Ksl = sum K / V_cell`. Every law must return a finite K for `Ur = 0` (the Re -> 0 limit).
//!
//! Adding a law: write `my_law.rs` with a `build(&mut ParamReader) -> Result<Box<dyn DragLaw>, _>`
//! and add one line to [`REGISTRY`].

mod beetstra;
mod clift;
mod di_felice;
mod ergun;
pub mod fluidisation;
mod ganser;
mod gidaspow;
mod gidaspow_blended;
mod haider_levenspiel;
mod koch_hill;
mod morrison;
pub mod motion;
mod rong;
mod schiller_naumann;
mod wen_yu;

use std::collections::BTreeMap;

pub use beetstra::Beetstra;
pub use clift::Clift;
pub use di_felice::DiFelice;
pub use ergun::Ergun;
pub use ganser::Ganser;
pub use gidaspow::Gidaspow;
pub use gidaspow_blended::GidaspowBlended;
pub use haider_levenspiel::HaiderLevenspiel;
pub use koch_hill::KochHill;
pub use morrison::Morrison;
pub use rong::Rong;
pub use schiller_naumann::SchillerNaumann;
pub use wen_yu::WenYu;

/// Zhou et al. (2010) formulation. Model A: pressure-gradient and viscous forces act on the
/// particles and the fluid momentum equation carries -eps grad p. Model B: the drag is divided by
/// eps, the particles see buoyancy (Archimedes) only, the fluid carries -grad p.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ModelType {
    A,
    #[default]
    B,
}

impl ModelType {
    /// CFDEM's convention for every law: model B's coefficient is model A's divided by eps.
    #[inline]
    pub fn from_model_a(self, k_a: f64, eps: f64) -> f64 {
        match self {
            ModelType::A => k_a,
            ModelType::B => k_a / eps,
        }
    }
}

/// K of a single-particle law from Cd * Re: F = Cd rho/2 |Ur| Ur pi d^2/4 = K Ur gives
/// K = (Cd Re) rho pi nu d / 8, finite at Ur = 0 where Cd Re tends to 24.
#[inline]
pub(crate) fn k_from_cd_re(inp: &DragInput, cd_re: f64) -> f64 {
    k_of_cd_re(inp.rho_f, inp.nu, inp.d, cd_re)
}

/// [`k_from_cd_re`] from scalars (fluid density, kinematic viscosity, diameter), for callers
/// that have no [`DragInput`] (the clump laws).
#[inline]
pub(crate) fn k_of_cd_re(rho_f: f64, nu: f64, d: f64, cd_re: f64) -> f64 {
    0.125 * std::f64::consts::PI * rho_f * nu * d * cd_re
}

/// One sphere's state as seen by a drag law (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DragInput {
    /// Diameter (volume-equivalent), m.
    pub d: f64,
    /// Fluid volume fraction at the particle.
    pub eps: f64,
    /// Slip Uf - Up, interstitial fluid velocity minus particle velocity, m/s.
    pub ur: [f64; 3],
    /// Fluid density, kg/m^3.
    pub rho_f: f64,
    /// Kinematic viscosity, m^2/s.
    pub nu: f64,
}

impl DragInput {
    #[inline]
    pub fn slip_magnitude(&self) -> f64 {
        let u = self.ur;
        (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
    }
}

pub trait DragLaw: Send + Sync + std::fmt::Debug {
    /// Registry name (as written in the case file).
    fn name(&self) -> &'static str;
    /// K in N s/m with F_drag = K * Ur on the particle; finite and >= 0, also for Ur = 0.
    fn coefficient(&self, inp: &DragInput) -> f64;
    /// Batch form; laws may override it with a vectorised loop.
    fn coefficients(&self, inputs: &[DragInput], out: &mut [f64]) {
        for (i, k) in inputs.iter().zip(out.iter_mut()) {
            *k = self.coefficient(i);
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum DragError {
    #[error("unknown drag law '{name}'; known laws: {known}")]
    UnknownLaw { name: String, known: String },
    #[error("drag law '{law}': unknown parameter '{key}'; known parameters: {known}")]
    UnknownParam {
        law: &'static str,
        key: String,
        known: String,
    },
    #[error("drag law '{law}': parameter '{key}' {msg}")]
    BadParam {
        law: &'static str,
        key: String,
        msg: String,
    },
}

/// A law parameter value as read from the case file.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    Bool(bool),
    Number(f64),
    Text(String),
}

/// Law-specific parameters by key (e.g. `{ cap = true }` for Schiller-Naumann).
pub type LawParams = BTreeMap<String, ParamValue>;

/// Hands parameters to a law's constructor and remembers which keys it asked for, so that
/// leftovers are reported as unknown (a misspelt key must not be silently ignored).
pub struct ParamReader<'a> {
    law: &'static str,
    model: ModelType,
    params: &'a LawParams,
    asked: Vec<&'static str>,
    /// Set by [`ParamReader::take_rest`]: the leftover keys went to another reader.
    rest_taken: bool,
}

impl<'a> ParamReader<'a> {
    pub fn new(law: &'static str, model: ModelType, params: &'a LawParams) -> Self {
        ParamReader {
            law,
            model,
            params,
            asked: Vec::new(),
            rest_taken: false,
        }
    }
    pub fn model(&self) -> ModelType {
        self.model
    }
    pub fn bool(&mut self, key: &'static str, default: bool) -> Result<bool, DragError> {
        self.asked.push(key);
        match self.params.get(key) {
            None => Ok(default),
            Some(ParamValue::Bool(b)) => Ok(*b),
            Some(v) => Err(DragError::BadParam {
                law: self.law,
                key: key.into(),
                msg: format!("must be true or false, got {v:?}"),
            }),
        }
    }
    pub fn number(&mut self, key: &'static str, default: f64) -> Result<f64, DragError> {
        self.asked.push(key);
        match self.params.get(key) {
            None => Ok(default),
            Some(ParamValue::Number(x)) if x.is_finite() => Ok(*x),
            Some(v) => Err(DragError::BadParam {
                law: self.law,
                key: key.into(),
                msg: format!("must be a finite number, got {v:?}"),
            }),
        }
    }
    /// A text parameter (`None` when absent; the caller decides the default or that it is
    /// required).
    pub fn text(&mut self, key: &'static str) -> Result<Option<&'a str>, DragError> {
        self.asked.push(key);
        match self.params.get(key) {
            None => Ok(None),
            Some(ParamValue::Text(t)) => Ok(Some(t.as_str())),
            Some(v) => Err(DragError::BadParam {
                law: self.law,
                key: key.into(),
                msg: format!("must be a text (quoted string), got {v:?}"),
            }),
        }
    }
    /// The parameters not asked for so far, for a law that hands them on to an inner law
    /// (whose own reader then reports the unknown ones).
    pub fn take_rest(&mut self) -> LawParams {
        self.rest_taken = true;
        self.params
            .iter()
            .filter(|(k, _)| !self.asked.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect()
    }
    /// Refuses the keys no one asked for (a misspelt key must not be silently ignored).
    pub fn finish(self) -> Result<(), DragError> {
        if self.rest_taken {
            return Ok(());
        }
        match self
            .params
            .keys()
            .find(|k| !self.asked.contains(&k.as_str()))
        {
            None => Ok(()),
            Some(k) => Err(DragError::UnknownParam {
                law: self.law,
                key: k.clone(),
                known: if self.asked.is_empty() {
                    "(none)".into()
                } else {
                    self.asked.join(", ")
                },
            }),
        }
    }
}

type Builder = fn(&mut ParamReader<'_>) -> Result<Box<dyn DragLaw>, DragError>;

/// Every law, by case-file name.
pub const REGISTRY: &[(&str, Builder)] = &[
    ("SchillerNaumann", schiller_naumann::build),
    ("DiFelice", di_felice::build),
    ("Morrison", morrison::build),
    ("Gidaspow", gidaspow::build),
    ("GidaspowBlended", gidaspow_blended::build),
    ("KochHill", koch_hill::build),
    ("Beetstra", beetstra::build),
    ("Rong", rong::build),
    ("WenYu", wen_yu::build),
    ("Ergun", ergun::build),
    ("HaiderLevenspiel", haider_levenspiel::build),
    ("Ganser", ganser::build),
    ("Clift", clift::build),
];

/// Names of all registered laws.
pub fn names() -> impl Iterator<Item = &'static str> {
    REGISTRY.iter().map(|(n, _)| *n)
}

/// Builds a law from its name, the coupling model (A/B) and its parameters.
pub fn by_name(
    name: &str,
    model: ModelType,
    params: &LawParams,
) -> Result<Box<dyn DragLaw>, DragError> {
    let (law, build) =
        REGISTRY
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| DragError::UnknownLaw {
                name: name.into(),
                known: names().collect::<Vec<_>>().join(", "),
            })?;
    let mut r = ParamReader::new(law, model, params);
    let built = build(&mut r)?;
    r.finish()?;
    Ok(built)
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_dense;
