// SPDX-License-Identifier: GPL-3.0-or-later
//! The settling tutorial on the real coupled codes, for both drag laws: terminal velocity within
//! 1 % of the force balance with the run's law and of the law's published form, time to 63 % of
//! the reference's terminal velocity within 5 % of the integrated equation of motion (the
//! tutorial's check, whose verdict `tandem run` prints and turns into its exit status), plus the
//! output contract; and a sphere in water with added mass, which the check must know.

use std::process::Command;
use tandem_tests::*;

fn run_settling(case_file: &str, test: &str) -> std::path::PathBuf {
    let case = repo_root().join("tutorials/settling").join(case_file);
    let out = scratch(test).join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    println!("{t}");
    assert!(o.status.success(), "tandem run failed:\n{t}");
    assert!(t.contains("overall: PASS"), "settling check did not pass:\n{t}");
    let check = std::fs::read_to_string(out.join("check.txt")).unwrap();
    assert!(check.contains("terminal velocity") && check.contains("overall: PASS"));
    // every row evaluated, the law's published form among the references
    assert!(!check.contains("n/a") && check.contains("terminal velocity vs the law's published form") && check.contains("independent formula:"), "{check}");
    out
}

/// A sphere in water: the added mass (virtualMassForce, Cvm = 0.5) is 1/6 of the sphere's own and
/// lengthens t63 by about as much; the check integrates it (the old check, which left it out,
/// failed this correct run by 17 % on t63). d = 0.2 mm, rho_p = 3000, water: v_t = 2.7 cm/s,
/// t63 = 4.3 ms, so the CFD step is 0.1 ms (10 DEM steps) to resolve it.
#[test]
fn settling_in_water_with_added_mass() {
    let case = tutorial_copy(
        "settling-water",
        "settling",
        "case.toml",
        &[
            ("rho = 10.0", "rho = 1000.0\ndt = 1e-4"),
            ("interval = 100", "interval = 10"),
            ("end_time = 0.15", "end_time = 0.05"),
            ("[[forces]]\nmodel = \"Archimedes\"", "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"virtualMassForce\""),
            ("particle_diameter = 1e-4", "particle_diameter = 2e-4"),
        ],
    );
    let dir = case.parent().unwrap();
    for (file, from, to) in [
        ("DEM/in.liggghts", "diameter 0.0001", "diameter 0.0002"),
        ("DEM/in.liggghts", "couple_every 100", "couple_every 10"),
        ("CFD/constant/transportProperties", "nu [ 0 2 -1 0 0 0 0 ] 1e-05;", "nu [ 0 2 -1 0 0 0 0 ] 1e-06;"),
    ] {
        let p = dir.join(file);
        let t = std::fs::read_to_string(&p).unwrap();
        assert!(t.contains(from), "{from} not in {}", p.display());
        std::fs::write(&p, t.replacen(from, to, 1)).unwrap();
    }
    let out = dir.parent().unwrap().join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    println!("{t}");
    assert!(o.status.success() && t.contains("overall: PASS"), "a correct added-mass run must pass:\n{t}");
    assert!(t.contains("added mass (Cvm 0.5)") && t.contains("virtualMassForce (Cvm = 0.5): in the reference"), "{t}");
    assert!(!t.contains("n/a"), "{t}");
}

fn check_contract(out: &std::path::Path) {
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "completed");
    assert_eq!(report["coupling_steps"], 150);
    assert_eq!(report["cells"], 320);
    assert_eq!(report["spheres"], 1);
    let w = &report["wall_seconds"];
    for k in ["cfd", "dem", "coupling", "exchange", "total"] {
        assert!(w[k].as_f64().unwrap() >= 0.0, "wall_seconds.{k}");
    }
    let sum: f64 = ["cfd", "dem", "coupling", "exchange", "setup"].iter().map(|k| w[*k].as_f64().unwrap()).sum();
    assert!(sum <= w["total"].as_f64().unwrap() * 1.001, "stage times exceed the total");
    assert!(report["versions"]["openfoam"].as_str().unwrap().starts_with("1912"));
    assert!(report["versions"]["liggghts"].as_str().unwrap().starts_with("3.8"), "{}", report["versions"]);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert!(series.starts_with("time [s],spheres [-],v_mean_x [m/s]"));
    assert_eq!(series.lines().count(), 151);
}

#[test]
fn settling_di_felice() {
    let out = run_settling("case.toml", "settling-df");
    check_contract(&out);
    // Particle and fluid VTK, read by an independent reader (meshio).
    let script = repo_root().join("tests/python/check_vtk.py");
    // Debian's meshio with Debian's numpy: a user-site numpy 2 (e.g. from `pip install --user
    // fluids`) shadows it and breaks meshio's import (np.string_ was removed).
    let o = Command::new("/usr/bin/python3").env("PYTHONNOUSERSITE", "1").arg(&script).arg(&out).args(["1", "320"]).output().expect("python3");
    assert!(o.status.success(), "meshio check failed:\n{}", text(&o));
}

#[test]
fn settling_schiller_naumann() {
    let out = run_settling("schiller-naumann.toml", "settling-sn");
    check_contract(&out);
}

/// An effect not asked for costs nothing: with only buoyancy listed, no force needs the fluid,
/// OpenFOAM is not started, and the sphere falls with g (1 - rho_f/rho_p) exactly.
#[test]
fn without_fluid_forces_openfoam_is_not_started() {
    let case = tutorial_copy(
        "dem-only",
        "settling",
        "case.toml",
        &[
            ("[[forces]]\nmodel = \"DiFeliceDrag\"\n\n", ""),
            ("\n[check]\nkind = \"settling\"\nparticle_density = 3000.0\nparticle_diameter = 1e-4\n", "\n"),
            ("end_time = 0.15", "end_time = 0.02"),
        ],
    );
    let out = case.parent().unwrap().parent().unwrap().join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(!out.join("log.tandemPisoFoam").exists(), "OpenFOAM was started");
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["coupling_steps"], 20);
    assert_eq!(report["wall_seconds"]["cfd"], 0.0);
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let last: Vec<f64> = series.lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    let (time, vy) = (last[0], last[3]);
    let expected = -9.81 * (1.0 - 10.0 / 3000.0) * 0.02;
    assert!((time - 0.02).abs() < 1e-12, "time {time}");
    assert!((vy / expected - 1.0).abs() < 1e-9, "v_y {vy} vs {expected}");
}
