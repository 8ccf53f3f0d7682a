// SPDX-License-Identifier: GPL-3.0-or-later
use crate::peer::PeerError;
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The case cannot run as written (found before anything started).
    #[error(transparent)]
    Case(#[from] crate::case::CaseError),
    /// Not enough room to start.
    #[error("{0}")]
    Disk(String),
    /// A failure on a full disk: the failure, then which file system is full.
    #[error("{cause}\n  {note}")]
    DiskFull { note: String, cause: Box<RunError> },
    #[error("{what}")]
    NonFinite { what: String },
    /// The particles move faster than any force of the scene can make them.
    #[error("diverging: {what}")]
    Diverging { what: String },
    #[error("particle loss: {0}")]
    ParticleLoss(String),
    #[error("resume: {0}")]
    Resume(String),
    #[error(transparent)]
    RunDir(#[from] crate::rundir::RunDirError),
    #[error(transparent)]
    Binary(#[from] crate::binaries::NotFound),
    #[error(transparent)]
    Peer(#[from] PeerError),
    #[error(transparent)]
    Mesh(#[from] crate::mesh::MeshError),
    #[error("shared memory: {0}")]
    Channel(String),
    #[error("{0}")]
    Model(String),
    #[error(transparent)]
    Output(crate::output::OutputError),
    #[error("{}: key 'coupling.interval': {interval} DEM steps of dt_DEM = {dt_dem:e} s make {:e} s, but the fluid case's deltaT (dt_CFD) is {dt_cfd:e} s; they must be equal", file.display(), *interval as f64 * dt_dem)]
    TimeStep { interval: u64, dt_dem: f64, dt_cfd: f64, file: PathBuf },
    #[error("{tool} failed in {}: {what}", dir.display())]
    Tool { tool: String, dir: PathBuf, what: String },
    /// Wraps any failure after the run directory exists; not a `source` chain on purpose: the
    /// message is printed once, followed by where the partial results are.
    #[error("{cause}\n  everything written so far is in {}", run_dir.display())]
    InRunDir { run_dir: PathBuf, cause: Box<RunError> },
}
