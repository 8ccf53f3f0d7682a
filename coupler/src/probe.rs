// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem scene CASE --probe`: prune by measurement. A short coupled probe (the first tenth of
//! the case's end time) runs with every listed force, then once without each force that is not
//! the drag; an effect whose removal moves the particles' mean velocity at the probe's end by less
//! than `scene::rules::NEGLIGIBLE` of it is negligible for this scene. The pruned case (those
//! forces removed, nothing else changed) is written next to the probes; the report says what each
//! removal changed and what it saved in wall time. Nothing is pruned silently: the user's case
//! file is never touched.

use crate::models::{self, ForceModel};
use crate::schedule::{self, RunOptions};
use crate::study::{absolute_paths, StudyError};
use std::path::{Path, PathBuf};

/// Share of the case's end time a probe runs.
pub const PROBE_SHARE: f64 = 0.1;

#[derive(Debug, Clone)]
pub struct ProbeRow {
    /// The force left out (None: the full case).
    pub removed: Option<String>,
    pub wall: f64,
    /// Mean particle velocity at the probe's end, m/s.
    pub v_end: [f64; 3],
    /// |v_end - v_end(full)| / |v_end(full)|.
    pub change: f64,
    pub error: Option<String>,
}

pub struct ProbeReport {
    pub rows: Vec<ProbeRow>,
    pub pruned_case: Option<PathBuf>,
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The relative change of the mean velocity between two probes.
pub fn relative_change(full: [f64; 3], without: [f64; 3]) -> f64 {
    norm([without[0] - full[0], without[1] - full[1], without[2] - full[2]]) / norm(full).max(1e-300)
}

/// Which rows (not the full case, not failed) may be pruned: their change is below `limit`.
pub fn prunable(rows: &[ProbeRow], limit: f64) -> Vec<String> {
    rows.iter().filter(|r| r.error.is_none() && r.change < limit).filter_map(|r| r.removed.clone()).collect()
}

fn last_mean_velocity(run: &Path) -> Result<[f64; 3], String> {
    let text = std::fs::read_to_string(run.join("series.csv")).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or("empty series.csv")?.split(',').collect();
    let last: Vec<f64> = lines.last().ok_or("no rows in series.csv")?.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
    let col = |n: &str| header.iter().position(|h| h.starts_with(n)).and_then(|i| last.get(i).copied()).ok_or(format!("no column {n}"));
    Ok([col("v_mean_x")?, col("v_mean_y")?, col("v_mean_z")?])
}

fn force_words(doc: &toml::Value) -> Vec<String> {
    doc.get("forces").and_then(|f| f.as_array()).map(|a| a.iter().map(|f| f.get("model").and_then(|m| m.as_str()).unwrap_or_default().to_string()).collect()).unwrap_or_default()
}

/// Runs the probes under `out`.
pub fn probe(case_file: &Path, out: &Path, interrupt: Option<&'static std::sync::atomic::AtomicBool>, mut log: impl FnMut(&str)) -> Result<ProbeReport, StudyError> {
    let base = models::load_case(case_file)?;
    let text = std::fs::read_to_string(case_file).map_err(|source| StudyError::Io { path: case_file.into(), source })?;
    let parse = || toml::from_str::<toml::Value>(&text).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() });
    std::fs::create_dir_all(out).map_err(|source| StudyError::Io { path: out.into(), source })?;
    // the forces that may be left out: all but the drag law
    let candidates: Vec<usize> = base.spec.forces.iter().enumerate().filter(|(_, f)| !matches!(models::resolve(f), Ok(ForceModel::Drag { .. }) | Ok(ForceModel::ClumpDrag { .. }))).map(|(i, _)| i).collect();
    let words = force_words(&parse()?);
    let mut rows: Vec<ProbeRow> = vec![];
    let variants: Vec<Option<usize>> = std::iter::once(None).chain(candidates.iter().map(|i| Some(*i))).collect();
    for (k, without) in variants.iter().enumerate() {
        let mut doc = parse()?;
        absolute_paths(&mut doc, &base.dir);
        if let Some(t) = doc.as_table_mut() {
            t.remove("check");
            if let Some(c) = t.get_mut("coupling").and_then(|c| c.as_table_mut()) {
                c.insert("end_time".into(), toml::Value::Float(base.spec.coupling.end_time * PROBE_SHARE));
            }
            let output = t.entry("output").or_insert(toml::Value::Table(Default::default()));
            if let Some(o) = output.as_table_mut() {
                o.insert("monitors".into(), toml::Value::Array(vec!["particle_count".into(), "particle_mean_velocity".into()]));
                o.insert("particle_vtk_every".into(), toml::Value::Integer(0));
            }
            if let (Some(i), Some(f)) = (without, t.get_mut("forces").and_then(|f| f.as_array_mut())) {
                f.remove(*i);
            }
        }
        let variant = out.join(format!("probe-{k}.toml"));
        let body = toml::to_string(&doc).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() })?;
        std::fs::write(&variant, body).map_err(|source| StudyError::Io { path: variant.clone(), source })?;
        let removed = without.map(|i| words[i].clone());
        // a case without this force may not be a valid case (model B needs Archimedes): kept
        let case = match models::load_case(&variant) {
            Ok(c) => c,
            Err(e) if without.is_some() => {
                log(&format!("probe: without {}: not a valid case ({e}): kept", removed.as_deref().unwrap_or_default()));
                rows.push(ProbeRow { removed, wall: f64::NAN, v_end: [f64::NAN; 3], change: f64::NAN, error: Some(format!("cannot be left out: {e}")) });
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        log(&format!("probe: {} ({} s of the case's {} s)", removed.as_deref().map_or("all listed forces".to_string(), |w| format!("without {w}")), base.spec.coupling.end_time * PROBE_SHARE, base.spec.coupling.end_time));
        let run_dir = out.join(format!("probe-{k}"));
        let row = match schedule::run_case(&case, &RunOptions::new(run_dir.clone(), interrupt), |_| {}).map_err(|e| e.to_string()).and_then(|o| Ok((o.report.wall_seconds.total, last_mean_velocity(&o.run_dir)?))) {
            Ok((wall, v)) => {
                let change = rows.first().map_or(0.0, |full: &ProbeRow| relative_change(full.v_end, v));
                ProbeRow { removed, wall, v_end: v, change, error: None }
            }
            Err(e) => ProbeRow { removed, wall: f64::NAN, v_end: [f64::NAN; 3], change: f64::NAN, error: Some(e) },
        };
        if row.removed.is_none() && row.error.is_some() {
            return Err(StudyError::Key { file: case_file.into(), key: "(probe)".into(), what: format!("the probe with all forces failed: {}", row.error.clone().unwrap_or_default()) });
        }
        rows.push(row);
        if interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
            break;
        }
    }
    let prune = prunable(&rows, crate::scene::rules::NEGLIGIBLE);
    let pruned_case = if prune.is_empty() {
        None
    } else {
        let mut doc = parse()?;
        if let Some(f) = doc.get_mut("forces").and_then(|f| f.as_array_mut()) {
            f.retain(|x| !x.get("model").and_then(|m| m.as_str()).is_some_and(|m| prune.iter().any(|p| p == m)));
        }
        absolute_paths(&mut doc, &base.dir);
        let path = out.join("pruned.toml");
        let body = toml::to_string(&doc).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() })?;
        std::fs::write(&path, body).map_err(|source| StudyError::Io { path: path.clone(), source })?;
        Some(path)
    };
    Ok(ProbeReport { rows, pruned_case })
}

impl std::fmt::Display for ProbeReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let full = self.rows.first();
        writeln!(f, "probe (first {:.0} % of the end time; change of the mean particle velocity at its end):", 100.0 * PROBE_SHARE)?;
        for r in &self.rows {
            let what = r.removed.as_deref().map_or("all listed forces".to_string(), |w| format!("without {w}"));
            match &r.error {
                Some(e) => writeln!(f, "  {what:<32} failed: {e}")?,
                None => {
                    let saved = full.map_or(0.0, |x| x.wall - r.wall);
                    let verdict = if r.removed.is_none() { "" } else if r.change < crate::scene::rules::NEGLIGIBLE { "NEGLIGIBLE: pruned" } else { "needed: kept" };
                    writeln!(f, "  {what:<32} wall {:>7.2} s (saves {saved:>6.2} s)  velocity change {:>8.3} %  {verdict}", r.wall, 100.0 * r.change)?;
                }
            }
        }
        match &self.pruned_case {
            Some(p) => write!(f, "  pruned case: {} (the case file itself is unchanged)", p.display()),
            None => write!(f, "  nothing to prune: every listed effect changes the motion by 1 % or more"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_measured_small_changes_are_pruned() {
        let row = |w: Option<&str>, change: f64, error: Option<&str>| ProbeRow { removed: w.map(String::from), wall: 1.0, v_end: [0.0; 3], change, error: error.map(String::from) };
        let rows = [row(None, 0.0, None), row(Some("Archimedes"), 0.003, None), row(Some("virtualMassForce"), 0.2, None), row(Some("MeiLift"), 0.0, Some("failed"))];
        assert_eq!(prunable(&rows, 0.01), ["Archimedes"]);
        // |(0.99, 0, 0) - (1, 0, 0)| / 1
        assert!((relative_change([1.0, 0.0, 0.0], [0.99, 0.0, 0.0]) - 0.01).abs() < 1e-12);
    }
}
