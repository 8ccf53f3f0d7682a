// SPDX-License-Identifier: GPL-3.0-or-later
//! The scene decides: from the case, its mesh and the first DEM (and fluid) state, the scene's
//! dimensionless numbers and what follows from each: the drag law's range, the coupling
//! interval's stability per momentum scheme, the transient's accuracy, the density ratio's
//! effects, cell size against particle size, shear and spin, Stokes and Courant numbers, the DEM
//! step against the Rayleigh time; effects the scene needs that the case does not list and listed
//! ones that are negligible, each with the number that says so, and a verdict.
//!
//! `tandem scene CASE` prints the report; `tandem run` prints its verdict and the findings that
//! call for action before it starts, and stops a run whose particles move faster than the scene
//! allows (a diverging coupling). Physics-side parts (numbers, stability, settling_map,
//! validity) take plain numbers; facts.rs is the only part that reads the case.

pub mod facts;
pub mod numbers;
pub mod report;
pub mod rules;
pub mod settling_map;
pub mod stability;
pub mod validity;

pub use facts::{gather, Scene};
pub use report::{Finding, Kind, SceneReport};
pub use rules::assess;

#[cfg(test)]
mod tests;
