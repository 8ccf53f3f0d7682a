// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem scene --probe` on the real codes: the settling sphere (rho_p / rho_f = 300) with
//! virtual mass listed. The probe measures each force against drag and weight; the test computes
//! what those sizes must be from formulas: Archimedes over the weight is rho_f / rho_p, and the
//! added-mass force of a sphere accelerating from rest, summed over the probe's steps, is
//! Cvm rho_f Vp v_end / h against the steps' weight N m g. Added mass is 0.17 % of the
//! particle's, so virtual mass is pruned (small by size and by its effect); Archimedes cannot be
//! left out in model B and is kept; the drag law is never a candidate; the case's check runs on
//! the case and on the pruned case.

use tandem_tests::*;

fn csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (header, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

#[test]
fn the_probe_measures_force_sizes_prunes_virtual_mass_and_reruns_the_check() {
    let case = tutorial_copy("probe-vm", "settling", "case.toml", &[("[[forces]]\nmodel = \"Archimedes\"", "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"virtualMassForce\"")]);
    let out = root_of(&case).join("probes");
    let (o, t) = run(&["scene", case.to_str().unwrap(), "--probe", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{t}");
    // the scene's estimate beforehand, then the measurement
    assert!(t.contains("NEGLIGIBLE virtual mass"), "{t}");
    let line = t.lines().find(|l| l.contains("without virtualMassForce") && l.contains("velocity change")).unwrap_or_else(|| panic!("{t}"));
    assert!(line.contains("NEGLIGIBLE: pruned"), "{line}");
    assert!(t.lines().any(|l| l.contains("without Archimedes") && l.contains("cannot be left out")), "{t}");
    assert!(!t.contains("without DiFeliceDrag"), "{t}");
    let pruned = std::fs::read_to_string(out.join("pruned.toml")).unwrap();
    assert!(!pruned.contains("virtualMassForce") && pruned.contains("Archimedes") && pruned.contains("DiFeliceDrag"), "{pruned}");
    // the user's case is untouched
    assert!(std::fs::read_to_string(&case).unwrap().contains("virtualMassForce"));

    // The measured sizes against formulas.
    let (rho_f, rho_p, cvm, g) = (10.0, 3000.0, 0.5, 9.81);
    let (h, rows) = csv(&out.join("probe.csv"));
    assert_eq!(h, ["force", "share_of_drag", "share_of_weight", "velocity_change", "decision"]);
    let share = |w: &str| -> f64 { rows.iter().find(|r| r[0] == w).unwrap_or_else(|| panic!("{w} not in probe.csv: {rows:?}"))[2].parse().unwrap() };
    // -rho_f Vp g against m g with m = rho_p Vp as LIGGGHTS holds it: exact but for the 11
    // digits series.csv keeps
    let archimedes = share("Archimedes");
    assert!((archimedes / (rho_f / rho_p) - 1.0).abs() < 1e-8, "Archimedes / weight {archimedes} vs rho_f / rho_p {}", rho_f / rho_p);
    // The added-mass force Cvm rho_f Vp (slip - slip_old) / h of a sphere speeding up
    // monotonically from rest sums to Cvm rho_f Vp v_end / h over the steps; the weight to
    // N rho_p Vp g. Tolerance 5 %: the slip is taken to the fluid in the sphere's cell, which
    // the sphere's own drag sets moving by ~1 % of its speed here (fluid in its cell ~100 x its
    // mass); the formula takes the fluid at rest.
    let (sh, series) = csv(&out.join("probe-0/series.csv"));
    let col = sh.iter().position(|c| c.starts_with("v_mean_y")).unwrap();
    let v_end: f64 = series.last().unwrap()[col].parse::<f64>().unwrap().abs();
    let expected = cvm * rho_f / rho_p * v_end / (1e-3 * g * series.len() as f64);
    let vm = share("virtualMassForce");
    assert!((vm / expected - 1.0).abs() < 0.05, "virtual mass / weight {vm} vs Cvm rho_f v_end / (rho_p g h N) = {expected}");
    assert!(rows.iter().any(|r| r[0] == "virtualMassForce" && r[4] == "NEGLIGIBLE: pruned"), "{rows:?}");

    // the case's own check, before and after, and the time saved
    let at = t.find("the case's check, run in full:").unwrap_or_else(|| panic!("{t}"));
    let rerun = &t[at..];
    assert!(rerun.contains("as written: wall") && rerun.contains("pruned: wall") && rerun.contains("time saved by pruning"), "{rerun}");
    assert_eq!(rerun.matches("terminal velocity").count() >= 2, true, "{rerun}");
    assert_eq!(rerun.matches("overall: PASS").count(), 2, "{rerun}");
}
