// SPDX-License-Identifier: GPL-3.0-or-later
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error("{}: cannot read the case file: {source}", file.display())]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}:{line}: key '{key}': {what}", file.display())]
    Syntax { file: PathBuf, line: usize, key: String, what: String },
    #[error("{}: key '{key}': {what}", file.display())]
    Invalid { file: PathBuf, key: String, what: String },
}

impl CaseError {
    pub(super) fn from_toml(file: &std::path::Path, text: &str, e: serde_path_to_error::Error<toml::de::Error>) -> CaseError {
        let mut key = e.path().to_string();
        let inner = e.inner();
        // Newlines before the span + 1 (`lines().count()` of the prefix is one short when the span
        // starts a line).
        let line = inner.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1).unwrap_or(0);
        // serde names a missing field in the message but not in the path.
        let what = inner.message().trim().replace('\n', " ");
        if let Some(missing) = what.strip_prefix("missing field `").and_then(|r| r.split('`').next()) {
            key = if key == "." { missing.into() } else { format!("{key}.{missing}") };
        }
        // toml names a duplicate key and its table in the message: "duplicate key `k` in table `t`".
        if let Some(dup) = what.strip_prefix("duplicate key `").and_then(|r| r.split_once('`')) {
            let table = dup.1.strip_prefix(" in table `").and_then(|r| r.split('`').next()).filter(|t| !t.is_empty());
            key = table.map_or(dup.0.to_string(), |t| format!("{t}.{}", dup.0));
        }
        if key == "." {
            key = "(top level)".into();
        }
        CaseError::Syntax { file: file.into(), line, key, what }
    }
}

#[cfg(test)]
mod tests {
    use crate::case::Case;

    /// A key given twice is named with its table (toml reports it as a syntax error at the top
    /// level, which said nothing of which key), at the line of its second occurrence.
    #[test]
    fn a_duplicate_key_is_named_with_its_table() {
        let text = "[case]\nname = \"x\"\n[output]\nfluid_vtk = true\nfluid_vtk = false\n";
        let e = Case::from_str(text, std::path::Path::new("/nowhere/case.toml")).err().expect("must be refused").to_string();
        assert!(e.contains("case.toml:5") && e.contains("key 'output.fluid_vtk'") && e.contains("duplicate key"), "{e}");
    }
}
