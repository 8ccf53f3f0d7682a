// SPDX-License-Identifier: GPL-3.0-or-later
//! The run directory: copies of the user's fluid case (as CFD/) and DEM directory (as DEM/), so
//! the codes write there and the user's files are never modified. The CFDEM layout is kept so
//! that relative paths such as `../DEM/post` in scripts keep working.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    #[error("cannot create the run directory {}: {source}", path.display())]
    Create {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("run directory {} exists and is not empty (choose another --out, or remove it)", .0.display())]
    NotEmpty(PathBuf),
    #[error("copying {} to {}: {source}", from.display(), to.display())]
    Copy {
        from: PathBuf,
        to: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub struct RunDir {
    pub root: PathBuf,
    pub fluid: PathBuf,
    pub dem: PathBuf,
    /// The DEM script inside the copy.
    pub dem_script: PathBuf,
}

impl RunDir {
    /// A run directory made by [`RunDir::prepare`] earlier (a run being resumed); `dem_script`
    /// is the name of the coupled script in its DEM/.
    pub fn existing(root: &Path, dem_script: &str) -> RunDir {
        RunDir { root: root.into(), fluid: root.join("CFD"), dem: root.join("DEM"), dem_script: root.join("DEM").join(dem_script) }
    }

    pub fn prepare(root: &Path, fluid_src: &Path, dem_script_src: &Path) -> Result<RunDir, RunDirError> {
        if root.exists() && std::fs::read_dir(root).map(|mut d| d.next().is_some()).unwrap_or(false) {
            return Err(RunDirError::NotEmpty(root.into()));
        }
        std::fs::create_dir_all(root).map_err(|source| RunDirError::Create { path: root.into(), source })?;
        let root = std::fs::canonicalize(root).map_err(|source| RunDirError::Create { path: root.into(), source })?;
        let fluid = root.join("CFD");
        let dem = root.join("DEM");
        copy_tree(fluid_src, &fluid)?;
        let dem_src = dem_script_src.parent().unwrap_or(Path::new("."));
        copy_tree(dem_src, &dem)?;
        let name = dem_script_src.file_name().map(PathBuf::from).unwrap_or_default();
        // CFDEM scripts write to ../DEM/post (and restart): make sure those exist.
        for sub in ["post", "post/restart"] {
            let _ = std::fs::create_dir_all(dem.join(sub));
        }
        Ok(RunDir { dem_script: dem.join(name), root, fluid, dem })
    }
}

/// Copies a directory tree, skipping earlier results (time directories other than 0 are kept:
/// a restart may need them; processor* and postProcessing are skipped).
fn copy_tree(from: &Path, to: &Path) -> Result<(), RunDirError> {
    let err = |source| RunDirError::Copy { from: from.into(), to: to.into(), source };
    std::fs::create_dir_all(to).map_err(err)?;
    for entry in std::fs::read_dir(from).map_err(err)? {
        let entry = entry.map_err(err)?;
        let name = entry.file_name();
        let lossy = name.to_string_lossy();
        if lossy.starts_with("processor") || lossy == "postProcessing" {
            continue;
        }
        let src = entry.path();
        let dst = to.join(&name);
        let ty = entry.file_type().map_err(err)?;
        if ty.is_dir() {
            copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst).map_err(|source| RunDirError::Copy { from: src.clone(), to: dst.clone(), source })?;
            // Inputs may be read-only (a shared or archived case); the copy is the run's to change.
            use std::os::unix::fs::PermissionsExt;
            if let Ok(meta) = std::fs::metadata(&dst) {
                let mut perm = meta.permissions();
                perm.set_mode(perm.mode() | 0o200);
                let _ = std::fs::set_permissions(&dst, perm);
            }
        }
    }
    Ok(())
}

/// Significant digits that make an ASCII field file hold every double exactly.
const EXACT_PRECISION: u32 = 17;

/// Makes the run copy's system/controlDict agree with the case file: deltaT = `dt` when given,
/// endTime at least `end_time` (the solver refuses to step past it), and fields written with 17
/// significant digits (a resumed run reads them back exactly). Returns what was changed, for
/// the log and run.json; the user's own controlDict is never touched.
pub fn align_control_dict(fluid: &Path, dt: Option<f64>, end_time: f64) -> Result<Vec<String>, RunDirError> {
    let path = fluid.join("system/controlDict");
    let err = |source| RunDirError::Copy { from: path.clone(), to: path.clone(), source };
    let text = std::fs::read_to_string(&path).map_err(err)?;
    let mut changes = Vec::new();
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let key = line.split_whitespace().next().unwrap_or("");
        let value = line.split_whitespace().nth(1).map(|v| v.trim_end_matches(';'));
        let mut new_line = line.to_string();
        match (key, value.and_then(|v| v.parse::<f64>().ok())) {
            ("deltaT", Some(old)) => {
                if let Some(dt) = dt {
                    if old != dt {
                        new_line = format!("deltaT          {dt:e};");
                        changes.push(format!("system/controlDict: deltaT {old:e} -> {dt:e} (fluid.dt)"));
                    }
                }
            }
            ("endTime", Some(old)) if old < end_time * (1.0 - 1e-12) => {
                new_line = format!("endTime         {end_time:e};");
                changes.push(format!("system/controlDict: endTime {old:e} -> {end_time:e} (coupling.end_time)"));
            }
            ("writePrecision", Some(old)) if old < EXACT_PRECISION as f64 => {
                new_line = format!("writePrecision  {EXACT_PRECISION};");
                changes.push(format!(
                    "system/controlDict: writePrecision {old} -> {EXACT_PRECISION} (fields read back exactly: a resumed run continues bit for bit)"
                ));
            }
            _ => {}
        }
        out.push_str(&new_line);
        out.push('\n');
    }
    if !text.lines().any(|l| l.split_whitespace().next() == Some("writePrecision")) {
        // OpenFOAM's default is 6 digits.
        out.push_str(&format!("writePrecision  {EXACT_PRECISION};\n"));
        changes.push(format!("system/controlDict: writePrecision {EXACT_PRECISION} added (fields read back exactly: a resumed run continues bit for bit)"));
    }
    if !changes.is_empty() {
        std::fs::write(&path, out).map_err(err)?;
    }
    Ok(changes)
}

/// Scripts LIGGGHTS runs on one rank: a `processors` grid of more than one rank in the copied
/// DEM scripts is set to `1 1 1` (listed as a translation), except in `keep` (the coupled
/// script of a run with dem.ranks > 1, whose grid was checked against the ranks).
pub fn serial_processors(dem: &Path, keep: Option<&Path>) -> Vec<String> {
    let mut changes = Vec::new();
    let Ok(entries) = std::fs::read_dir(dem) else { return changes };
    for e in entries.flatten() {
        let path = e.path();
        if keep.is_some_and(|k| k == path) {
            continue;
        }
        let name = e.file_name().to_string_lossy().into_owned();
        if !path.is_file() || !(name.starts_with("in.") || name.contains("liggghts")) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&path) else { continue };
        let mut changed = false;
        let out: Vec<String> = text
            .lines()
            .map(|l| {
                let t: Vec<&str> = l.split_whitespace().collect();
                if t.first() == Some(&"processors") && t.len() >= 4 && t[1..4] != ["1", "1", "1"] && t[1..4] != ["*", "*", "*"] {
                    changed = true;
                    changes.push(format!("DEM/{name}: '{}' -> 'processors 1 1 1' (one LIGGGHTS rank)", l.trim()));
                    "processors 1 1 1".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect();
        if changed {
            let _ = std::fs::write(&path, out.join("\n") + "\n");
        }
    }
    changes
}

/// Sets the run copy's controlDict to start from the time directory `time_dir` (a resumed run).
pub fn start_from(fluid: &Path, time_dir: &str) -> Result<Vec<String>, RunDirError> {
    let path = fluid.join("system/controlDict");
    let err = |source| RunDirError::Copy { from: path.clone(), to: path.clone(), source };
    let text = std::fs::read_to_string(&path).map_err(err)?;
    let mut seen = (false, false);
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("startFrom") if !seen.0 => {
                seen.0 = true;
                out.push_str("startFrom       startTime;\n");
            }
            Some("startTime") if !seen.1 => {
                seen.1 = true;
                out.push_str(&format!("startTime       {time_dir};\n"));
            }
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    if !seen.0 {
        out.push_str("startFrom       startTime;\n");
    }
    if !seen.1 {
        out.push_str(&format!("startTime       {time_dir};\n"));
    }
    std::fs::write(&path, out).map_err(err)?;
    Ok(vec![format!("system/controlDict: startFrom startTime, startTime {time_dir} (resumed)")])
}

/// `fluid.mesh_refinement`: multiplies the cell counts of every `hex (...) (nx ny nz)` block of
/// the run copy's system/blockMeshDict by `factor` (rounded, at least 1), for a case that tandem
/// meshes itself. Returns what changed; refuses a case that has a mesh of its own or no such
/// block, naming the file.
pub fn refine_block_mesh(fluid: &Path, factor: f64) -> Result<Vec<String>, String> {
    if fluid.join("constant/polyMesh/faces").exists() || fluid.join("constant/polyMesh/faces.gz").exists() {
        return Err(format!("fluid.mesh_refinement: {} has a mesh of its own (constant/polyMesh); refinement applies to cases meshed from system/blockMeshDict", fluid.display()));
    }
    let path = fluid.join("system/blockMeshDict");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("fluid.mesh_refinement: cannot read {}: {e}", path.display()))?;
    let hex = regex::Regex::new(r"hex\s*\(([^)]*)\)\s*\(\s*(\d+)\s+(\d+)\s+(\d+)\s*\)").map_err(|e| e.to_string())?;
    let mut changes = vec![];
    let out = hex.replace_all(&text, |c: &regex::Captures<'_>| {
        let n: Vec<u64> = (2..5).map(|i| c[i].parse::<u64>().unwrap_or(1)).collect();
        let m: Vec<u64> = n.iter().map(|&x| ((x as f64 * factor).round() as u64).max(1)).collect();
        changes.push(format!("system/blockMeshDict: block ({} {} {}) -> ({} {} {}) cells (fluid.mesh_refinement = {factor})", n[0], n[1], n[2], m[0], m[1], m[2]));
        format!("hex ({}) ({} {} {})", &c[1], m[0], m[1], m[2])
    });
    if changes.is_empty() {
        return Err(format!("fluid.mesh_refinement: {} has no 'hex (...) (nx ny nz)' block to refine", path.display()));
    }
    std::fs::write(&path, out.as_bytes()).map_err(|e| format!("fluid.mesh_refinement: writing {}: {e}", path.display()))?;
    Ok(changes)
}

#[cfg(test)]
mod refine_tests {
    use super::*;

    #[test]
    fn refinement_multiplies_every_block_and_refuses_a_case_with_its_own_mesh() {
        let d = std::env::temp_dir().join(format!("tandem-refine-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("system")).unwrap();
        std::fs::write(d.join("system/blockMeshDict"), "blocks\n(\n    hex (0 1 2 3 4 5 6 7) (4 20 4) simpleGrading (1 1 1)\n    hex (8 9 10 11 12 13 14 15) (3 3 1) simpleGrading (1 1 1)\n);\n").unwrap();
        let c = refine_block_mesh(&d, 2.5).unwrap();
        assert_eq!(c.len(), 2);
        let t = std::fs::read_to_string(d.join("system/blockMeshDict")).unwrap();
        assert!(t.contains("hex (0 1 2 3 4 5 6 7) (10 50 10) simpleGrading") && t.contains("(8 8 3)"), "{t}");
        std::fs::create_dir_all(d.join("constant/polyMesh")).unwrap();
        std::fs::write(d.join("constant/polyMesh/faces"), "").unwrap();
        assert!(refine_block_mesh(&d, 2.0).unwrap_err().contains("has a mesh of its own"));
        let _ = std::fs::remove_dir_all(&d);
    }
}
