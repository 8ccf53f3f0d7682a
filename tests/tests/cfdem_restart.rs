// SPDX-License-Identifier: GPL-3.0-or-later
//! CFDEM imports that change nothing silently (issue 8, item 1), on the real codes:
//! - CFDEM's ErgunTestMPI_restart through its two stages as its Allrun runs them (copy the _run
//!   files into place and run; copy the _restart files and run again, here in the first stage's
//!   run directory, which holds the CFD time directories and the DEM restart). The second stage's
//!   DEM must start where the first one ended (liggghtsPath in.liggghts_restart reading the
//!   restart that writeLiggghts wrote under its writeName), not from the initial packing. For CI
//!   cost the bed is 2000 spheres instead of 10000 and each stage is 10 coupling steps (0.01 s);
//!   both edits are to the test's copy.
//! - CFDEM's voidfractionTest (trilinear void fraction, solveFlow off, useDDTvoidfraction b) for
//!   0.02 s of its 0.2: solid volume conserved, the flow left as it was.
//! - words CFDEM gives a meaning are mapped with it, or refused as CFDEM refuses them.


use std::path::Path;
use tandem_tests::*;

fn fixture(test: &str, name: &str) -> std::path::PathBuf {
    let dir = scratch(test).join(name);
    copy_dir(&repo_root().join("tests/fixtures/cfdem-cases").join(name), &dir);
    dir
}

/// Allrun's "adapt settings" step: the stage's files over the active ones.
fn stage(dir: &Path, suffix: &str) {
    for (from, to) in [
        (format!("CFD/constant/liggghtsCommands_{suffix}"), "CFD/constant/liggghtsCommands"),
        (format!("CFD/constant/couplingProperties_{suffix}"), "CFD/constant/couplingProperties"),
        (format!("CFD/system/controlDict_{suffix}"), "CFD/system/controlDict"),
    ] {
        std::fs::copy(dir.join(from), dir.join(to)).unwrap();
    }
}

/// Particle positions by id from a particle VTK file.
fn positions(path: &Path) -> std::collections::HashMap<i32, [f64; 3]> {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| l.starts_with("POINTS")).unwrap();
    let n: usize = lines[at].split_whitespace().nth(1).unwrap().parse().unwrap();
    let ids_at = lines.iter().position(|l| l.starts_with("SCALARS id")).unwrap() + 2;
    (0..n)
        .map(|i| {
            let x: Vec<f64> = lines[at + 1 + i].split_whitespace().map(|v| v.parse().unwrap()).collect();
            (lines[ids_at + i].trim().parse().unwrap(), [x[0], x[1], x[2]])
        })
        .collect()
}

fn max_distance(a: &std::collections::HashMap<i32, [f64; 3]>, b: &std::collections::HashMap<i32, [f64; 3]>) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .map(|(id, x)| {
            let y = b.get(id).unwrap_or_else(|| panic!("sphere {id} missing"));
            ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2) + (x[2] - y[2]).powi(2)).sqrt()
        })
        .fold(0.0, f64::max)
}

fn vtk_files(run: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(run.join("particles")).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn ergun_restart_tutorial_runs_its_run_and_restart_stages() {
    let case = fixture("cfdem-restart", "ErgunTestMPI_restart");
    edit(&case.join("DEM/in.liggghts_init"), &[("particles_in_region 10000", "particles_in_region 2000")]);
    edit(&case.join("CFD/system/controlDict_run"), &[("endTime         0.05;", "endTime         0.01;")]);
    edit(&case.join("CFD/system/controlDict_restart"), &[("startTime       0.05;", "startTime       0.01;"), ("endTime         0.1;", "endTime         0.02;")]);
    stage(&case, "run");
    let r1 = case.parent().unwrap().join("run-stage");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", r1.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("liggghtsPath \"../DEM/in.liggghts_run\""), "{t}");
    assert!(r1.join("DEM/post/restart/liggghts.restartCFDEM").is_file(), "writeName post/restart/liggghts.restartCFDEM under path ../DEM");

    stage(&r1, "restart");
    let r2 = case.parent().unwrap().join("restart-stage");
    let (o, t) = run(&["run", r1.to_str().unwrap(), "--out", r2.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("liggghtsPath \"../DEM/in.liggghts_restart\": the coupled LIGGGHTS script is DEM/in.liggghts_restart"), "{t}");
    assert!(t.contains("in.liggghts_init not run"), "the bed is not poured again:\n{t}");
    let (_, rows) = series(&r2);
    assert!((rows[0][0] - 0.011).abs() < 1e-12, "the fluid goes on from 0.01 s: first row at {}", rows[0][0]);

    // The DEM goes on from where the first stage ended. in.liggghts_restart ends with `run 1`
    // (as in CFDEM): one DEM step of 1e-5 s, which moves a sphere by v dt, about 1 um here; 10 um
    // is 1 % of a diameter. In the first stage the bed moved by more than 100 um.
    let first = vtk_files(&r1);
    let (start1, end1) = (positions(&first[0]), positions(first.last().unwrap()));
    let start2 = positions(&vtk_files(&r2)[0]);
    let (moved, gap) = (max_distance(&start1, &end1), max_distance(&end1, &start2));
    println!("first stage moved {moved:e} m; second stage starts {gap:e} m from its end");
    assert!(moved > 1e-4, "{moved}");
    assert!(gap < 1e-5, "the restart stage did not start from the run stage's end: {gap} m");
}

#[test]
fn void_fraction_test_tutorial_runs_trilinear_without_solving_the_flow() {
    let case = fixture("cfdem-vf", "voidfractionTest");
    edit(&case.join("CFD/system/controlDict"), &[("endTime         0.2;", "endTime         0.02;")]);
    let out = case.parent().unwrap().join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("solveFlow off") && t.contains("useDDTvoidfraction b"), "{t}");
    let log = std::fs::read_to_string(out.join("log.tandemPisoFoam")).unwrap();
    assert_eq!(log.matches("skipping flow solution").count(), 20, "no step solved the flow");
    let u = std::fs::read_to_string(out.join("CFD/0.02/U")).unwrap();
    assert!(u.contains("internalField   uniform (0 0 0);"), "U is still the initial field");

    // Solid volume in the written eps field = the spheres' volume (1000 of radius 1.5 mm, all in
    // the mesh); the sum of 10^4 cells of 17-digit values rounds at ~1e-15, 1e-12 allows nothing
    // physical.
    let eps = read_internal_scalars(&out.join("CFD/0.02/voidfraction"));
    assert_eq!(eps.len(), 10000);
    let solid: f64 = eps.iter().map(|e| (1.0 - e) * 1e-6).sum();
    let (h, rows) = series(&out);
    let inside = rows.last().unwrap()[column(&h, "spheres_inside")];
    assert_eq!(inside, 1000.0);
    let expect = inside * 4.0 / 3.0 * std::f64::consts::PI * 0.0015f64.powi(3);
    assert!((solid / expect - 1.0).abs() < 1e-12, "solid volume {solid:e} vs {expect:e}");
}

fn read_internal_scalars(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.find("internalField").unwrap();
    let open = start + text[start..].find('(').unwrap();
    let close = open + text[open..].find(')').unwrap();
    text[open + 1..close].split_whitespace().map(|v| v.parse().unwrap()).collect()
}

#[test]
fn cfdem_words_keep_their_meaning_or_are_refused_with_file_and_line() {
    let case = fixture("cfdem-words", "settlingTestMPI");
    let cp = case.join("CFD/constant/couplingProperties");
    edit(&cp, &[("    DiFeliceDrag\n", "    SchillerNaumannDrag\n")]);
    let (o, t) = run(&["import-cfdem", case.to_str().unwrap()]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("model = \"SchillerNaumannDrag\"\nfloor = true"), "CFDEM's Cd >= 0.44 floor is kept:\n{t}");
    assert!(t.contains("ksl_limit = 10000000000.0"), "CFDEM's KslLimit default:\n{t}");

    edit(&cp, &[("modelType", "useDDTvoidfraction c;\nsolveFlow off;\nmodelType")]);
    let (o, t) = run(&["import-cfdem", case.to_str().unwrap()]);
    assert!(!o.status.success());
    let line = std::fs::read_to_string(&cp).unwrap().lines().position(|l| l.starts_with("useDDTvoidfraction")).unwrap() + 1;
    assert!(t.contains(&format!("couplingProperties:{line}: useDDTvoidfraction c (CFDEM accepts a, b or off")), "{t}");

    edit(&cp, &[("useDDTvoidfraction c;", "useDDTvoidfraction a;\nnoSuchSetting 3;")]);
    let (o, t) = run(&["import-cfdem", case.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(t.contains(&format!("couplingProperties:{}: couplingProperties entry 'noSuchSetting'", line + 1)), "{t}");
    edit(&cp, &[("noSuchSetting 3;\n", "")]);
    let (o, t) = run(&["import-cfdem", case.to_str().unwrap()]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("ddt_voidfraction = \"particle_flux\"") && t.contains("solve_flow = false"), "{t}");
}
