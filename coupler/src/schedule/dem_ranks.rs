// SPDX-License-Identifier: GPL-3.0-or-later
//! LIGGGHTS on several MPI ranks (`dem.ranks`): what must hold before the run, and the command
//! line that starts the ranks.
//!
//! Each rank serves its own local spheres through a channel of its own (segment + socket named
//! by [`tandem_channel::rank_name`]); see `crate::peer::ranks` for why one channel per rank.

use crate::case::{Case, CaseError};
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// The checks that need no process: the rank count and the script's `processors` grid.
pub fn check(case: &Case) -> Result<(), CaseError> {
    let ranks = case.spec.dem.ranks;
    let invalid = |what: String| CaseError::Invalid { file: case.file.clone(), key: "dem.ranks".into(), what };
    if ranks == 0 {
        return Err(invalid("0: expected the number of MPI ranks LIGGGHTS runs on (1 for serial)".into()));
    }
    if ranks == 1 {
        return Ok(());
    }
    let text = std::fs::read_to_string(&case.dem_script).map_err(|e| invalid(format!("cannot read the DEM script {}: {e}", case.dem_script.display())))?;
    crate::dem_script::grid_fits(&text, ranks).map_err(|w| invalid(format!("{ranks}, but {}: {w}", case.dem_script.display())))
}

/// mpirun, from $TANDEM_MPIRUN or PATH; missing: one error saying what to install.
pub fn find_mpirun() -> Result<PathBuf, crate::binaries::NotFound> {
    crate::binaries::find("mpirun", "TANDEM_MPIRUN", "dem.ranks > 1 and fluid.ranks > 1 run the codes under mpirun: install Open MPI (apt install openmpi-bin) or set TANDEM_MPIRUN")
}

/// `mpirun -np <ranks> <bridge> <args>` with the options a shared host needs: --oversubscribe
/// lets the ranks share cores with OpenFOAM (slots are counted per core); no binding and
/// yielding while idle, because a rank that busy-polls for its neighbour while the neighbour is
/// descheduled (OpenFOAM, the coupler or another job on its core) made LIGGGHTS' DEM 7x slower
/// on 2 ranks than on one on this 2-core machine under load; as root Open MPI refuses to start
/// without --allow-run-as-root. The ranks' shared-memory files go to `scratch` (see
/// [`super::mpi_scratch`]: a killed rank's would stay in /dev/shm otherwise).
pub fn mpirun_args(ranks: usize, scratch: &Path, bridge: &Path, bridge_args: &[OsString]) -> Vec<OsString> {
    let mut a: Vec<OsString> = ["-np", &ranks.to_string(), "--oversubscribe", "--bind-to", "none", "--mca", "mpi_yield_when_idle", "1"].iter().map(OsString::from).collect();
    a.extend(["--mca".into(), "btl_vader_backing_directory".into(), scratch.as_os_str().to_owned()]);
    // SAFETY: geteuid has no preconditions and cannot fail.
    if unsafe { libc::geteuid() } == 0 {
        a.push("--allow-run-as-root".into());
    }
    a.push(bridge.into());
    a.extend(bridge_args.iter().cloned());
    a
}
