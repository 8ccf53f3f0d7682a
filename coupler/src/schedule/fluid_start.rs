// SPDX-License-Identifier: GPL-3.0-or-later
//! OpenFOAM utilities around a run: meshing a case that has no mesh yet, and VTK conversion.

use super::RunError;
use crate::mesh::PolyMesh;
use std::path::Path;
use std::process::Command;

pub const FOAM_ENV: (&str, &str) = ("WM_PROJECT_DIR", "/usr/share/openfoam");

/// Runs an OpenFOAM utility on a case, its output in `log.<tool>` inside the case.
pub fn foam_tool(case: &Path, tool: &str, extra: &[&str]) -> Result<(), RunError> {
    foam_program(case, Path::new(tool), extra)
}

/// As [`foam_tool`] with the utility's path (one found before the run).
pub fn foam_program(case: &Path, program: &Path, extra: &[&str]) -> Result<(), RunError> {
    let tool = program.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tool = tool.as_str();
    let log = case.join(format!("log.{tool}"));
    let fail = |what: String| RunError::Tool { tool: tool.into(), dir: case.into(), what };
    let out = std::fs::File::create(&log).map_err(|e| fail(format!("cannot create {}: {e}", log.display())))?;
    let err = out.try_clone().map_err(|e| fail(e.to_string()))?;
    let status = Command::new(program)
        .arg("-case")
        .arg(case)
        .args(extra)
        .env(FOAM_ENV.0, FOAM_ENV.1)
        .stdout(out)
        .stderr(err)
        .status()
        .map_err(|e| fail(format!("cannot start it: {e} (is the openfoam package installed?)")))?;
    if !status.success() {
        let tail = crate::peer::log_tail_of(&log, 15);
        return Err(fail(format!("{status}; last lines of {}:\n{tail}", log.display())));
    }
    Ok(())
}

/// Reads the mesh, running blockMesh first when the case has none.
pub fn prepare_mesh(case: &Path) -> Result<PolyMesh, RunError> {
    if !case.join("constant/polyMesh/faces").exists() && !case.join("constant/polyMesh/faces.gz").exists() {
        foam_tool(case, "blockMesh", &[])?;
    }
    Ok(PolyMesh::read_case(case)?)
}

pub fn foam_to_vtk(case: &Path) -> Result<(), RunError> {
    foam_tool(case, "foamToVTK", &["-legacy"])
}
