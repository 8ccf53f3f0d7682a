// SPDX-License-Identifier: GPL-3.0-or-later
//! CI-sized check of `tandem drag-cfd` on the real OpenFOAM (blockMesh, snappyHexMesh,
//! simpleFoam, forces function objects): one coarse sphere at Re 100, end to end, against the
//! standard drag curve; then the same command again, which must find the case done; then the
//! same case transient (pimpleFoam, time-averaged), which must follow the curve too.

use std::collections::HashMap;

use tandem_tests::{scratch, tandem};

/// Clift, Grace & Weber (1978), Table 5.2, the range 20 < Re <= 260, written from the book
/// (independent of coupler/src/drag/clift.rs).
fn clift_20_260(re: f64) -> f64 {
    24.0 / re * (1.0 + 0.1935 * re.powf(0.6305))
}

fn rows(csv: &str) -> Vec<HashMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    lines.map(|l| header.iter().map(|h| h.to_string()).zip(l.split(',').map(str::to_string)).collect()).collect()
}

#[test]
fn coarse_sphere_at_re_100_follows_the_standard_curve_and_resumes() {
    let dir = scratch("dragcfd-sphere");
    let dataset = dir.join("sphere.csv");
    let ds = dataset.to_str().unwrap();
    // d/8 at the sphere (the default is d/16): ~8k cells, ~40 s on this machine.
    let args = ["drag-cfd", "--shape", "sphere", "--re", "100", "--cells-per-d", "8", "--jobs", "1", "--dataset", ds];
    let out = tandem(&args);
    let log = format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{log}");
    let text = std::fs::read_to_string(&dataset).unwrap();
    let r = rows(&text);
    assert_eq!(r.len(), 1, "{text}");
    let num = |k: &str| r[0][k].parse::<f64>().unwrap_or_else(|e| panic!("{k}: {e}\n{text}"));
    assert_eq!(r[0]["converged"], "true", "{text}");
    let (cd, reference) = (num("cd"), clift_20_260(100.0));
    // d/8 over-predicts by ~5 % (mesh study, data/dragcfd/sphere-mesh.csv: d/8 +5.3 %, d/16 +1.9 %,
    // d/32 +0.8 %); 8 % leaves room for that and its run-to-run spread, and still catches a lost
    // viscous part (~50 % of the drag at Re 100), a wrong area or an empty patch.
    assert!((cd / reference - 1.0).abs() < 0.08, "Cd {cd} vs Clift {reference}");
    // The viscous share of a sphere's drag is 2/3 in Stokes flow and falls with Re, to about half
    // at Re 100 (Le Clair, Hamielec & Pruppacher 1970): a check that both integrals are there.
    let share = num("viscous_share");
    assert!(share > 0.4 && share < 2.0 / 3.0, "viscous share {share}");
    // A sphere in axial flow has no lift: symmetric up to the mesh's asymmetry.
    let lift = (num("lift_x").powi(2) + num("lift_y").powi(2) + num("lift_z").powi(2)).sqrt();
    assert!(lift < 1e-2 * cd, "lift {lift} vs Cd {cd}");
    assert!(num("cells") > 1000.0);

    // Resume: the same command again runs nothing and leaves the dataset as it was.
    let again = tandem(&args);
    let log2 = format!("{}\n{}", String::from_utf8_lossy(&again.stdout), String::from_utf8_lossy(&again.stderr));
    assert!(again.status.success(), "{log2}");
    assert!(log2.contains("1 already in"), "{log2}");
    assert_eq!(std::fs::read_to_string(&dataset).unwrap(), text);

    // Transient (pimpleFoam, the forces time-averaged over the second half; LUST convection,
    // less dissipative than the steady runs' bounded linearUpwind): at Re 100 the wake is
    // steady, so the average is a steady solution of the transient scheme. Measured at d/8:
    // +2.5 % over Clift, -2.7 % against the steady scheme on the same mesh (its own error
    // +5.3 %). 5 % over Clift leaves room for the scheme's discretisation error and catches an
    // average that took in the impulsive start (its first steps are several times the final
    // drag) or lost a part of the force; within 4 % of the steady run says both integrate the
    // same mesh and patches. A new row: the solver is part of the case's key.
    let transient = ["drag-cfd", "--shape", "sphere", "--re", "100", "--cells-per-d", "8", "--jobs", "1", "--dataset", ds, "--solver", "transient", "--span", "40"];
    let out = tandem(&transient);
    let log3 = format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{log3}");
    assert!(log3.contains("halves of the average"), "{log3}");
    let text = std::fs::read_to_string(&dataset).unwrap();
    let r = rows(&text);
    assert_eq!(r.len(), 2, "{text}");
    assert_eq!((r[1]["solver"].as_str(), r[1]["converged"].as_str()), ("transient-laminar", "true"), "{text}");
    let cd_t: f64 = r[1]["cd"].parse().unwrap();
    assert!((cd_t / reference - 1.0).abs() < 0.05, "transient Cd {cd_t} vs Clift {reference}");
    assert!((cd_t / cd - 1.0).abs() < 0.04, "transient Cd {cd_t} vs steady {cd}");
    // Time steps, not iterations: 40 d/U at a Courant-limited step of ~0.1 d/U.
    let steps: f64 = r[1]["iterations"].parse().unwrap();
    assert!(steps > 300.0, "{steps} time steps");
    let _ = std::fs::remove_dir_all(&dir);
}
