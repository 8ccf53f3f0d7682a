// SPDX-License-Identifier: GPL-3.0-or-later
//! The scene report: the numbers, what each implies, and a verdict line.

/// What a finding says about the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Within the range that makes it right.
    Fine,
    /// Worth knowing; nothing to change.
    Note,
    /// A listed effect too small to matter: it may be pruned.
    Negligible,
    /// Costs accuracy: a setting or model outside its range.
    Warn,
    /// An effect the scene needs that the case does not list.
    Missing,
    /// The settings are unstable for this scene.
    Unstable,
}

impl Kind {
    fn label(self) -> &'static str {
        match self {
            Kind::Fine => "ok",
            Kind::Note => "note",
            Kind::Negligible => "NEGLIGIBLE",
            Kind::Warn => "WARN",
            Kind::Missing => "MISSING",
            Kind::Unstable => "UNSTABLE",
        }
    }
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct Finding {
    /// Short name of what is judged ("drag law range", "coupling interval", ...).
    pub topic: &'static str,
    pub kind: Kind,
    /// The number(s) that say so.
    pub number: String,
    /// What follows, and what to do.
    pub says: String,
    /// The case word concerned, when an effect is missing or negligible.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effect: Option<String>,
}

impl Finding {
    pub fn new(topic: &'static str, kind: Kind, number: impl Into<String>, says: impl Into<String>) -> Finding {
        Finding { topic, kind, number: number.into(), says: says.into(), effect: None }
    }
    pub fn effect(mut self, word: &str) -> Finding {
        self.effect = Some(word.to_string());
        self
    }
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct SceneReport {
    pub case: String,
    /// The scene's numbers, one line each ("particles: 1 sphere, d = 100 um, ...").
    pub numbers: Vec<String>,
    pub findings: Vec<Finding>,
    /// Particle speed above which the run is taken as diverging, m/s (10 x the fastest the
    /// scene allows); `None` without a drag law.
    pub speed_bound: Option<f64>,
    pub unknown: Vec<String>,
}

impl SceneReport {
    pub fn count(&self, kind: Kind) -> usize {
        self.findings.iter().filter(|f| f.kind == kind).count()
    }

    /// One line: the worst kind found and how many of each.
    pub fn verdict(&self) -> String {
        let (u, m, w, n) = (self.count(Kind::Unstable), self.count(Kind::Missing), self.count(Kind::Warn), self.count(Kind::Negligible));
        let head = if u > 0 {
            "UNSTABLE settings"
        } else if m > 0 || w > 0 {
            "runs, at a cost in accuracy"
        } else {
            "fit for this scene"
        };
        format!("verdict: {head} ({u} unstable, {m} missing effect(s), {w} warning(s), {n} negligible listed effect(s))")
    }

    /// The findings that call for action (unstable, missing, warnings, negligible effects).
    pub fn actionable(&self) -> impl Iterator<Item = &Finding> {
        self.findings.iter().filter(|f| f.kind >= Kind::Negligible)
    }

    /// What `tandem run` prints before it starts: the verdict and the findings that call for
    /// action.
    pub fn brief(&self) -> Vec<String> {
        let mut lines = vec![format!("scene: {}", self.verdict())];
        for f in self.actionable() {
            lines.push(format!("scene:   {:<10} {}: {} -> {}", f.kind.label(), f.topic, f.number, f.says));
        }
        lines
    }
}

impl std::fmt::Display for SceneReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "scene of {}", self.case)?;
        for n in &self.numbers {
            writeln!(f, "  {n}")?;
        }
        writeln!(f, "  findings:")?;
        let mut sorted: Vec<&Finding> = self.findings.iter().collect();
        sorted.sort_by(|a, b| b.kind.cmp(&a.kind));
        for x in sorted {
            writeln!(f, "  {:<10} {}: {}", x.kind.label(), x.topic, x.number)?;
            writeln!(f, "             {}", x.says)?;
        }
        for u in &self.unknown {
            writeln!(f, "  not known: {u}")?;
        }
        write!(f, "  {}", self.verdict())
    }
}
