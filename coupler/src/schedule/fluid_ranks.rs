// SPDX-License-Identifier: GPL-3.0-or-later
//! OpenFOAM on several MPI ranks (`fluid.ranks`): what must hold before the run, decomposing
//! the run copy, and rebuilding serial time directories at the end.
//!
//! The coupler keeps working on the serial mesh; each rank's channel carries its local cells,
//! mapped through `cellProcAddressing` at the channel boundary (coupling/decomposed.rs). Why not
//! a coupler per subdomain: the coupling step is a small part of a step (design note in the
//! README) and spheres would then have to be handed between subdomains; the global mapping costs
//! one indexed copy per field and keeps every stage, check and output exactly as in a serial run.

use super::fluid_start::foam_program;
use super::RunError;
use crate::binaries::NotFound;
use crate::case::{Case, CaseError};
use crate::mesh::PolyMesh;
use std::path::{Path, PathBuf};

const DICT: &str = "system/decomposeParDict";

/// The checks that need no process: the rank count and the case's decomposeParDict, if any.
pub fn check(case: &Case) -> Result<(), CaseError> {
    let ranks = case.spec.fluid.ranks;
    let invalid = |what: String| CaseError::Invalid { file: case.file.clone(), key: "fluid.ranks".into(), what };
    if ranks == 0 {
        return Err(invalid("0: expected the number of MPI ranks OpenFOAM runs on (1 for serial)".into()));
    }
    if ranks == 1 {
        return Ok(());
    }
    let dict = case.fluid_dir.join(DICT);
    if !dict.exists() {
        return Ok(());
    }
    match subdomains(&dict) {
        Ok(n) if n == ranks as i64 => Ok(()),
        Ok(n) => Err(invalid(format!("{ranks}, but {} has numberOfSubdomains {n}: expected {ranks} (or remove the file and tandem writes one)", dict.display()))),
        Err(e) => Err(invalid(format!("{ranks}, but {}: {e}", dict.display()))),
    }
}

fn subdomains(dict: &Path) -> Result<i64, String> {
    let d = crate::foamdict::Dict::read(dict).map_err(|e| e.to_string())?;
    d.label("numberOfSubdomains").map_err(|e| format!("key 'numberOfSubdomains': {e}"))
}

/// decomposePar and reconstructPar, each from $TANDEM_DECOMPOSEPAR / $TANDEM_RECONSTRUCTPAR or
/// PATH; missing: one error saying what to install.
pub fn find_tools() -> Result<(PathBuf, PathBuf), NotFound> {
    let hint = |var: &str| format!("fluid.ranks > 1 decomposes the fluid case and rebuilds its results with OpenFOAM's utilities: install the openfoam package or set {var}");
    let decompose = crate::binaries::find("decomposePar", "TANDEM_DECOMPOSEPAR", &hint("TANDEM_DECOMPOSEPAR"))?;
    let reconstruct = crate::binaries::find("reconstructPar", "TANDEM_RECONSTRUCTPAR", &hint("TANDEM_RECONSTRUCTPAR"))?;
    Ok((decompose, reconstruct))
}

/// Decomposes the run copy `fluid_dir` into `ranks` subdomains (processor0..), with the case's
/// decomposeParDict or, without one, `simple` with the ranks along the mesh's longest axis (the
/// cut planes are then as few and as small as `simple` can make them; scotch and metis are
/// stubs in Debian's OpenFOAM build). What was done goes to run.json's translations.
pub fn decompose(fluid_dir: &Path, ranks: usize, mesh: &PolyMesh, decompose_par: &Path) -> Result<Vec<String>, RunError> {
    let dict = fluid_dir.join(DICT);
    let mut notes = Vec::new();
    if !dict.exists() {
        let b = mesh.bounds();
        let extent = b.max - b.min;
        let axis = (0..3).fold(0, |a, i| if extent[i] > extent[a] { i } else { a });
        let mut n = [1usize; 3];
        n[axis] = ranks;
        let text = format!(
            "FoamFile\n{{\n    version     2.0;\n    format      ascii;\n    class       dictionary;\n    object      decomposeParDict;\n}}\n\n\
             // Written by tandem for fluid.ranks = {ranks}: the ranks along the mesh's longest axis.\n\
             numberOfSubdomains {ranks};\n\nmethod          simple;\n\nsimpleCoeffs\n{{\n    n           ({} {} {});\n    delta       0.001;\n}}\n\ndistributed     no;\n\nroots           ();\n",
            n[0], n[1], n[2]
        );
        std::fs::write(&dict, text).map_err(|e| RunError::Tool { tool: "decomposePar".into(), dir: fluid_dir.into(), what: format!("cannot write {}: {e}", dict.display()) })?;
        notes.push(format!("fluid.ranks = {ranks}: the run copy was decomposed with method simple, n ({} {} {}) (tandem's system/decomposeParDict)", n[0], n[1], n[2]));
    } else {
        notes.push(format!("fluid.ranks = {ranks}: the run copy was decomposed with the case's system/decomposeParDict"));
    }
    // -force: a decomposition copied along with the case is replaced, never reused.
    foam_program(fluid_dir, decompose_par, &["-force"])?;
    Ok(notes)
}

/// Rebuilds the serial time directories from the subdomains' (those not rebuilt yet) and removes
/// processor*/, so the run directory reads as a serial run's (`tandem verify`, compare, plots,
/// ParaView).
pub fn reconstruct(fluid_dir: &Path, ranks: usize, reconstruct_par: &Path) -> Result<(), RunError> {
    // reconstructPar fails on "No times selected" (a run stopped before its first write).
    let serial: Vec<String> = super::preflight::time_dirs(fluid_dir).into_iter().map(|(_, n)| n).collect();
    let new = super::preflight::time_dirs(&fluid_dir.join("processor0")).into_iter().any(|(t, n)| t > 0.0 && !serial.contains(&n));
    if new {
        foam_program(fluid_dir, reconstruct_par, &["-newTimes"])?;
    }
    for r in 0..ranks {
        let p = fluid_dir.join(format!("processor{r}"));
        std::fs::remove_dir_all(&p).map_err(|e| RunError::Tool { tool: "reconstructPar".into(), dir: fluid_dir.into(), what: format!("rebuilt, but cannot remove {}: {e}", p.display()) })?;
    }
    Ok(())
}
