// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem scene CASE --probe`: prune by measurement. A short coupled probe (the first tenth of
//! the case's end time) runs with every listed force and measures each force's size against the
//! drag and the weight (the `force_magnitudes` monitor: |F| summed over spheres and steps); then
//! one probe runs without each force that is not the drag. A force is pruned when both say so:
//! its size is below `scene::rules::NEGLIGIBLE` of the larger of drag and weight, and leaving it
//! out moves the particles' mean velocity at the probe's end by less than that share. The pruned
//! case (those forces removed, nothing else changed) is written next to the probes and, when the
//! case has a check, both the case and the pruned case run in full with it: the report shows the
//! check's rows before and after and the wall time saved. Nothing is pruned silently: the user's
//! case file is never touched.

use crate::models::{self, ForceModel};
use crate::schedule::{self, RunOptions, FORCE_PREFIX};
use crate::study::{absolute_paths, StudyError};
use crate::tutorials::Verdict;
use std::path::{Path, PathBuf};

/// Share of the case's end time a probe runs.
pub const PROBE_SHARE: f64 = 0.1;

/// A force measured in the probe with every force listed.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceShare {
    pub word: String,
    /// sum |F| / sum |F_drag| and / sum m|g| over the probe's spheres and steps.
    pub of_drag: f64,
    pub of_weight: f64,
}

impl ForceShare {
    /// Size against the larger of drag and weight: a force below 1 % of the largest force on
    /// the particle changes the net force (at terminal velocity the drag balances the net
    /// weight, in a flow the drag carries the particle) by at most that share.
    pub fn of_largest(&self) -> f64 {
        let s = self.of_drag.min(self.of_weight);
        if s.is_nan() {
            self.of_drag.max(self.of_weight)
        } else {
            s
        }
    }
}

#[derive(Debug, Clone)]
pub struct ProbeRow {
    /// The force left out (None: the full case).
    pub removed: Option<String>,
    pub wall: f64,
    /// Mean particle velocity at the probe's end, m/s.
    pub v_end: [f64; 3],
    /// |v_end - v_end(full)| / |v_end(full)|.
    pub change: f64,
    /// The removed force's size in the full probe (None for the full case or a force the
    /// probe did not measure).
    pub share: Option<ForceShare>,
    pub error: Option<String>,
}

/// What the two measures say about one force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Small against drag and weight, and its removal does not change the motion: pruned.
    Prune,
    /// Small, but leaving it out changes the motion (e.g. near neutral buoyancy, where weight
    /// and Archimedes nearly cancel): kept.
    SmallButMatters,
    /// Not small: kept (whatever the velocity change says over the short probe).
    Needed,
}

/// Prune on the force ratio, confirmed by the velocity change.
pub fn decide(share: f64, change: f64, limit: f64) -> Decision {
    match (share < limit, change < limit) {
        (true, true) => Decision::Prune,
        (true, false) => Decision::SmallButMatters,
        (false, _) => Decision::Needed,
    }
}

/// The check's verdict on the case as written and on the pruned case, each run in full.
pub struct CheckRerun {
    pub before: Result<(Verdict, f64), String>,
    pub after: Result<(Verdict, f64), String>,
}

pub struct ProbeReport {
    pub rows: Vec<ProbeRow>,
    /// Every non-drag force measured in the probe with all forces.
    pub shares: Vec<ForceShare>,
    pub pruned_case: Option<PathBuf>,
    /// None: nothing pruned, or the case has no check.
    pub rerun: Option<CheckRerun>,
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The relative change of the mean velocity between two probes.
pub fn relative_change(full: [f64; 3], without: [f64; 3]) -> f64 {
    norm([without[0] - full[0], without[1] - full[1], without[2] - full[2]]) / norm(full).max(1e-300)
}

/// Which rows (not the full case, not failed) may be pruned: small by force ratio and by
/// velocity change. A row without a measured share is judged by its change alone.
pub fn prunable(rows: &[ProbeRow], limit: f64) -> Vec<String> {
    rows.iter()
        .filter(|r| r.error.is_none() && decide(r.share.as_ref().map_or(0.0, ForceShare::of_largest), r.change, limit) == Decision::Prune)
        .filter_map(|r| r.removed.clone())
        .collect()
}

struct Series {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn read_series(run: &Path) -> Result<Series, String> {
    let text = std::fs::read_to_string(run.join("series.csv")).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    let header = lines.next().ok_or("empty series.csv")?.split(',').map(String::from).collect();
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.trim().parse().unwrap_or(f64::NAN)).collect()).collect();
    if rows.is_empty() {
        return Err("no rows in series.csv".into());
    }
    Ok(Series { header, rows })
}

impl Series {
    fn col(&self, name: &str) -> Result<usize, String> {
        self.header.iter().position(|h| h.starts_with(name)).ok_or(format!("no column {name}"))
    }

    fn last_mean_velocity(&self) -> Result<[f64; 3], String> {
        let last = self.rows.last().ok_or("no rows")?;
        let at = |n: &str| self.col(n).map(|i| last.get(i).copied().unwrap_or(f64::NAN));
        Ok([at("v_mean_x")?, at("v_mean_y")?, at("v_mean_z")?])
    }

    /// A column summed over the rows.
    fn total(&self, name: &str) -> Result<f64, String> {
        let i = self.col(name)?;
        Ok(self.rows.iter().map(|r| r.get(i).copied().unwrap_or(f64::NAN)).sum())
    }

    /// Each listed word's share of drag and weight, from the force_magnitudes columns.
    fn shares(&self, words: &[String]) -> Result<Vec<ForceShare>, String> {
        let drag = self.total(&format!("{FORCE_PREFIX}drag "))?;
        let weight = self.total(&format!("{FORCE_PREFIX}weight "))?;
        words
            .iter()
            .map(|w| {
                let f = self.total(&format!("{FORCE_PREFIX}{w} "))?;
                Ok(ForceShare { word: w.clone(), of_drag: f / drag, of_weight: f / weight })
            })
            .collect()
    }
}

fn force_words(doc: &toml::Value) -> Vec<String> {
    doc.get("forces").and_then(|f| f.as_array()).map(|a| a.iter().map(|f| f.get("model").and_then(|m| m.as_str()).unwrap_or_default().to_string()).collect()).unwrap_or_default()
}

fn write_toml(doc: &toml::Value, path: &Path, case_file: &Path) -> Result<(), StudyError> {
    let body = toml::to_string(doc).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() })?;
    std::fs::write(path, body).map_err(|source| StudyError::Io { path: path.into(), source })
}

/// Runs a case in full with its check: the verdict and the wall time.
fn run_checked(case_file: &Path, run_dir: PathBuf, interrupt: Option<&'static std::sync::atomic::AtomicBool>) -> Result<(Verdict, f64), String> {
    let case = models::load_case(case_file).map_err(|e| e.to_string())?;
    let outcome = schedule::run_case(&case, &RunOptions::new(run_dir, interrupt), |_| {}).map_err(|e| e.to_string())?;
    let verdict = crate::tutorials::check(&case, &outcome.run_dir).ok_or("the case declares no [check]")?.map_err(|e| e.to_string())?;
    Ok((verdict, outcome.report.wall_seconds.total))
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
    let candidate_words: Vec<String> = candidates.iter().map(|i| words[*i].clone()).collect();
    let mut rows: Vec<ProbeRow> = vec![];
    let mut shares: Vec<ForceShare> = vec![];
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
                let mut monitors = vec!["particle_count".into(), "particle_mean_velocity".into()];
                if without.is_none() {
                    monitors.push("force_magnitudes".into());
                }
                o.insert("monitors".into(), toml::Value::Array(monitors));
                o.insert("particle_vtk_every".into(), toml::Value::Integer(0));
            }
            if let (Some(i), Some(f)) = (without, t.get_mut("forces").and_then(|f| f.as_array_mut())) {
                f.remove(*i);
            }
        }
        let variant = out.join(format!("probe-{k}.toml"));
        write_toml(&doc, &variant, case_file)?;
        let removed = without.map(|i| words[i].clone());
        let share = removed.as_ref().and_then(|w| shares.iter().find(|s| &s.word == w).cloned());
        // a case without this force may not be a valid case (model B needs Archimedes): kept
        let case = match models::load_case(&variant) {
            Ok(c) => c,
            Err(e) if without.is_some() => {
                log(&format!("probe: without {}: not a valid case ({e}): kept", removed.as_deref().unwrap_or_default()));
                rows.push(ProbeRow { removed, wall: f64::NAN, v_end: [f64::NAN; 3], change: f64::NAN, share, error: Some(format!("cannot be left out: {e}")) });
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        log(&format!("probe: {} ({} s of the case's {} s)", removed.as_deref().map_or("all listed forces".to_string(), |w| format!("without {w}")), base.spec.coupling.end_time * PROBE_SHARE, base.spec.coupling.end_time));
        let run_dir = out.join(format!("probe-{k}"));
        let measured = schedule::run_case(&case, &RunOptions::new(run_dir.clone(), interrupt), |_| {}).map_err(|e| e.to_string()).and_then(|o| Ok((o.report.wall_seconds.total, read_series(&o.run_dir)?)));
        let row = match measured {
            Ok((wall, series)) => match series.last_mean_velocity() {
                Ok(v) => {
                    if without.is_none() {
                        shares = series.shares(&candidate_words).map_err(|what| StudyError::Key { file: case_file.into(), key: "(probe)".into(), what: format!("the probe with all forces measured no force sizes: {what}") })?;
                    }
                    let change = rows.first().map_or(0.0, |full: &ProbeRow| relative_change(full.v_end, v));
                    ProbeRow { removed, wall, v_end: v, change, share, error: None }
                }
                Err(e) => ProbeRow { removed, wall, v_end: [f64::NAN; 3], change: f64::NAN, share, error: Some(e) },
            },
            Err(e) => ProbeRow { removed, wall: f64::NAN, v_end: [f64::NAN; 3], change: f64::NAN, share, error: Some(e) },
        };
        if row.removed.is_none() && row.error.is_some() {
            return Err(StudyError::Key { file: case_file.into(), key: "(probe)".into(), what: format!("the probe with all forces failed: {}", row.error.clone().unwrap_or_default()) });
        }
        rows.push(row);
        if interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
            break;
        }
    }
    write_shares(&out.join("probe.csv"), &rows, &shares)?;
    let prune = prunable(&rows, crate::scene::rules::NEGLIGIBLE);
    let mut report = ProbeReport { rows, shares, pruned_case: None, rerun: None };
    if prune.is_empty() {
        return Ok(report);
    }
    let mut doc = parse()?;
    if let Some(f) = doc.get_mut("forces").and_then(|f| f.as_array_mut()) {
        f.retain(|x| !x.get("model").and_then(|m| m.as_str()).is_some_and(|m| prune.iter().any(|p| p == m)));
    }
    absolute_paths(&mut doc, &base.dir);
    let path = out.join("pruned.toml");
    write_toml(&doc, &path, case_file)?;
    report.pruned_case = Some(path.clone());
    if base.spec.check.is_some() && !interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
        // The case as written, from a copy whose paths point back at the user's inputs.
        let mut as_written = parse()?;
        absolute_paths(&mut as_written, &base.dir);
        let written = out.join("case.toml");
        write_toml(&as_written, &written, case_file)?;
        log(&format!("probe: the case's check on the case as written ({} s)", base.spec.coupling.end_time));
        let before = run_checked(&written, out.join("check-case"), interrupt);
        log("probe: the case's check on the pruned case");
        let after = run_checked(&path, out.join("check-pruned"), interrupt);
        report.rerun = Some(CheckRerun { before, after });
    }
    Ok(report)
}

/// probe.csv: per non-drag force its measured share of drag and weight, the velocity change
/// without it and the decision.
fn write_shares(path: &Path, rows: &[ProbeRow], shares: &[ForceShare]) -> Result<(), StudyError> {
    let mut text = String::from("force,share_of_drag,share_of_weight,velocity_change,decision\n");
    for s in shares {
        let row = rows.iter().find(|r| r.removed.as_deref() == Some(&s.word));
        let change = row.map_or(f64::NAN, |r| r.change);
        let decision = match row {
            Some(r) if r.error.is_some() => "kept: cannot be left out",
            _ => decision_text(decide(s.of_largest(), change, crate::scene::rules::NEGLIGIBLE)),
        };
        text.push_str(&format!("{},{:e},{:e},{:e},{decision}\n", s.word, s.of_drag, s.of_weight, change));
    }
    std::fs::write(path, text).map_err(|source| StudyError::Io { path: path.into(), source })
}

fn decision_text(d: Decision) -> &'static str {
    match d {
        Decision::Prune => "NEGLIGIBLE: pruned",
        Decision::SmallButMatters => "small but its removal changes the motion: kept",
        Decision::Needed => "needed: kept",
    }
}

fn pct(x: f64) -> String {
    format!("{:.3} %", 100.0 * x)
}

impl std::fmt::Display for ProbeReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let limit = crate::scene::rules::NEGLIGIBLE;
        let full = self.rows.first();
        writeln!(f, "probe (first {:.0} % of the end time):", 100.0 * PROBE_SHARE)?;
        writeln!(f, "  force sizes with every force listed (|F| summed over spheres and steps):")?;
        for s in &self.shares {
            writeln!(f, "    {:<24} {:>10} of the drag, {:>10} of the weight", s.word, pct(s.of_drag), pct(s.of_weight))?;
        }
        writeln!(f, "  pruned when below {} of the larger of drag and weight AND its removal moves the mean velocity at the probe's end by less than {}:", pct(limit), pct(limit))?;
        for r in &self.rows {
            let what = r.removed.as_deref().map_or("all listed forces".to_string(), |w| format!("without {w}"));
            let size = r.share.as_ref().map_or(String::new(), |s| format!("  size {}", pct(s.of_largest())));
            match &r.error {
                Some(e) => writeln!(f, "  {what:<32} failed: {e}{size}")?,
                None => {
                    let saved = full.map_or(0.0, |x| x.wall - r.wall);
                    let verdict = match (&r.removed, &r.share) {
                        (None, _) => "",
                        (Some(_), Some(s)) => decision_text(decide(s.of_largest(), r.change, limit)),
                        (Some(_), None) => decision_text(decide(0.0, r.change, limit)),
                    };
                    writeln!(f, "  {what:<32} wall {:>7.2} s (saves {saved:>6.2} s)  velocity change {:>8.3} %{size}  {verdict}", r.wall, 100.0 * r.change)?;
                }
            }
        }
        match &self.pruned_case {
            Some(p) => write!(f, "  pruned case: {} (the case file itself is unchanged)", p.display())?,
            None => write!(f, "  nothing to prune: every listed effect is {} or more of drag or weight, or changes the motion by as much", pct(limit))?,
        }
        if let Some(r) = &self.rerun {
            writeln!(f)?;
            writeln!(f, "the case's check, run in full:")?;
            for (label, v) in [("as written", &r.before), ("pruned", &r.after)] {
                match v {
                    Ok((verdict, wall)) => {
                        writeln!(f, "  {label}: wall {wall:.2} s")?;
                        for row in &verdict.rows {
                            let err = if row.not_evaluated.is_some() { "n/a".to_string() } else { pct(row.rel_error()) };
                            writeln!(f, "    {:<56} run {:>13.6e} reference {:>13.6e} error {err:>10} {}", row.quantity, row.run, row.reference, if row.passed() { "pass" } else { "FAIL" })?;
                        }
                        writeln!(f, "    overall: {}", if verdict.passed() { "PASS" } else { "FAIL" })?;
                    }
                    Err(e) => writeln!(f, "  {label}: failed: {e}")?,
                }
            }
            if let (Ok((_, a)), Ok((_, b))) = (&r.before, &r.after) {
                write!(f, "  time saved by pruning: {:.2} s of {a:.2} s ({:.1} %; wall times on a shared machine are noisy)", a - b, 100.0 * (a - b) / a)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(w: Option<&str>, change: f64, share: Option<f64>, error: Option<&str>) -> ProbeRow {
        let share = share.map(|s| ForceShare { word: w.unwrap_or_default().into(), of_drag: s, of_weight: 2.0 * s });
        ProbeRow { removed: w.map(String::from), wall: 1.0, v_end: [0.0; 3], change, share, error: error.map(String::from) }
    }

    #[test]
    fn only_forces_small_by_size_and_by_effect_are_pruned() {
        let rows = [
            row(None, 0.0, None, None),
            row(Some("Archimedes"), 0.003, Some(0.003), None),
            row(Some("virtualMassForce"), 0.2, Some(0.003), None),
            row(Some("gradPForce"), 0.001, Some(0.5), None),
            row(Some("MeiLift"), 0.0, Some(0.0), Some("failed")),
        ];
        assert_eq!(prunable(&rows, 0.01), ["Archimedes"]);
        assert_eq!(decide(0.003, 0.2, 0.01), Decision::SmallButMatters);
        assert_eq!(decide(0.5, 0.001, 0.01), Decision::Needed);
        // |(0.99, 0, 0) - (1, 0, 0)| / 1
        assert!((relative_change([1.0, 0.0, 0.0], [0.99, 0.0, 0.0]) - 0.01).abs() < 1e-12);
        // the smaller share: against the larger of drag and weight
        assert_eq!(ForceShare { word: "x".into(), of_drag: 0.5, of_weight: 0.002 }.of_largest(), 0.002);
        // a sphere at rest (no drag yet) is judged against its weight
        assert_eq!(ForceShare { word: "x".into(), of_drag: f64::NAN, of_weight: 0.002 }.of_largest(), 0.002);
    }
}
