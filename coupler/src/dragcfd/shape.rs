// SPDX-License-Identifier: GPL-3.0-or-later
//! The particle of a dataset row, from a word: `sphere`, `chainN`, `cylinderN`, `square`,
//! `hexagon`, `torusN` (touching spheres, [`crate::clumps::shapes`]), any of them with
//! `@S` for the neighbour spacing S (centre distance over diameter, e.g. `cylinder4@0.6`), or
//! `file:PATH` (a tandem template). The word is stored in the dataset, so that the calibration
//! rebuilds the same spheres from it.

use std::path::Path;

use crate::clumps::shapes::{generate, Shape, SEED_RADIUS};
use crate::clumps::ClumpTemplate;

#[derive(Debug, Clone, PartialEq)]
pub struct ShapeSpec {
    /// The word it was given as.
    pub tag: String,
    pub template: ClumpTemplate,
}

#[derive(Debug, thiserror::Error)]
pub enum ShapeSpecError {
    #[error("shape '{word}': {msg} (expected sphere, chainN, cylinderN, square, hexagon, torusN, optionally @SPACING, or file:PATH)")]
    Word { word: String, msg: String },
    #[error("shape '{word}': {source}")]
    Shape { word: String, source: crate::clumps::shapes::ShapeError },
    #[error("shape '{word}': {source}")]
    Template { word: String, source: crate::clumps::template::TemplateError },
}

impl ShapeSpec {
    /// `base` resolves a relative `file:` path.
    pub fn parse(word: &str, base: &Path) -> Result<ShapeSpec, ShapeSpecError> {
        let bad = |msg: String| ShapeSpecError::Word { word: word.into(), msg };
        if let Some(path) = word.strip_prefix("file:") {
            let template = ClumpTemplate::from_file(&base.join(path)).map_err(|source| ShapeSpecError::Template { word: word.into(), source })?;
            return Ok(ShapeSpec { tag: word.into(), template });
        }
        let (name, spacing) = match word.split_once('@') {
            Some((n, s)) => (n, s.parse::<f64>().map_err(|_| bad(format!("spacing '{s}' is not a number")))?),
            None => (word, 1.0),
        };
        let digits = name.trim_start_matches(|c: char| c.is_ascii_alphabetic());
        let stem = &name[..name.len() - digits.len()];
        let n = || digits.parse::<usize>().map_err(|_| bad(format!("'{stem}' needs a number of spheres, e.g. {stem}4")));
        let shape = match stem {
            "sphere" if digits.is_empty() => Shape::Chain { n: 1 },
            "chain" => Shape::Chain { n: n()? },
            "cylinder" => Shape::Cylinder { n: n()? },
            "torus" => Shape::Torus { n: n()? },
            "square" if digits.is_empty() => Shape::Square,
            "hexagon" if digits.is_empty() => Shape::Hexagon,
            _ => return Err(bad(format!("unknown shape '{name}'"))),
        };
        let template = generate(shape, SEED_RADIUS, spacing).map_err(|source| ShapeSpecError::Shape { word: word.into(), source })?;
        Ok(ShapeSpec { tag: word.into(), template })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words() {
        let here = Path::new(".");
        assert_eq!(ShapeSpec::parse("sphere", here).unwrap().template.len(), 1);
        assert_eq!(ShapeSpec::parse("torus12", here).unwrap().template.len(), 12);
        let c = ShapeSpec::parse("cylinder4@0.6", here).unwrap();
        let dz = c.template.spheres[1].x[2] - c.template.spheres[0].x[2];
        assert!((dz - 0.6 * 2.0 * SEED_RADIUS).abs() < 1e-15);
        assert!(ShapeSpec::parse("chain", here).unwrap_err().to_string().contains("needs a number"));
        assert!(ShapeSpec::parse("cube", here).unwrap_err().to_string().contains("unknown shape 'cube'"));
    }
}
