// SPDX-License-Identifier: GPL-3.0-or-later
//! `tandem scene --probe` on the real codes: the settling sphere (rho_p / rho_f = 300) with
//! virtual mass listed. Added mass is Cvm rho_f / rho_p = 0.17 % of the particle's, so the probe
//! must measure its removal as below 1 % and prune it; Archimedes cannot be left out in model B
//! and must be kept; the drag law is never a candidate.

use tandem_tests::*;

#[test]
fn the_probe_prunes_virtual_mass_from_a_heavy_sphere_in_a_light_fluid_and_keeps_the_rest() {
    let case = settling("probe-vm", &[("[[forces]]\nmodel = \"Archimedes\"", "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"virtualMassForce\"")], &[]);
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
}
