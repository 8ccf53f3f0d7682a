// SPDX-License-Identifier: GPL-3.0-or-later
//! The schemes that run the DEM's next interval beside the CFD step, on the real codes:
//! - "concurrent" is a different coupling (the fluid sees the particles of one interval before,
//!   so its fields differ from the sequential run's), and the settling tutorial's check still
//!   passes with it;
//! - "overlapped" keeps the sequential data flow (the interval takes forces that the CFD step
//!   does not feed), so its run is the sequential one bit for bit: series.csv, the particle
//!   VTK files and the fluid fields byte for byte. It stays sequential only where a resume
//!   state is saved (the first fluid write, and the last step). It is the default ("auto")
//!   where each code has a core.

use tandem_tests::*;

#[test]
fn concurrent_settling_lags_the_fluid_and_overlapped_settling_is_the_sequential_run() {
    let mut fields = Vec::new();
    let mut runs = Vec::new();
    for scheme in ["sequential", "concurrent", "overlapped"] {
        let case = tutorial_copy(&format!("scheme-{scheme}"), "settling", "case.toml", &[("momentum = \"implicit\"", &format!("momentum = \"implicit\"\nscheme = \"{scheme}\""))]);
        let out = root_of(&case).join("run");
        let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
        assert!(o.status.success() && t.contains("overall: PASS"), "{scheme}: the settling check must pass:\n{t}");
        assert_eq!(report(&out)["spec"]["coupling"]["scheme"], scheme);
        fields.push(std::fs::read_to_string(out.join("CFD/0.15/U")).unwrap());
        runs.push(out);
    }
    // Same inputs, so only the scheme can make the fluid differ.
    assert_ne!(fields[0], fields[1], "the concurrent run's fluid is the sequential one's: the scheme did not change the turn-taking");

    let (sequential, overlapped) = (&runs[0], &runs[2]);
    let r = report(overlapped);
    // 150 steps; the fluid writes every 50. Sequential: step 50 (the first state) and step 150
    // (the last); the state at 100 is not due (they are a minute of wall apart).
    assert_eq!(r["coupling_steps"], 150);
    assert_eq!(r["overlapped_steps"], 148, "steps whose CFD step ran beside the next DEM interval");
    assert_eq!(r["resume_point"]["coupling_steps"], 150);
    assert_eq!(report(sequential)["overlapped_steps"], 0);
    let text = |d: &std::path::Path, f: &str| std::fs::read_to_string(d.join(f)).unwrap();
    assert_eq!(text(sequential, "series.csv"), text(overlapped, "series.csv"), "series.csv");
    for f in std::fs::read_dir(sequential.join("particles")).unwrap() {
        let name = format!("particles/{}", f.unwrap().file_name().to_string_lossy());
        assert_eq!(text(sequential, &name), text(overlapped, &name), "{name}");
    }
    for field in ["U", "p", "phi", "voidfraction"] {
        let name = format!("CFD/0.15/{field}");
        assert_eq!(text(sequential, &name), text(overlapped, &name), "{name}");
    }

    // The default ("auto") overlaps when there is a core for each code, and says so.
    let case = tutorial_copy("scheme-auto", "settling", "case.toml", &[]);
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chosen = if cores >= 2 { "overlapped" } else { "sequential" };
    let r = report(&out);
    let said = format!("coupling.scheme = \"auto\" -> \"{chosen}\" (1 + 1 ranks on {cores} cores)");
    assert!(r["translations"].as_array().unwrap().iter().any(|l| l.as_str() == Some(said.as_str())), "{said} not in {}", r["translations"]);
    assert_eq!(r["overlapped_steps"], if cores >= 2 { 148 } else { 0 });
    assert_eq!(text(sequential, "series.csv"), text(&out, "series.csv"), "series.csv of the default scheme");
}
