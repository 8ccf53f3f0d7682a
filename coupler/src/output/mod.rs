// SPDX-License-Identifier: GPL-3.0-or-later
//! The output contract of every run: run.json, series.csv, particle VTK, plus the codes' own
//! output in the run directory. Everything is flushed as it is written, so a failed run keeps
//! what it had.

pub mod liveness;
mod report;
mod series;
mod vtk;

pub use report::{package_versions, CouplerProcess, ParticleCounts, ResumePoint, Resumed, RunReport, Status, Versions, WallTimes};
pub use series::Series;
pub use vtk::{write_particles_vtk, ParticleFields};

#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct OutputError {
    pub path: std::path::PathBuf,
    #[source]
    pub source: std::io::Error,
}

pub(crate) fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError { path: path.to_path_buf(), source }
}

/// A time for messages: up to 12 decimals, trailing zeros dropped (0.011, not 1.1000000000000001e-2).
pub fn time_text(t: f64) -> String {
    let s = format!("{t:.12}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}
