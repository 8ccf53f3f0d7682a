// SPDX-License-Identifier: GPL-3.0-or-later
//! The concurrent scheme (`coupling.scheme = "concurrent"`: the DEM's interval runs beside the
//! CFD step) on the real codes: it is a different coupling (the fluid sees the particles of one
//! interval before, so its fields differ from the sequential run's), and the settling tutorial's
//! check still passes with it.

use tandem_tests::*;

#[test]
fn concurrent_settling_lags_the_fluid_and_still_passes_its_check() {
    let mut fields = Vec::new();
    for scheme in ["sequential", "concurrent"] {
        let case = tutorial_copy(&format!("scheme-{scheme}"), "settling", "case.toml", &[("momentum = \"implicit\"", &format!("momentum = \"implicit\"\nscheme = \"{scheme}\""))]);
        let out = root_of(&case).join("run");
        let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
        assert!(o.status.success() && t.contains("overall: PASS"), "{scheme}: the settling check must pass:\n{t}");
        assert_eq!(report(&out)["spec"]["coupling"]["scheme"], scheme);
        fields.push(std::fs::read_to_string(out.join("CFD/0.15/U")).unwrap());
    }
    // Same inputs, so only the scheme can make the fluid differ.
    assert_ne!(fields[0], fields[1], "the concurrent run's fluid is the sequential one's: the scheme did not change the turn-taking");
}
