// SPDX-License-Identifier: GPL-3.0-or-later
//! What tandem reads from a user's LIGGGHTS script before anything runs: the multi-sphere
//! templates it defines (`fix ... particletemplate/multisphere`), the order of the fixes
//! that must come in a given order for the coupling to be right, and its `processors` grid.
//!
//! Only plain text is read: a line using LIGGGHTS variables (`${...}`, `v_`) where tandem needs a
//! value is reported as not readable, never guessed.

use std::path::{Path, PathBuf};

/// One `fix ID group particletemplate/multisphere ... spheres ... type T` of the script.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptTemplate {
    /// 1-based line of the fix in the script.
    pub line: usize,
    /// The multisphere type (`type T`).
    pub kind: u32,
    pub spheres: ScriptSpheres,
}

#[derive(Debug, Clone, PartialEq)]
pub enum ScriptSpheres {
    /// `spheres file F [scale S]`: the path as written, resolved against the script's directory.
    File { path: PathBuf, scale: f64 },
    /// `spheres x1 y1 z1 r1 ...`: the numbers.
    Inline(Vec<f64>),
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ScriptError {
    #[error("{}:{line}: particletemplate/multisphere: {what}", file.display())]
    Template { file: PathBuf, line: usize, what: String },
    #[error("{}:{line}: 'fix {fix} ... couple/cfd/force' comes after 'fix ... multisphere' (line {ms_line}): LIGGGHTS then applies the fluid forces to the clumps half a DEM step late (measured: the velocity change is (N - 1/2)/N of the right one); define the couple/cfd/force fix before fix multisphere", file.display())]
    FixOrder { file: PathBuf, line: usize, fix: String, ms_line: usize },
}

/// The script's lines with `&` continuations joined and comments removed, with their 1-based
/// first line numbers.
fn logical_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = vec![];
    let mut cur = String::new();
    let mut start = 0;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim_end();
        if cur.is_empty() {
            start = i + 1;
        }
        match line.strip_suffix('&') {
            Some(head) => {
                cur.push_str(head);
                cur.push(' ');
            }
            None => {
                cur.push_str(line);
                if !cur.trim().is_empty() {
                    out.push((start, std::mem::take(&mut cur)));
                }
                cur.clear();
            }
        }
    }
    if !cur.trim().is_empty() {
        out.push((start, cur));
    }
    out
}

/// The multisphere templates `script` (the text of `file`) defines.
pub fn templates(file: &Path, script: &str) -> Result<Vec<ScriptTemplate>, ScriptError> {
    let dir = file.parent().unwrap_or(Path::new("."));
    let mut out = vec![];
    for (line, text) in logical_lines(script) {
        let words: Vec<&str> = text.split_whitespace().collect();
        if words.first() != Some(&"fix") || words.get(3) != Some(&"particletemplate/multisphere") {
            continue;
        }
        let err = |what: String| ScriptError::Template { file: file.into(), line, what };
        let number = |w: Option<&&str>, what: &str| -> Result<f64, ScriptError> {
            let w = w.ok_or_else(|| err(format!("'{what}' has no value")))?;
            w.parse::<f64>().map_err(|_| err(format!("'{what}' is '{w}', not a number tandem can read (variables are not evaluated)")))
        };
        let pos = |key: &str| words.iter().position(|w| *w == key);
        let kind_at = pos("type").ok_or_else(|| err("no 'type T' keyword".into()))?;
        let kind = number(words.get(kind_at + 1), "type")?;
        if !(kind >= 1.0 && kind.fract() == 0.0) {
            return Err(err(format!("'type' is {kind}, expected a whole number >= 1")));
        }
        let sp = pos("spheres").ok_or_else(|| err("no 'spheres' keyword".into()))?;
        let spheres = if words.get(sp + 1) == Some(&"file") {
            let f = words.get(sp + 2).ok_or_else(|| err("'spheres file' has no file name".into()))?;
            let scale = if words.get(sp + 3) == Some(&"scale") { number(words.get(sp + 4), "scale")? } else { 1.0 };
            ScriptSpheres::File { path: dir.join(f), scale }
        } else {
            let n = pos("nspheres").map(|i| number(words.get(i + 1), "nspheres")).transpose()?.unwrap_or(0.0) as usize;
            let values = words.iter().skip(sp + 1).take(4 * n).map(|w| w.parse::<f64>()).collect::<Result<Vec<f64>, _>>();
            let values = values.map_err(|_| err("inline spheres that are not plain numbers (variables are not evaluated)".into()))?;
            if values.len() != 4 * n || n == 0 {
                return Err(err(format!("'nspheres {n}' but {} numbers after 'spheres'", values.len())));
            }
            ScriptSpheres::Inline(values)
        };
        out.push(ScriptTemplate { line, kind: kind as u32, spheres });
    }
    Ok(out)
}

/// Fails when a `couple/cfd/force` fix is defined after `fix multisphere` (see [`ScriptError::FixOrder`]).
pub fn check_fix_order(file: &Path, script: &str) -> Result<(), ScriptError> {
    let mut multisphere = None;
    for (line, text) in logical_lines(script) {
        let words: Vec<&str> = text.split_whitespace().collect();
        if words.first() != Some(&"fix") {
            continue;
        }
        match words.get(3).copied() {
            Some("multisphere") if multisphere.is_none() => multisphere = Some(line),
            Some(style) if style.starts_with("couple/cfd/force") => {
                if let Some(ms_line) = multisphere {
                    return Err(ScriptError::FixOrder { file: file.into(), line, fix: words.get(1).unwrap_or(&"?").to_string(), ms_line });
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Whether every `processors Px Py Pz` line of a script can be laid out on `ranks` ranks:
/// numbers multiply to `ranks`, or, with `*` entries, divide it (LIGGGHTS fills the `*`s).
pub fn grid_fits(script: &str, ranks: usize) -> Result<(), String> {
    for (no, line) in script.lines().enumerate() {
        let t: Vec<&str> = line.split('#').next().unwrap_or("").split_whitespace().collect();
        if t.first() != Some(&"processors") {
            continue;
        }
        let here = || format!("line {} '{}'", no + 1, line.trim());
        if t.len() < 4 {
            return Err(format!("{}: expected three grid entries", here()));
        }
        let mut product = 1usize;
        let mut free = false;
        for e in &t[1..4] {
            match *e {
                "*" => free = true,
                n => match n.parse::<usize>() {
                    Ok(v) if v > 0 => product *= v,
                    _ => return Err(format!("{}: grid entry '{n}' is neither a positive number nor *", here())),
                },
            }
        }
        let fits = if free { ranks % product == 0 } else { product == ranks };
        if !fits {
            let want = if free { format!("whose numbers divide {ranks}") } else { format!("of {ranks} ranks, e.g. 'processors {ranks} 1 1' or '* * *'") };
            return Err(format!("{} is a grid of {product}{} ranks; expected a grid {want}", here(), if free { " x *" } else { "" }));
        }
    }
    Ok(())
}

/// The script's first `processors Px Py Pz` line: its 1-based number, its text, and the number
/// of ranks it lays out (None when an entry is `*` or not a number: LIGGGHTS fills it in).
pub fn processors_grid(script: &str) -> Option<(usize, String, Option<usize>)> {
    script.lines().enumerate().find_map(|(no, line)| {
        let t: Vec<&str> = line.split('#').next().unwrap_or("").split_whitespace().collect();
        (t.first() == Some(&"processors") && t.len() >= 4).then(|| {
            let product = t[1..4].iter().try_fold(1usize, |p, e| e.parse::<usize>().ok().filter(|&v| v > 0).map(|v| p * v));
            (no + 1, line.trim().to_string(), product)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCRIPT: &str = "\
fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2500 nspheres 4 ntry 1000000 &
    spheres file data/cyl4.multisphere scale 0.001 type 1  # the cylinder
fix pts2 all particletemplate/multisphere 15485867 atom_type 1 density constant 2500 nspheres 2 ntry 100 spheres 0 0 0 1e-3 1.5e-3 0 0 1e-3 type 2
fix cfd2 all couple/cfd/force
fix ms all multisphere
";

    #[test]
    fn templates_are_read_from_file_and_inline_forms() {
        let t = templates(Path::new("/case/DEM/in.run"), SCRIPT).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0], ScriptTemplate { line: 1, kind: 1, spheres: ScriptSpheres::File { path: "/case/DEM/data/cyl4.multisphere".into(), scale: 0.001 } });
        assert_eq!(t[1].kind, 2);
        assert_eq!(t[1].spheres, ScriptSpheres::Inline(vec![0.0, 0.0, 0.0, 1e-3, 1.5e-3, 0.0, 0.0, 1e-3]));
    }

    #[test]
    fn variables_and_missing_keywords_are_named_not_guessed() {
        let e = templates(Path::new("in"), "fix p all particletemplate/multisphere 1 nspheres 2 spheres file ${f} scale ${s} type 1\n").unwrap_err();
        assert!(e.to_string().contains("in:1:") && e.to_string().contains("'scale' is '${s}'"), "{e}");
        let e = templates(Path::new("in"), "fix p all particletemplate/multisphere 1 nspheres 2 spheres file a\n").unwrap_err();
        assert!(e.to_string().contains("no 'type T'"), "{e}");
    }

    #[test]
    fn couple_cfd_force_after_multisphere_is_refused() {
        assert!(check_fix_order(Path::new("in"), SCRIPT).is_ok());
        let wrong = "fix ms all multisphere\nfix cfd all couple/cfd couple_every 10 mpi\nfix cfd2 all couple/cfd/force\n";
        let e = check_fix_order(Path::new("in"), wrong).unwrap_err();
        assert_eq!(e, ScriptError::FixOrder { file: "in".into(), line: 3, fix: "cfd2".into(), ms_line: 1 });
        let implicit = "fix ms all multisphere\nfix cfd2 all couple/cfd/force/implicit\n";
        assert!(check_fix_order(Path::new("in"), implicit).is_err());
    }

    #[test]
    fn grids_that_fit_and_grids_that_do_not() {
        assert!(grid_fits("atom_style granular\n", 2).is_ok(), "no processors line: LIGGGHTS chooses");
        assert!(grid_fits("processors 2 1 1\n", 2).is_ok());
        assert!(grid_fits("processors * 1 1\n", 4).is_ok());
        assert!(grid_fits("processors * * *\n", 3).is_ok());
        let e = grid_fits("units si\nprocessors 2 2 1 # split x and y\n", 2).unwrap_err();
        assert!(e.contains("line 2") && e.contains("grid of 4") && e.contains("2 ranks"), "{e}");
        let e = grid_fits("processors * 3 1\n", 2).unwrap_err();
        assert!(e.contains("divide 2"), "{e}");
        assert!(grid_fits("processors 2 x 1\n", 2).unwrap_err().contains("'x'"));
    }

    #[test]
    fn the_grid_a_script_lays_out() {
        assert_eq!(processors_grid("units si\n"), None);
        assert_eq!(processors_grid("units si\nprocessors 2 2 1 # x, y\n"), Some((2, "processors 2 2 1 # x, y".into(), Some(4))));
        assert_eq!(processors_grid("processors * 1 1\n"), Some((1, "processors * 1 1".into(), None)));
    }
}
