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

/// `scripts` and every file they `include` (names relative to `dem`, LIGGGHTS' working
/// directory; names with variables are not followed), each once.
fn with_includes(dem: &Path, scripts: &[PathBuf]) -> Vec<PathBuf> {
    let mut all: Vec<PathBuf> = scripts.to_vec();
    let mut k = 0;
    while k < all.len() {
        let text = std::fs::read_to_string(&all[k]).unwrap_or_default();
        for line in text.lines() {
            let words: Vec<&str> = line.split_whitespace().collect();
            if let ["include", file, ..] = words.as_slice() {
                let path = dem.join(file);
                if !file.contains('$') && path.is_file() && !all.contains(&path) {
                    all.push(path);
                }
            }
        }
        k += 1;
    }
    all
}

/// `clumps.resolution`: rebuilds the template of every `fix ... particletemplate/multisphere`
/// line of `scripts` and the files they include (in the run copy's DEM directory) with the factor's number of spheres
/// (clumps::resolution), writes it beside the original as `<stem>-n<N>.multisphere` and
/// rewrites the line with its sphere count, file, and the exact mass and inertia of the new
/// union. Refuses, naming the file and line, what it cannot rewrite faithfully: a continued
/// line, inline spheres, a keyword it does not know, a template off its body frame.
pub fn rebuild_clump_templates(dem: &Path, scripts: &[PathBuf], factor: f64) -> Result<Vec<String>, String> {
    use crate::clumps::liggghts::{particletemplate_command, BodyFrame, MassMode, TemplateFix};
    use crate::clumps::{resolution, ClumpProperties, ClumpTemplate};
    let mut changes = vec![];
    for script in &with_includes(dem, scripts) {
        let text = std::fs::read_to_string(script).map_err(|e| format!("clumps.resolution: cannot read {}: {e}", script.display()))?;
        let mut out = String::with_capacity(text.len());
        for (i, line) in text.lines().enumerate() {
            let at = format!("clumps.resolution: {}:{}", script.display(), i + 1);
            let words: Vec<&str> = line.split_whitespace().collect();
            if words.first() != Some(&"fix") || words.get(3) != Some(&"particletemplate/multisphere") {
                out.push_str(line);
                out.push('\n');
                continue;
            }
            if line.trim_end().ends_with('&') {
                return Err(format!("{at}: a particletemplate/multisphere line continued with '&': write it on one line to rebuild it"));
            }
            let value = |key: &str, k: usize| -> Result<&str, String> {
                let i = words.iter().position(|w| *w == key).ok_or_else(|| format!("{at}: no '{key}'"))?;
                words.get(i + k).copied().ok_or_else(|| format!("{at}: '{key}' has no value"))
            };
            let num = |w: &str, key: &str| -> Result<f64, String> { w.parse::<f64>().map_err(|_| format!("{at}: '{key}' is '{w}', not a number (variables are not evaluated)")) };
            if value("spheres", 1)? != "file" {
                return Err(format!("{at}: inline spheres: write the template to a file (tandem clump) to rebuild it"));
            }
            if value("density", 1)? != "constant" {
                return Err(format!("{at}: density must be 'constant' to rebuild the template's mass"));
            }
            let known = ["atom_type", "density", "nspheres", "ntry", "spheres", "type", "mass", "inertia_tensor", "use_density", "use_volume", "constant", "file", "scale"];
            let skip_values = |w: &str| -> usize {
                match w {
                    "atom_type" | "nspheres" | "ntry" | "type" | "mass" | "scale" => 1,
                    "density" | "spheres" => 2,
                    "inertia_tensor" => 6,
                    _ => 0,
                }
            };
            let mut k = 5;
            while k < words.len() {
                if !known.contains(&words[k]) {
                    return Err(format!("{at}: keyword '{}' is not one tandem can carry over to the rebuilt template", words[k]));
                }
                k += 1 + skip_values(words[k]);
            }
            let file = value("spheres", 2)?;
            let scale = if words.iter().position(|w| *w == "scale").is_some() { num(value("scale", 1)?, "scale")? } else { 1.0 };
            let template = ClumpTemplate::from_multisphere_file(&dem.join(file), scale).map_err(|e| format!("{at}: {e}"))?;
            let rebuilt = resolution::rebuild(&template, factor, &at).map_err(|e| e.to_string())?;
            let props = ClumpProperties::of(&rebuilt);
            let body = BodyFrame::of(&rebuilt, &props);
            let extent = rebuilt.spheres.iter().map(|s| s.x.iter().map(|c| c.abs()).fold(s.r, f64::max)).fold(0.0, f64::max);
            if body.rotated || body.origin.iter().any(|c| c.abs() > 1e-9 * extent) {
                return Err(format!("{at}: the template {file} is not in its body frame (centroid at the origin, principal axes along x y z): write it with tandem clump"));
            }
            let stem = std::path::Path::new(file).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "clump".into());
            let new_file = format!("{stem}-n{}.multisphere", rebuilt.len());
            let comments = vec![format!("{} rebuilt by tandem (clumps.resolution = {factor}) from {file}: {} spheres instead of {}", stem, rebuilt.len(), template.len())];
            std::fs::write(dem.join(&new_file), rebuilt.to_text(&comments)).map_err(|e| format!("{at}: writing {new_file}: {e}"))?;
            let whole = |w: &str, key: &str| -> Result<u64, String> { w.parse::<u64>().map_err(|_| format!("{at}: '{key}' is '{w}', not a whole number")) };
            let fix = TemplateFix {
                fix_id: words[1].to_string(),
                group: words[2].to_string(),
                seed: whole(words.get(4).copied().unwrap_or(""), "seed")?,
                atom_type: whole(value("atom_type", 1)?, "atom_type")? as u32,
                multisphere_type: whole(value("type", 1)?, "type")? as u32,
                ntry: whole(value("ntry", 1)?, "ntry")?,
                file: new_file.clone(),
                density: num(value("density", 2)?, "density")?,
                mass_mode: if words.contains(&"use_density") {
                    MassMode::UseDensity
                } else if words.contains(&"use_volume") {
                    MassMode::UseVolume
                } else {
                    MassMode::MonteCarlo
                },
            };
            let command = particletemplate_command(&body, &fix).map_err(|e| format!("{at}: {e}"))?;
            changes.push(format!("{}:{}: template {file} ({} spheres) -> {new_file} ({} spheres, volume {:.4e} m^3 instead of {:.4e}; clumps.resolution = {factor})", script.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(), i + 1, template.len(), rebuilt.len(), props.volume, ClumpProperties::of(&template).volume));
            out.push_str(&command);
            out.push('\n');
        }
        std::fs::write(script, out).map_err(|e| format!("clumps.resolution: writing {}: {e}", script.display()))?;
    }
    if changes.is_empty() {
        return Err(format!("clumps.resolution: no particletemplate/multisphere line in {}", scripts.iter().map(|s| s.display().to_string()).collect::<Vec<_>>().join(", ")));
    }
    Ok(changes)
}

#[cfg(test)]
mod refine_tests {
    use super::*;

    #[test]
    fn resolution_rewrites_the_template_line_of_a_script_and_its_include_with_the_union_s_mass() {
        let d = std::env::temp_dir().join(format!("tandem-resolution-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let r = 1e-3;
        let t = crate::clumps::shapes::generate(crate::clumps::shapes::Shape::Chain { n: 2 }, r, 1.0).unwrap();
        std::fs::write(d.join("two.multisphere"), t.to_text(&[])).unwrap();
        let line = "fix pts1 all particletemplate/multisphere 15485863 atom_type 1 density constant 2000 nspheres 2 ntry 1000000 spheres file two.multisphere scale 1 type 1 mass 1 inertia_tensor 1 0 0 1 0 1 use_density";
        std::fs::write(d.join("in.main"), "include in.tpl\nrun 0\n").unwrap();
        std::fs::write(d.join("in.tpl"), format!("{line}\n")).unwrap();
        let c = rebuild_clump_templates(&d, &[d.join("in.main")], 1.5).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        let text = std::fs::read_to_string(d.join("in.tpl")).unwrap();
        assert!(text.contains("nspheres 3 ") && text.contains("spheres file two-n3.multisphere scale 1") && text.contains("use_density"), "{text}");
        // three spheres at spacing r: 3 V - 2 lenses of overlap r, lens = pi (4r + d)(2r - d)^2 / 12
        let volume = 3.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) - 2.0 * std::f64::consts::PI * 5.0 * r * r * r / 12.0;
        let w: Vec<&str> = text.split_whitespace().collect();
        let mass: f64 = w[w.iter().position(|x| *x == "mass").unwrap() + 1].parse().unwrap();
        assert!((mass / (2000.0 * volume) - 1.0).abs() < 1e-6, "{mass} vs {}", 2000.0 * volume);
        assert_eq!(crate::clumps::ClumpTemplate::from_multisphere_file(&d.join("two-n3.multisphere"), 1.0).unwrap().len(), 3);
        // a keyword it cannot carry over is refused by line
        std::fs::write(d.join("in.tpl"), format!("{line} bound_box 1\n")).unwrap();
        let e = rebuild_clump_templates(&d, &[d.join("in.main")], 1.5).unwrap_err();
        assert!(e.contains("in.tpl:1") && e.contains("bound_box"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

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
