// SPDX-License-Identifier: GPL-3.0-or-later
//! Reference checks of the tutorials: each reads a finished run, compares it with references that
//! do not move with the quantity under test and says whether the tolerances hold. Every row says
//! what it tests (the coupling, the model, or both), where its reference comes from and why its
//! tolerance is what it is; a row the run cannot answer says why instead of passing or failing.

pub mod bed_exchange;
pub mod bed_image;
pub mod clump_settling;
pub mod packed_bed;
pub mod published_drag;
pub mod settling;
pub mod spout_bed;
pub mod spout_bed_runs;

use crate::case::{Case, CheckSpec};
use std::path::Path;

/// The verdict of a tutorial's check, printable as a table.
#[derive(Debug, Clone)]
pub struct Verdict {
    pub title: String,
    pub rows: Vec<Row>,
    /// Effects of the run the references leave out, and why that is right (or that it is not).
    pub notes: Vec<String>,
}

/// What a wrong value in a row points at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tests {
    /// The reference uses the run's own models: a miss is the coupling (exchange, fluid solve,
    /// time stepping), not the models.
    Coupling,
    /// The reference is the model's published form (or a published correlation), evaluated
    /// apart from the coupler's code: a miss is the model or its code, as the coupling applies it.
    Law,
    /// The coupled result against an independent reference that also depends on how well a
    /// simplified model (e.g. a 1-D bed) stands for the coupled flow.
    Both,
}

impl Tests {
    fn label(self) -> &'static str {
        match self {
            Tests::Coupling => "coupling",
            Tests::Law => "law",
            Tests::Both => "coupling+law",
        }
    }
}

/// Where a row's reference value comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A formula the check evaluates itself, written apart from the coupler's models.
    IndependentFormula(String),
    /// A published correlation or number.
    Published(String),
    /// What native CFDEMcoupling produced on the same case.
    NativeCfdem(String),
    /// The coupler's own models (e.g. its drag law integrated by the check).
    ThisCode(String),
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::IndependentFormula(s) => write!(f, "independent formula: {s}"),
            Source::Published(s) => write!(f, "published: {s}"),
            Source::NativeCfdem(s) => write!(f, "native CFDEM output: {s}"),
            Source::ThisCode(s) => write!(f, "this code: {s}"),
        }
    }
}

/// How a row's run value is judged against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Judged {
    /// |run - reference| / |reference| <= tolerance.
    Close,
    /// run <= reference (a bound the physics sets, e.g. no particle faster than the jet).
    AtMost,
    /// run > reference (strictly: e.g. a void fraction above 0).
    Above,
}

#[derive(Debug, Clone)]
pub struct Row {
    pub quantity: String,
    pub unit: String,
    pub run: f64,
    pub reference: f64,
    /// Relative tolerance on |run - reference| / |reference| (rows judged `Close`).
    pub tolerance: f64,
    pub judged: Judged,
    pub tests: Tests,
    pub source: Source,
    /// Why the tolerance is what it is.
    pub why: String,
    /// Set when the run cannot answer this row (it then neither passes nor fails), with the reason.
    pub not_evaluated: Option<String>,
}

impl Row {
    // one argument per column of the printed row
    #[allow(clippy::too_many_arguments)]
    pub fn new(quantity: impl Into<String>, unit: &str, run: f64, reference: f64, tolerance: f64, tests: Tests, source: Source, why: impl Into<String>) -> Row {
        Row { quantity: quantity.into(), unit: unit.into(), run, reference, tolerance, judged: Judged::Close, tests, source, why: why.into(), not_evaluated: None }
    }

    /// A row that passes when `run <= bound` (NaN never passes); `why` says where the bound comes from.
    pub fn at_most(quantity: impl Into<String>, unit: &str, run: f64, bound: f64, tests: Tests, source: Source, why: impl Into<String>) -> Row {
        Row { judged: Judged::AtMost, ..Row::new(quantity, unit, run, bound, 0.0, tests, source, why) }
    }

    /// A row that passes when `run > bound` (NaN never passes).
    pub fn above(quantity: impl Into<String>, unit: &str, run: f64, bound: f64, tests: Tests, source: Source, why: impl Into<String>) -> Row {
        Row { judged: Judged::Above, ..Row::new(quantity, unit, run, bound, 0.0, tests, source, why) }
    }

    /// This row cannot be answered by the run, for `reason`.
    pub fn not_evaluated(mut self, reason: impl Into<String>) -> Row {
        self.not_evaluated = Some(reason.into());
        self
    }

    /// The relative error of a `Close` row; for a bound, 0 when it holds and infinity when not
    /// (a bound has no scale to be off by).
    pub fn rel_error(&self) -> f64 {
        if self.not_evaluated.is_some() {
            return f64::NAN;
        }
        match self.judged {
            Judged::Close => (self.run - self.reference).abs() / self.reference.abs(),
            Judged::AtMost | Judged::Above => {
                if self.bound_holds() {
                    0.0
                } else {
                    f64::INFINITY
                }
            }
        }
    }

    fn bound_holds(&self) -> bool {
        match self.judged {
            Judged::Close => false,
            Judged::AtMost => self.run <= self.reference,
            Judged::Above => self.run > self.reference,
        }
    }

    /// An evaluated row passes when its error is within the tolerance, or its bound holds (NaN
    /// never passes).
    pub fn passed(&self) -> bool {
        self.not_evaluated.is_some()
            || match self.judged {
                Judged::Close => self.rel_error() <= self.tolerance,
                Judged::AtMost | Judged::Above => self.bound_holds(),
            }
    }
}

impl Verdict {
    /// All evaluated rows pass, and at least one row was evaluated.
    pub fn passed(&self) -> bool {
        self.rows.iter().all(Row::passed) && self.rows.iter().any(|r| r.not_evaluated.is_none())
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{}", self.title)?;
        let labels: Vec<String> = self.rows.iter().map(|r| format!("{} [{}]", r.quantity, r.unit)).collect();
        let w = labels.iter().map(|l| l.chars().count()).max().unwrap_or(8).max(8);
        writeln!(f, "  {:>2}  {:<w$} {:>13} {:>13} {:>9} {:>6}  {:<6}  tests", "#", "quantity", "run", "reference", "error", "tol", "result")?;
        for (i, (r, label)) in self.rows.iter().zip(&labels).enumerate() {
            let (err, result) = match (r.not_evaluated.as_ref(), r.judged) {
                (Some(_), _) => ("-".to_string(), "n/a"),
                (None, Judged::Close) => (format!("{:.3}%", 100.0 * r.rel_error()), if r.passed() { "pass" } else { "FAIL" }),
                (None, _) => ("-".to_string(), if r.passed() { "pass" } else { "FAIL" }),
            };
            let tol = match r.judged {
                Judged::Close => format!("{:.1}%", 100.0 * r.tolerance),
                Judged::AtMost => "<= ref".to_string(),
                Judged::Above => "> ref".to_string(),
            };
            writeln!(
                f,
                "  {:>2}  {:<w$} {:>13.6e} {:>13.6e} {:>9} {:>6}  {:<6}  {}",
                i + 1,
                label,
                r.run,
                r.reference,
                err,
                tol,
                result,
                r.tests.label()
            )?;
        }
        writeln!(f, "  where each reference comes from, and why its tolerance:")?;
        for (i, r) in self.rows.iter().enumerate() {
            writeln!(f, "  {:>2}  {}", i + 1, r.source)?;
            writeln!(f, "      tolerance: {}", r.why)?;
            if let Some(reason) = &r.not_evaluated {
                writeln!(f, "      not evaluated: {reason}")?;
            }
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        let evaluated = self.rows.iter().filter(|r| r.not_evaluated.is_none()).count();
        if evaluated == 0 {
            return write!(f, "  overall: FAIL (no row could be evaluated)");
        }
        write!(f, "  overall: {}", if self.passed() { "PASS" } else { "FAIL" })?;
        if evaluated < self.rows.len() {
            write!(f, " ({evaluated} of {} rows evaluated)", self.rows.len())?;
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    #[error("{}: {what}", path.display())]
    Data { path: std::path::PathBuf, what: String },
    #[error("{0}")]
    Model(String),
}

/// Runs the case's check, if it declares one.
pub fn check(case: &Case, run_dir: &Path) -> Option<Result<Verdict, CheckError>> {
    match case.spec.check.as_ref()? {
        CheckSpec::Settling { particle_density, particle_diameter } => {
            Some(settling::check(case, run_dir, *particle_density, *particle_diameter))
        }
        CheckSpec::PackedBed { particle_density, bed_radius, native_pressure_probes } => {
            let native = native_pressure_probes.as_ref().map(|p| if p.is_absolute() { p.clone() } else { case.dir.join(p) });
            Some(packed_bed::check(case, run_dir, *particle_density, *bed_radius, native.as_deref()))
        }
        CheckSpec::ClumpSettling { particle_density } => Some(clump_settling::check(case, run_dir, *particle_density)),
        CheckSpec::SpoutBed(c) => Some(spout_bed::check(case, run_dir, c)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(run: f64, reference: f64) -> Row {
        Row::new("x", "m", run, reference, 0.01, Tests::Coupling, Source::ThisCode("t".into()), "because")
    }

    #[test]
    fn a_row_passes_within_its_tolerance_and_nan_never_passes() {
        assert!(row(1.005, 1.0).passed());
        assert!(!row(1.02, 1.0).passed());
        assert!(!row(f64::NAN, 1.0).passed());
        assert!(!row(1.0, f64::NAN).passed());
    }

    #[test]
    fn rows_not_evaluated_neither_pass_nor_fail_but_a_verdict_needs_one_evaluated_row() {
        let skipped = row(f64::NAN, 1.0).not_evaluated("the run ends too early");
        let v = Verdict { title: "t".into(), rows: vec![skipped.clone(), row(1.0, 1.0)], notes: vec![] };
        assert!(v.passed());
        let text = v.to_string();
        assert!(text.contains("n/a") && text.contains("not evaluated: the run ends too early") && text.contains("(1 of 2 rows evaluated)"), "{text}");
        let none = Verdict { title: "t".into(), rows: vec![skipped], notes: vec![] };
        assert!(!none.passed());
        assert!(none.to_string().contains("overall: FAIL (no row could be evaluated)"));
    }

    #[test]
    fn bound_rows_hold_or_fail_on_their_side_only() {
        let src = || Source::IndependentFormula("jet".into());
        assert!(Row::at_most("v", "m/s", 43.0, 43.5, Tests::Coupling, src(), "b").passed());
        assert!(Row::at_most("lost", "-", 0.0, 0.0, Tests::Coupling, src(), "b").passed());
        assert!(!Row::at_most("v", "m/s", 44.0, 43.5, Tests::Coupling, src(), "b").passed());
        assert!(!Row::at_most("v", "m/s", f64::NAN, 43.5, Tests::Coupling, src(), "b").passed());
        assert!(Row::above("eps", "-", 0.3, 0.0, Tests::Coupling, src(), "b").passed());
        assert!(!Row::above("eps", "-", 0.0, 0.0, Tests::Coupling, src(), "b").passed());
        assert!(!Row::above("eps", "-", f64::NAN, 0.0, Tests::Coupling, src(), "b").passed());
        let failed = Row::at_most("v", "m/s", 50.0, 43.5, Tests::Coupling, src(), "b");
        assert_eq!(failed.rel_error(), f64::INFINITY);
        let v = Verdict { title: "t".into(), rows: vec![failed, Row::above("eps", "-", 0.3, 0.0, Tests::Coupling, src(), "b")], notes: vec![] };
        let text = v.to_string();
        assert!(text.contains("<= ref") && text.contains("> ref") && text.contains("FAIL") && text.ends_with("overall: FAIL"), "{text}");
    }

    #[test]
    fn every_row_prints_what_it_tests_and_where_its_reference_comes_from() {
        let v = Verdict {
            title: "t".into(),
            rows: vec![
                row(1.0, 1.0),
                Row::new("y", "Pa", 2.0, 1.0, 0.1, Tests::Law, Source::Published("Ergun (1952)".into()), "Ergun's scatter"),
            ],
            notes: vec!["virtual mass left out".into()],
        };
        let text = v.to_string();
        assert!(text.contains("coupling") && text.contains("law") && text.contains("FAIL"), "{text}");
        assert!(text.contains("this code: t") && text.contains("published: Ergun (1952)") && text.contains("tolerance: Ergun's scatter"), "{text}");
        assert!(text.contains("note: virtual mass left out") && text.ends_with("overall: FAIL"), "{text}");
    }
}
