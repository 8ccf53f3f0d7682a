// SPDX-License-Identifier: GPL-3.0-or-later
//! Running OpenFOAM utilities as child processes, each with its log (`log.<utility>` in the
//! case directory), and reading what they leave: the cell count from checkMesh-free sources
//! (polyMesh/owner's header) and the `forces` objects' last rows.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// All OpenFOAM v1912 needs in the environment here (../shared/facts/openfoam.md).
pub const FOAM_ENV: (&str, &str) = ("WM_PROJECT_DIR", "/usr/share/openfoam");

#[derive(Debug, thiserror::Error)]
pub enum FoamError {
    #[error("cannot start {utility} (is OpenFOAM v1912 installed? `{utility}` must be on PATH): {source}")]
    Spawn { utility: String, source: std::io::Error },
    #[error("{utility} failed ({status}) in {}; last lines of {}:\n{tail}", dir.display(), log.display())]
    Failed { utility: String, status: String, dir: PathBuf, log: PathBuf, tail: String },
    #[error("{}: {msg}", path.display())]
    Output { path: PathBuf, msg: String },
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
}

/// The last `n` lines of a file (empty when unreadable; lossy, as a log need not be UTF-8).
pub fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read(path).map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// Runs `utility -case dir args...` with its output in `dir/log.<utility>`.
pub fn run(utility: &str, dir: &Path, args: &[&str]) -> Result<(), FoamError> {
    let log = dir.join(format!("log.{utility}"));
    let file = std::fs::File::create(&log).map_err(|source| FoamError::Io { path: log.clone(), source })?;
    let err = file.try_clone().map_err(|source| FoamError::Io { path: log.clone(), source })?;
    let status = Command::new(utility)
        .arg("-case")
        .arg(dir)
        .args(args)
        .env(FOAM_ENV.0, FOAM_ENV.1)
        .stdin(Stdio::null())
        .stdout(file)
        .stderr(err)
        .status()
        .map_err(|source| FoamError::Spawn { utility: utility.into(), source })?;
    if !status.success() {
        return Err(FoamError::Failed { utility: utility.into(), status: status.to_string(), dir: dir.into(), log: log.clone(), tail: tail(&log, 25) });
    }
    Ok(())
}

/// Cells of the mesh in `dir/constant/polyMesh` (the `note` of its owner file:
/// "nPoints:... nCells:N ...").
pub fn cell_count(dir: &Path) -> Result<u64, FoamError> {
    let path = dir.join("constant/polyMesh/owner");
    let bytes = std::fs::read(&path).map_err(|source| FoamError::Io { path: path.clone(), source })?;
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(2048)]).into_owned();
    head.split("nCells:")
        .nth(1)
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|n| n.parse().ok())
        .ok_or_else(|| FoamError::Output { path, msg: "no 'nCells:' in the header note".into() })
}

/// Faces of each patch in `dir/constant/polyMesh/boundary`, by name (the file is always ASCII).
pub fn patch_faces(dir: &Path) -> Result<Vec<(String, u64)>, FoamError> {
    let path = dir.join("constant/polyMesh/boundary");
    let text = std::fs::read_to_string(&path).map_err(|source| FoamError::Io { path: path.clone(), source })?;
    let re = regex::Regex::new(r"(?s)([A-Za-z_][A-Za-z0-9_]*)\s*\{[^}]*?nFaces\s+(\d+)\s*;").map_err(|e| FoamError::Output { path: path.clone(), msg: e.to_string() })?;
    Ok(re.captures_iter(&text).filter_map(|c| Some((c[1].to_string(), c[2].parse().ok()?))).collect())
}

/// The last row of a forces object's `force.dat` or `moment.dat`: (iteration, total, pressure,
/// viscous), each a vector. v1912 writes `time (tx ty tz) (px py pz) (vx vy vz)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceRow {
    pub iteration: f64,
    pub total: [f64; 3],
    pub pressure: [f64; 3],
    pub viscous: [f64; 3],
}

pub fn last_force_row(path: &Path) -> Result<ForceRow, FoamError> {
    let text = std::fs::read_to_string(path).map_err(|source| FoamError::Io { path: path.into(), source })?;
    let line = text.lines().rev().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')).ok_or_else(|| FoamError::Output { path: path.into(), msg: "no data rows".into() })?;
    parse_force_row(line).ok_or_else(|| FoamError::Output { path: path.into(), msg: format!("cannot read the row '{line}' (expected: time (x y z) (x y z) (x y z))") })
}

/// Every data row of a forces object's file, in time order (the comment lines skipped).
pub fn force_rows(path: &Path) -> Result<Vec<ForceRow>, FoamError> {
    let text = std::fs::read_to_string(path).map_err(|source| FoamError::Io { path: path.into(), source })?;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
        let row = parse_force_row(line).ok_or_else(|| FoamError::Output { path: path.into(), msg: format!("cannot read the row '{line}' (expected: time (x y z) (x y z) (x y z))") })?;
        rows.push(row);
    }
    Ok(rows)
}

/// The time average of the rows over (from, to]: each row holds over the step that ends at its
/// time (what a time step's force is), so a variable step is weighted by the part of it inside
/// the interval. `None` when no step overlaps the interval. The `iteration` of the result is the steps counted.
pub fn time_average(rows: &[ForceRow], from: f64, to: f64) -> Option<ForceRow> {
    let mut sum = ForceRow { iteration: 0.0, total: [0.0; 3], pressure: [0.0; 3], viscous: [0.0; 3] };
    let mut span = 0.0;
    let mut previous = f64::NEG_INFINITY;
    for r in rows {
        let start = previous.max(from);
        previous = r.iteration;
        let end = r.iteration.min(to);
        if end <= start {
            continue;
        }
        let w = end - start;
        for k in 0..3 {
            sum.total[k] += w * r.total[k];
            sum.pressure[k] += w * r.pressure[k];
            sum.viscous[k] += w * r.viscous[k];
        }
        span += w;
        sum.iteration += 1.0;
    }
    if span <= 0.0 {
        return None;
    }
    for k in 0..3 {
        sum.total[k] /= span;
        sum.pressure[k] /= span;
        sum.viscous[k] /= span;
    }
    Some(sum)
}

pub fn parse_force_row(line: &str) -> Option<ForceRow> {
    let nums: Vec<f64> = line.replace(['(', ')'], " ").split_whitespace().map(|w| w.parse::<f64>()).collect::<Result<_, _>>().ok()?;
    if nums.len() < 10 {
        return None;
    }
    let v = |k: usize| [nums[k], nums[k + 1], nums[k + 2]];
    Some(ForceRow { iteration: nums[0], total: v(1), pressure: v(4), viscous: v(7) })
}

/// `postProcessing/<object>/0/<file>`.
pub fn post_file(dir: &Path, object: &str, file: &str) -> PathBuf {
    dir.join("postProcessing").join(object).join("0").join(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v1912_force_rows_are_read() {
        let r = parse_force_row("152\t(1.5 -2e-3 3.25e-05)\t(1 0 0)\t(0.5 -0.002 3.25e-05)").unwrap();
        assert_eq!(r.iteration, 152.0);
        assert_eq!(r.total, [1.5, -2e-3, 3.25e-5]);
        assert_eq!(r.viscous[0], 0.5);
        assert!(parse_force_row("# Time (total_x total_y total_z)").is_none());
    }

    fn at(t: f64, fx: f64) -> ForceRow {
        ForceRow { iteration: t, total: [fx, 0.0, 0.0], pressure: [fx, 0.0, 0.0], viscous: [0.0, 2.0 * fx, 0.0] }
    }

    #[test]
    fn time_average_weights_each_step_by_its_length() {
        // Steps of 1, 1, 2 and 4 ending at 1, 2, 4, 8 with forces 10, 20, 30, 40.
        let rows = [at(1.0, 10.0), at(2.0, 20.0), at(4.0, 30.0), at(8.0, 40.0)];
        let all = time_average(&rows, 0.0, 8.0).unwrap();
        assert!((all.total[0] - (10.0 + 20.0 + 2.0 * 30.0 + 4.0 * 40.0) / 8.0).abs() < 1e-12, "{all:?}");
        assert_eq!(all.iteration, 4.0);
        assert!((all.viscous[1] - 2.0 * all.total[0]).abs() < 1e-12);
        // From inside a step: only its part after `from` counts.
        let late = time_average(&rows, 3.0, 8.0).unwrap();
        assert!((late.total[0] - (30.0 + 4.0 * 40.0) / 5.0).abs() < 1e-12, "{late:?}");
        // A window that ends inside a step cuts it too; an empty one gives nothing.
        let mid = time_average(&rows, 1.0, 6.0).unwrap();
        assert!((mid.total[0] - (20.0 + 2.0 * 30.0 + 2.0 * 40.0) / 5.0).abs() < 1e-12, "{mid:?}");
        assert!(time_average(&rows, 8.0, 9.0).is_none());
    }
}
