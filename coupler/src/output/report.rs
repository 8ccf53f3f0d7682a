// SPDX-License-Identifier: GPL-3.0-or-later
use super::{io_err, OutputError};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Running,
    Completed,
    Failed,
    Interrupted,
}

/// Wall seconds by stage, filled from the scheduler's counters.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
pub struct WallTimes {
    /// Waiting for the fluid solver's steps, less its own copying to and from shared memory.
    pub cfd: f64,
    /// Waiting for LIGGGHTS' steps, less its copying.
    pub dem: f64,
    /// tandem's own physics: locating, void fraction, forces, exchange fields.
    pub coupling: f64,
    /// Moving data through shared memory on both sides, plus the turn-taking messages.
    pub exchange: f64,
    /// Start-up: preparing the run directory, meshing, starting the codes, their initialisation.
    pub setup: f64,
    /// Saving resume states (LIGGGHTS' restart and tandem's state file; runs written before
    /// this was counted apart have it in `dem`).
    #[serde(default)]
    pub checkpoints: f64,
    pub total: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Versions {
    pub tandem: String,
    pub openfoam: String,
    pub liggghts: String,
}

/// The coupler process that wrote run.json, so that a run whose coupler died without a word
/// (kill -9, power cut) is recognised as ended without finishing.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct CouplerProcess {
    pub pid: u32,
    pub host: String,
    /// /proc/sys/kernel/random/boot_id: a pid means nothing after a reboot.
    pub boot_id: String,
    /// Start of the process in clock ticks since boot (/proc/<pid>/stat field 22): a pid reused
    /// by another process has another start.
    pub start_ticks: u64,
    /// File in the run directory the coupler rewrites with the Unix time every few seconds.
    pub heartbeat_file: String,
}

/// Particle accounting after a step (series.csv columns and run.json).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq, Eq)]
pub struct ParticleCounts {
    /// Spheres whose centre is in a fluid cell.
    pub inside: u64,
    /// Spheres in the DEM whose centre is in no fluid cell (they feel no fluid force).
    pub outside: u64,
    /// Spheres that were in the DEM and are no longer, since the start.
    pub lost: u64,
    /// Distinct spheres seen since the start.
    pub created: u64,
}

/// A state the run can be resumed from (`tandem run --resume`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ResumePoint {
    pub time: f64,
    pub coupling_steps: u64,
    /// The tandem state file (resume/state_<step>.json) naming the fluid time and DEM restart.
    pub state_file: String,
}

/// When and from where a run was resumed.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Resumed {
    pub from_time: f64,
    pub from_step: u64,
    /// Unix time of the resume.
    pub at: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunReport {
    pub case: String,
    pub case_file: String,
    pub run_dir: String,
    /// The case as read, models and parameters included.
    pub spec: serde_json::Value,
    pub versions: Versions,
    pub status: Status,
    pub error: Option<String>,
    pub coupling_steps: u64,
    /// Of those, the steps whose CFD step ran beside the DEM's next interval (coupling.scheme
    /// = "overlapped"; the others stayed sequential for a resume state at the fluid's write).
    #[serde(default)]
    pub overlapped_steps: u64,
    pub simulated_time: f64,
    pub dt_cfd: f64,
    pub dt_dem: f64,
    pub spheres: u64,
    pub cells: u64,
    pub wall_seconds: WallTimes,
    /// The coupling time split by pipeline stage (locate, void fraction, ...), s.
    pub coupling_stages: std::collections::BTreeMap<String, f64>,
    /// Threads the coupling step ran on (`coupling.threads`).
    #[serde(default)]
    pub coupler_threads: u64,
    /// Mean exchange cost per coupling step, s.
    pub exchange_per_step: f64,
    /// Spheres outside the fluid mesh at the last step (reported, never silently dropped).
    pub spheres_outside_mesh: u64,
    /// Spheres inside / outside the mesh at the last step, lost from the DEM and seen in all.
    #[serde(default)]
    pub particles: ParticleCounts,
    pub files: Vec<String>,
    /// Changes tandem made to its copies of the user's input files.
    pub translations: Vec<String>,
    /// Warnings given during the run (first occurrences of particle loss, ...).
    #[serde(default)]
    pub warnings: Vec<String>,
    #[serde(default)]
    pub coupler: CouplerProcess,
    /// The latest state the run can be resumed from.
    #[serde(default)]
    pub resume_point: Option<ResumePoint>,
    #[serde(default)]
    pub resumed: Vec<Resumed>,
    /// The scene report of the first state (`tandem scene`): its findings, kind and numbers.
    #[serde(default)]
    pub scene: Option<serde_json::Value>,
}

impl RunReport {
    /// Writes run.json atomically (a temporary file renamed over it): a coupler killed while
    /// writing leaves the previous, complete version.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        let path = dir.join("run.json");
        let tmp = dir.join(".run.json.tmp");
        let text = serde_json::to_string_pretty(self).map_err(|e| OutputError { path: path.clone(), source: e.into() })?;
        std::fs::write(&tmp, text + "\n").map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &path).map_err(io_err(&path))
    }

    pub fn read(dir: &Path) -> Result<RunReport, OutputError> {
        let path = dir.join("run.json");
        let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
        serde_json::from_str(&text).map_err(|e| OutputError { path, source: std::io::Error::new(std::io::ErrorKind::InvalidData, e) })
    }
}

/// Package versions as Debian reports them (what actually ran), in the order of `pkgs`; "unknown"
/// for a package dpkg does not know. One dpkg-query for all (each call is ~15 ms of every run's
/// start).
pub fn package_versions<const N: usize>(pkgs: [&str; N]) -> [String; N] {
    let listed = std::process::Command::new("dpkg-query")
        .arg("-W")
        .arg("-f=${Package} ${Version}\n")
        .args(pkgs)
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    pkgs.map(|p| listed.lines().find_map(|l| l.strip_prefix(p).and_then(|r| r.strip_prefix(' '))).filter(|v| !v.is_empty()).unwrap_or("unknown").to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn versions_in_the_order_asked_unknown_where_dpkg_knows_none() {
        let [a, none, b] = super::package_versions(["openfoam", "no-such-package-here", "liggghts"]);
        assert!(a.starts_with("1912") && b.starts_with("3.8"), "{a} {b}");
        assert_eq!(none, "unknown");
    }
}
