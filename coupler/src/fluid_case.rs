// SPDX-License-Identifier: GPL-3.0-or-later
//! Fluid properties read from an OpenFOAM case (besides its mesh): the laminar kinematic
//! viscosity of constant/transportProperties, for the checks and the scene.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("{}: {what}", path.display())]
pub struct FluidCaseError {
    pub path: PathBuf,
    pub what: String,
}

/// Kinematic viscosity from `<case>/constant/transportProperties` (`nu ... <value>;`), m^2/s.
pub fn read_nu(case_dir: &Path) -> Result<f64, FluidCaseError> {
    let path = case_dir.join("constant/transportProperties");
    let bad = |what: String| FluidCaseError { path: path.clone(), what };
    let text = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
    let line = text.lines().find(|l| l.trim_start().starts_with("nu ")).ok_or_else(|| bad("key 'nu' not found".into()))?;
    let last = line.trim().trim_end_matches(';').split_whitespace().last().unwrap_or("");
    last.parse().map_err(|_| bad(format!("key 'nu': expected a number, found '{last}'")))
}
