// SPDX-License-Identifier: GPL-3.0-or-later
//! Everything that can go wrong in the bridge, with the text the user (or the coupler) sees.

use crate::lammps::LammpsError;
use tandem_channel::{LinkError, SegmentError};

#[derive(Debug, thiserror::Error)]
pub enum BridgeError {
    #[error("{0}\n\n{usage}", usage = crate::cli::USAGE)]
    Usage(String),
    #[error("LIGGGHTS input script '{path}': {source}")]
    Script {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("working directory '{path}': {source}")]
    Workdir {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Lammps(#[from] LammpsError),
    #[error(transparent)]
    Segment(#[from] SegmentError),
    #[error("channel to the coupler: {0}")]
    Link(#[from] LinkError),
    #[error("{n} spheres exceed the channel capacity {cap}; raise dem.max_spheres")]
    Capacity { n: usize, cap: usize },
    #[error(
        "the coupler sends {what} but the LIGGGHTS script has no per-atom '{fix}' array to put \
         them in: add\n    fix cfd all couple/cfd couple_every <N> mpi\n    fix cfd2 all \
         couple/cfd/force\nto the script (they need `atom_modify map array sort 0 0`), with <N> \
         the DEM steps per coupling step"
    )]
    NoForceFix { what: &'static str, fix: &'static str },
    #[error(
        "the coupler sends per-sphere drag coefficients and fluid velocities (momentum = \
         \"implicit_particle\") but the LIGGGHTS script has no per-atom '{fix}' to put them in: \
         use\n    fix cfd2 all couple/cfd/force/implicit\ninstead of `couple/cfd/force` (with \
         `fix cfd all couple/cfd couple_every <N> mpi` before it and `atom_modify map array sort \
         0 0`), or choose momentum = \"implicit\" or \"explicit\""
    )]
    NoImplicitFix { fix: &'static str },
    #[error(
        "--run-style fast cannot be used with momentum = \"implicit_particle\": LIGGGHTS \
         evaluates the implicit drag inside each step from the half-step velocity (or, with \
         CrankNicolson, in end_of_step), so a changed K/uf cannot be folded into the stored force; \
         use --run-style full"
    )]
    FastWithImplicit,
    #[error("the LIGGGHTS atom style has no per-atom '{0}' array; use `atom_style granular`")]
    MissingAtomArray(&'static str),
    #[error(
        "--run-style fast cannot be used with clumps (the atom style has a molecule array, e.g. \
         fix multisphere): the clump integrator takes its body force from the previous step, so \
         new forces would act half a step late; use --run-style full"
    )]
    FastWithClumps,
    #[error(
        "the coupler asks for clump arrays (the case has clumps) but the LIGGGHTS script defines \
         no `fix multisphere`: the clumps must be inserted from `fix particletemplate/multisphere` \
         templates and integrated by\n    fix <id> all multisphere\n(with `atom_style sphere`, \
         `newton off`); or remove the clumps from the case"
    )]
    NoMultisphere,
    #[error(
        "clumps on several LIGGGHTS ranks are read through LIGGGHTS' MPI data coupling, which \
         needs\n    fix cfd all couple/cfd couple_every <N> mpi\n    fix cfd2 all couple/cfd/force\n\
         in the script (before `fix multisphere`), with <N> the DEM steps per coupling step"
    )]
    ClumpsNeedCoupleFix,
    #[error("{n} clumps exceed the channel capacity {cap}; raise dem.max_spheres")]
    ClumpCapacity { n: usize, cap: usize },
    #[error("LIGGGHTS compute '{0}' created by the bridge gave no data (compute multisphere changed?)")]
    ClumpCompute(String),
    #[error("protocol: {0}")]
    Protocol(String),
}

impl BridgeError {
    /// The status sent with an ERROR message and used as the exit code.
    pub fn code(&self) -> i32 {
        match self {
            BridgeError::Usage(_)
            | BridgeError::FastWithClumps
            | BridgeError::FastWithImplicit => 2,
            BridgeError::Capacity { .. } | BridgeError::ClumpCapacity { .. } => 3,
            BridgeError::NoForceFix { .. }
            | BridgeError::NoImplicitFix { .. }
            | BridgeError::MissingAtomArray(_)
            | BridgeError::NoMultisphere
            | BridgeError::ClumpsNeedCoupleFix => 4,
            BridgeError::Link(_) | BridgeError::Protocol(_) => 5,
            _ => 1,
        }
    }
}
