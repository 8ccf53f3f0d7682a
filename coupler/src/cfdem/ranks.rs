// SPDX-License-Identifier: GPL-3.0-or-later
//! How many MPI ranks an imported CFDEM case runs on. CFDEM's own layout is the fluid case's
//! decomposeParDict (OpenFOAM's subdomains) and the coupled script's `processors` grid
//! (LIGGGHTS), both started by one `mpirun -np N`; tandem runs the two codes as separate
//! programs (`fluid.ranks`, `dem.ranks`). The import runs serially unless asked: a CFDEM
//! tutorial's 4 ranks on a 2-core machine oversubscribe it.

use super::Found;
use crate::foamdict::{Dict, Origin};
use std::path::Path;
use std::sync::Arc;

/// What `tandem import-cfdem --ranks` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImportRanks {
    /// One rank for each code (the processors grid becomes 1 1 1 in the run copy).
    #[default]
    Serial,
    /// CFDEM's layout: the decomposeParDict's subdomains and the processors grid's ranks.
    AsCase,
    /// N ranks for each code; the case's decomposition and grid must fit N.
    Each(usize),
}

impl std::str::FromStr for ImportRanks {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "serial" => Ok(ImportRanks::Serial),
            "case" => Ok(ImportRanks::AsCase),
            n => match n.parse::<usize>() {
                Ok(n) if n > 0 => Ok(ImportRanks::Each(n)),
                _ => Err(format!("'{s}': expected 'serial', 'case' (CFDEM's own layout) or a number of ranks > 0")),
            },
        }
    }
}

/// The case's parallel layout as written.
struct Layout {
    /// numberOfSubdomains of CFD/system/decomposeParDict, and where it stands.
    subdomains: Option<(usize, Origin)>,
    /// The coupled script's processors line: where, its text, the ranks it lays out (None: a `*`).
    grid: Option<(Origin, String, Option<usize>)>,
}

fn layout(cfd: &Path, dem_script: &Path, script: &str, found: &mut Found) -> Layout {
    let dict_path = cfd.join("system/decomposeParDict");
    let subdomains = if dict_path.is_file() {
        match Dict::read(&dict_path) {
            Ok(d) => match (d.label("numberOfSubdomains"), d.get("numberOfSubdomains")) {
                (Ok(n), Some(e)) if n > 0 => Some((n as usize, e.origin.clone())),
                _ => {
                    found.bad(Origin::new(Arc::from(dict_path.as_path()), 0), "numberOfSubdomains: expected a number of subdomains > 0");
                    None
                }
            },
            Err(e) => {
                found.bad(Origin::new(Arc::from(dict_path.as_path()), 0), e.to_string());
                None
            }
        }
    } else {
        None
    };
    let grid = crate::dem_script::processors_grid(script).map(|(line, text, n)| (Origin::new(Arc::from(dem_script), line), text, n));
    Layout { subdomains, grid }
}

/// (fluid.ranks, dem.ranks) for the import; what cannot be laid out as asked goes to `found.bad`
/// naming the file and line, the choice and CFDEM's layout to `found.note`.
pub(super) fn choose(want: ImportRanks, cfd: &Path, dem_script: &Path, found: &mut Found) -> (usize, usize) {
    let script = std::fs::read_to_string(dem_script).unwrap_or_default();
    let Layout { subdomains, grid } = layout(cfd, dem_script, &script, found);
    let cfdem = describe(&subdomains, &grid);
    match want {
        ImportRanks::Serial => {
            if let Some(c) = cfdem {
                found.note(format!("ranks: CFDEM runs this case on {c}; imported serial (fluid.ranks = dem.ranks = 1, the grid becomes 'processors 1 1 1' in the run copy): import with --ranks case for CFDEM's layout, or --ranks N"));
            }
            (1, 1)
        }
        ImportRanks::AsCase => {
            let fluid = subdomains.as_ref().map_or(1, |(n, _)| *n);
            let dem = match &grid {
                None => 1,
                Some((_, _, Some(n))) => *n,
                // A grid with '*' adapts: as many ranks as the fluid's, if they fit.
                Some((at, text, None)) => match crate::dem_script::grid_fits(&script, fluid) {
                    Ok(()) => fluid,
                    Err(_) => {
                        found.bad(at.clone(), format!("'{text}' leaves the rank count to LIGGGHTS: --ranks case cannot tell it; use --ranks N"));
                        1
                    }
                },
            };
            found.note(format!("ranks: as CFDEM, fluid.ranks = {fluid}, dem.ranks = {dem}{}{}", cfdem.map(|c| format!(" ({c})")).unwrap_or_default(), oversubscribed(fluid.max(dem))));
            (fluid, dem)
        }
        ImportRanks::Each(n) => {
            if let Some((m, at)) = &subdomains {
                if *m != n {
                    found.bad(at.clone(), format!("numberOfSubdomains {m}, but --ranks {n}: set it to {n} (or remove the file: tandem then decomposes along the mesh's longest axis)"));
                }
            }
            if let (Some((at, _, _)), Err(why)) = (&grid, crate::dem_script::grid_fits(&script, n)) {
                found.bad(at.clone(), format!("--ranks {n}, but {why}"));
            }
            found.note(format!("ranks: fluid.ranks = dem.ranks = {n} (--ranks {n}){}", oversubscribed(n)));
            (n, n)
        }
    }
}

/// "4 MPI ranks (CFD/system/decomposeParDict:18 numberOfSubdomains 4; DEM/in.liggghts_run:12
/// 'processors 2 2 1')", or None for a serial layout.
fn describe(subdomains: &Option<(usize, Origin)>, grid: &Option<(Origin, String, Option<usize>)>) -> Option<String> {
    let n = subdomains.as_ref().map(|(n, _)| *n).or_else(|| grid.as_ref().and_then(|g| g.2)).unwrap_or(1);
    let parallel_grid = grid.as_ref().is_some_and(|g| g.2 != Some(1));
    if n <= 1 && !parallel_grid {
        return None;
    }
    let mut parts = vec![];
    if let Some((m, at)) = subdomains {
        parts.push(format!("{at} numberOfSubdomains {m}"));
    }
    if let Some((at, text, _)) = grid {
        parts.push(format!("{at} '{text}'"));
    }
    Some(format!("{n} MPI ranks ({})", parts.join("; ")))
}

/// A warning when each code would have more ranks than the machine has cores.
fn oversubscribed(ranks: usize) -> String {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if ranks > cores {
        format!("; this machine has {cores} core(s): the ranks will share them (slower than fewer ranks)")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::ImportRanks;
    use crate::cfdem::{import, import_with, ImportError};
    use std::path::{Path, PathBuf};

    /// A copy of CFDEM's ErgunTestMPI (4 ranks: numberOfSubdomains 4, processors 2 2 1), with
    /// `edit` applied to (file, text).
    fn ergun(name: &str, edit: impl Fn(&str, String) -> String) -> PathBuf {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/cfdem-cases/ErgunTestMPI");
        let dir = std::env::temp_dir().join(format!("tandem-import-ranks-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        for entry in walk(&src) {
            let to = dir.join(entry.strip_prefix(&src).unwrap());
            std::fs::create_dir_all(to.parent().unwrap()).unwrap();
            let rel = entry.strip_prefix(&src).unwrap().to_string_lossy().into_owned();
            match std::fs::read_to_string(&entry) {
                Ok(t) => std::fs::write(&to, edit(&rel, t)).unwrap(),
                Err(_) => {
                    std::fs::copy(&entry, &to).unwrap();
                }
            }
        }
        dir
    }

    fn walk(d: &Path) -> Vec<PathBuf> {
        let mut out = vec![];
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p);
            }
        }
        out
    }

    fn problems(e: ImportError) -> Vec<String> {
        match e {
            ImportError::Unsupported(list) => list.into_iter().map(|(o, w)| format!("{o}: {w}")).collect(),
            other => panic!("expected the list of problems, got {other}"),
        }
    }

    #[test]
    fn an_imported_case_runs_serially_unless_asked_and_says_how_cfdem_ran_it() {
        let dir = ergun("as-shipped", |_, t| t);
        let serial = import(&dir).unwrap();
        assert_eq!((serial.spec.fluid.ranks, serial.spec.dem.ranks), (1, 1));
        let note = serial.notes.iter().find(|n| n.starts_with("ranks:")).expect("a note on the ranks");
        assert!(note.contains("4 MPI ranks") && note.contains("decomposeParDict:") && note.contains("numberOfSubdomains 4") && note.contains("in.liggghts_run:12") && note.contains("--ranks case"), "{note}");

        let as_case = import_with(&dir, ImportRanks::AsCase).unwrap();
        assert_eq!((as_case.spec.fluid.ranks, as_case.spec.dem.ranks), (4, 4));

        // 2 ranks do not fit the case's 4 subdomains nor its 2 x 2 x 1 grid: both named.
        let p = problems(import_with(&dir, ImportRanks::Each(2)).unwrap_err());
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].contains("decomposeParDict:") && p[0].contains("numberOfSubdomains 4, but --ranks 2"), "{p:?}");
        assert!(p[1].contains("in.liggghts_run:12") && p[1].contains("grid of 4 ranks"), "{p:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_case_laid_out_for_two_ranks_imports_on_two() {
        let dir = ergun("two", |file, t| match file {
            "CFD/system/decomposeParDict" => t.replace("numberOfSubdomains  4;", "numberOfSubdomains  2;"),
            "DEM/in.liggghts_run" => t.replace("processors      2 2 1", "processors      * 1 1"),
            _ => t,
        });
        let two = import_with(&dir, ImportRanks::Each(2)).unwrap();
        assert_eq!((two.spec.fluid.ranks, two.spec.dem.ranks), (2, 2));
        // '*' takes the fluid's count when it fits.
        let as_case = import_with(&dir, ImportRanks::AsCase).unwrap();
        assert_eq!((as_case.spec.fluid.ranks, as_case.spec.dem.ranks), (2, 2));
        assert!("serial".parse::<ImportRanks>() == Ok(ImportRanks::Serial) && "3".parse::<ImportRanks>() == Ok(ImportRanks::Each(3)));
        assert!("0".parse::<ImportRanks>().unwrap_err().contains("'serial', 'case'"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
