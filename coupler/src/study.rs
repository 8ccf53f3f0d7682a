// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem study`: runs a case once per value of one or more keys (varied together) and shows
//! what accuracy costs in time: a table and a plot of the figure of merit (the case's reference
//! check: its largest relative error) against wall time.

use crate::schedule::{self, RunOptions};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("--vary '{0}': expected KEY=v1,v2,... (e.g. coupling.interval=10,50,100)")]
    Syntax(String),
    #[error("--vary: {a} has {na} values but {b} has {nb}; keys varied together need as many values each")]
    Lengths { a: String, na: usize, b: String, nb: usize },
    #[error("{}: key '{key}': {what}", file.display())]
    Key { file: PathBuf, key: String, what: String },
    #[error("{0}")]
    Case(#[from] crate::case::CaseError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("the case declares no [check]: a study needs its figure of merit")]
    NoCheck,
}

/// One `--vary KEY=v1,v2,...`.
#[derive(Debug, Clone)]
pub struct Vary {
    pub key: String,
    pub values: Vec<String>,
}

impl std::str::FromStr for Vary {
    type Err = StudyError;
    fn from_str(s: &str) -> Result<Vary, StudyError> {
        let (key, values) = s.split_once('=').ok_or_else(|| StudyError::Syntax(s.into()))?;
        let values: Vec<String> = split_top_level(values).into_iter().map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
        if key.trim().is_empty() || values.is_empty() {
            return Err(StudyError::Syntax(s.into()));
        }
        Ok(Vary { key: key.trim().into(), values })
    }
}

#[derive(Debug, Clone)]
pub struct StudyRow {
    pub label: String,
    pub wall: f64,
    pub cfd: f64,
    pub dem: f64,
    pub coupling: f64,
    /// Largest relative error of the check's rows (NaN when the run failed).
    pub merit: f64,
    pub passed: bool,
    pub run_dir: PathBuf,
    pub error: Option<String>,
}

/// Splits at commas outside braces, brackets and quotes, so that a value may be a TOML inline
/// table: `forces[0]={model = "MultiSphereDrag", coefficients = "unity"},{model = "HoelzerSommerfeldDrag"}`.
fn split_top_level(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut quoted, mut start) = (vec![], 0i32, false, 0);
    for (i, c) in s.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '{' | '[' if !quoted => depth += 1,
            '}' | ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// A value as TOML: an inline table, integer, float, boolean, else string.
fn typed(v: &str) -> toml::Value {
    if v.starts_with('{') {
        if let Ok(t) = toml::from_str::<toml::Table>(&format!("v = {v}")) {
            if let Some(table) = t.get("v") {
                return table.clone();
            }
        }
    }
    if let Ok(i) = v.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = v.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = v.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(v.into())
    }
}

/// Sets `a.b[2].c` in a TOML document; the key must exist up to its last part.
fn set_key(doc: &mut toml::Value, key: &str, value: toml::Value) -> Result<(), String> {
    let mut cur = doc;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let (name, index) = match part.split_once('[') {
            Some((n, rest)) => (n, Some(rest.trim_end_matches(']').parse::<usize>().map_err(|_| format!("bad index in '{part}'"))?)),
            None => (*part, None),
        };
        let last = i + 1 == parts.len();
        let table = cur.as_table_mut().ok_or_else(|| format!("'{name}' is not inside a table"))?;
        if last && index.is_none() {
            table.insert(name.into(), value);
            return Ok(());
        }
        let next = table.get_mut(name).ok_or_else(|| format!("no section '{name}' in the case"))?;
        cur = match index {
            Some(k) => next.as_array_mut().and_then(|a| a.get_mut(k)).ok_or_else(|| format!("no element {k} in '{name}'"))?,
            None => next,
        };
        if last {
            *cur = value;
            return Ok(());
        }
    }
    Ok(())
}

/// Makes the case's relative paths absolute from `dir` (the original case file's directory):
/// the input files, the clump templates, and a force parameter naming an existing file (e.g.
/// MultiSphereDrag's coefficient file; names like "unity" stay as they are).
fn absolute_paths(doc: &mut toml::Value, dir: &Path) {
    let abs = |v: &mut toml::Value, only_existing: bool| {
        if let toml::Value::String(p) = v {
            let path = Path::new(p.as_str());
            if path.is_relative() && (!only_existing || dir.join(path).is_file()) {
                *p = dir.join(path).display().to_string();
            }
        }
    };
    let Some(root) = doc.as_table_mut() else { return };
    for (section, key) in [("fluid", "case_dir"), ("dem", "script"), ("dem", "init_script"), ("dem", "resume_script"), ("check", "native_pressure_probes")] {
        if let Some(v) = root.get_mut(section).and_then(|t| t.get_mut(key)) {
            abs(v, false);
        }
    }
    if let Some(templates) = root.get_mut("clumps").and_then(|c| c.get_mut("templates")).and_then(|t| t.as_array_mut()) {
        for t in templates {
            if let Some(v) = t.get_mut("file") {
                abs(v, false);
            }
        }
    }
    if let Some(forces) = root.get_mut("forces").and_then(|f| f.as_array_mut()) {
        for f in forces.iter_mut().filter_map(|f| f.as_table_mut()) {
            for (k, v) in f.iter_mut() {
                if k != "model" {
                    abs(v, true);
                }
            }
        }
    }
}

/// Runs the study; every run directory and the study's table and plot go under `out`.
pub fn run_study(case_file: &Path, vary: &[Vary], out: &Path, interrupt: Option<&'static std::sync::atomic::AtomicBool>, mut log: impl FnMut(&str)) -> Result<Vec<StudyRow>, StudyError> {
    let base = crate::models::load_case(case_file)?;
    if base.spec.check.is_none() {
        return Err(StudyError::NoCheck);
    }
    let n = vary.first().map(|v| v.values.len()).unwrap_or(0);
    for v in vary {
        if v.values.len() != n {
            return Err(StudyError::Lengths { a: vary[0].key.clone(), na: n, b: v.key.clone(), nb: v.values.len() });
        }
    }
    let text = std::fs::read_to_string(case_file).map_err(|source| StudyError::Io { path: case_file.into(), source })?;
    std::fs::create_dir_all(out).map_err(|source| StudyError::Io { path: out.into(), source })?;
    let mut rows = Vec::new();
    for i in 0..n {
        let mut doc: toml::Value = toml::from_str(&text).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() })?;
        let mut label = Vec::new();
        for v in vary {
            set_key(&mut doc, &v.key, typed(&v.values[i])).map_err(|what| StudyError::Key { file: case_file.into(), key: v.key.clone(), what })?;
            label.push(format!("{}={}", v.key, v.values[i]));
        }
        let label = label.join(" ");
        // The variant lives in the study directory; its paths (varied or not) point back at the
        // user's inputs.
        absolute_paths(&mut doc, &base.dir);
        let variant = out.join(format!("case-{i}.toml"));
        let body = toml::to_string(&doc).map_err(|e| StudyError::Key { file: case_file.into(), key: "(file)".into(), what: e.to_string() })?;
        std::fs::write(&variant, body).map_err(|source| StudyError::Io { path: variant.clone(), source })?;
        let case = crate::models::load_case(&variant)?;
        let run_dir = out.join(format!("run-{i}"));
        log(&format!("study: run {}/{n}: {label}", i + 1));
        let opts = RunOptions { out_dir: run_dir.clone(), interrupt };
        let row = match schedule::run_case(&case, &opts, |_| {}) {
            Ok(outcome) => {
                let w = outcome.report.wall_seconds;
                let verdict = crate::tutorials::check(&case, &outcome.run_dir);
                let (merit, passed, error) = match verdict {
                    Some(Ok(v)) => (v.rows.iter().map(|r| r.rel_error()).fold(0.0, f64::max), v.passed(), None),
                    Some(Err(e)) => (f64::NAN, false, Some(e.to_string())),
                    None => (f64::NAN, false, Some("no check".into())),
                };
                StudyRow { label, wall: w.total, cfd: w.cfd, dem: w.dem, coupling: w.coupling, merit, passed, run_dir, error }
            }
            Err(e) => StudyRow { label, wall: f64::NAN, cfd: f64::NAN, dem: f64::NAN, coupling: f64::NAN, merit: f64::NAN, passed: false, run_dir, error: Some(e.to_string()) },
        };
        log(&format!("study:   wall {:.2} s, largest check error {:.3} %{}", row.wall, 100.0 * row.merit, if row.passed { "" } else { " (check failed)" }));
        rows.push(row);
        if interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
            break;
        }
    }
    write_table(out, &rows)?;
    let _ = crate::plot::trade_off(&out.join("study.svg"), &rows);
    Ok(rows)
}

fn write_table(out: &Path, rows: &[StudyRow]) -> Result<(), StudyError> {
    let path = out.join("study.csv");
    let mut t = String::from("variant,wall [s],cfd [s],dem [s],coupling [s],largest check error [-],check passed,run dir,error\n");
    for r in rows {
        t.push_str(&format!(
            "\"{}\",{:.4},{:.4},{:.4},{:.4},{:.6e},{},{},\"{}\"\n",
            r.label,
            r.wall,
            r.cfd,
            r.dem,
            r.coupling,
            r.merit,
            r.passed,
            r.run_dir.display(),
            r.error.clone().unwrap_or_default().replace('"', "'").replace('\n', " ")
        ));
    }
    std::fs::write(&path, t).map_err(|source| StudyError::Io { path, source })
}

/// The verdict: the cheapest variant that passes its check, against the most accurate one.
pub fn summary(rows: &[StudyRow]) -> String {
    let mut s = String::new();
    s.push_str(&format!("  {:<44} {:>9} {:>14}  check\n", "variant", "wall [s]", "largest error"));
    for r in rows {
        s.push_str(&format!("  {:<44} {:>9.2} {:>13.3}%  {}\n", r.label, r.wall, 100.0 * r.merit, if r.passed { "pass" } else { "FAIL" }));
    }
    let best_acc = rows.iter().filter(|r| r.merit.is_finite()).min_by(|a, b| a.merit.total_cmp(&b.merit));
    let cheapest_pass = rows.iter().filter(|r| r.passed).min_by(|a, b| a.wall.total_cmp(&b.wall));
    match (cheapest_pass, best_acc) {
        (Some(c), Some(b)) if c.label != b.label => s.push_str(&format!(
            "  best trade-off: {} passes at {:.2} s, {:.1}x faster than the most accurate ({}, {:.2} s), for {:.3} % instead of {:.3} % error",
            c.label,
            c.wall,
            b.wall / c.wall,
            b.label,
            b.wall,
            100.0 * c.merit,
            100.0 * b.merit
        )),
        (Some(c), _) => s.push_str(&format!("  best trade-off: {} is both the cheapest passing and the most accurate ({:.2} s, {:.3} %)", c.label, c.wall, 100.0 * c.merit)),
        (None, _) => s.push_str("  no variant passes its check"),
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_varied_value_may_be_an_inline_table_replacing_a_whole_force() {
        let v: Vary = r#"forces[0]={model = "MultiSphereDrag", coefficients = "unity"},{model = "HoelzerSommerfeldDrag"}"#.parse().unwrap();
        assert_eq!(v.values.len(), 2);
        let mut doc: toml::Value = toml::from_str("[[forces]]\nmodel = \"GanserClumpDrag\"\ndn = \"isometric\"\n[[forces]]\nmodel = \"Archimedes\"\n").unwrap();
        set_key(&mut doc, &v.key, typed(&v.values[0])).unwrap();
        let f0 = &doc["forces"][0];
        assert_eq!(f0["model"].as_str(), Some("MultiSphereDrag"));
        assert_eq!(f0["coefficients"].as_str(), Some("unity"));
        assert!(f0.get("dn").is_none(), "the whole table is replaced");
        assert_eq!(doc["forces"][1]["model"].as_str(), Some("Archimedes"));
        // plain lists still split at every comma
        let v: Vary = "coupling.interval=10,50,100".parse().unwrap();
        assert_eq!(v.values, ["10", "50", "100"]);
        assert_eq!(typed("50"), toml::Value::Integer(50));
    }

    #[test]
    fn a_variant_keeps_its_varied_paths_resolved_from_the_original_case() {
        let dir = std::env::temp_dir().join(format!("tandem-study-paths-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("DEM")).unwrap();
        std::fs::write(dir.join("w.toml"), "").unwrap();
        let mut doc: toml::Value = toml::from_str(
            "[fluid]\ncase_dir = \"CFD\"\n[dem]\nscript = \"DEM/in.b\"\n[clumps]\ntemplates = [{ type = 1, file = \"DEM/t.multisphere\" }]\n[[forces]]\nmodel = \"MultiSphereDrag\"\ncoefficients = \"w.toml\"\n[[forces]]\nmodel = \"MultiSphereDrag\"\ncoefficients = \"unity\"\n",
        )
        .unwrap();
        absolute_paths(&mut doc, &dir);
        let s = |v: &toml::Value| v.as_str().unwrap().to_string();
        assert_eq!(s(&doc["dem"]["script"]), dir.join("DEM/in.b").display().to_string(), "the varied script, not the base's");
        assert_eq!(s(&doc["fluid"]["case_dir"]), dir.join("CFD").display().to_string());
        assert_eq!(s(&doc["clumps"]["templates"][0]["file"]), dir.join("DEM/t.multisphere").display().to_string());
        assert_eq!(s(&doc["forces"][0]["coefficients"]), dir.join("w.toml").display().to_string());
        assert_eq!(s(&doc["forces"][1]["coefficients"]), "unity");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
