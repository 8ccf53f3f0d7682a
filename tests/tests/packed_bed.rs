// SPDX-License-Identifier: GPL-3.0-or-later
//! The CI-sized packed bed on the real coupled codes (model A, Gidaspow drag, divided void
//! fraction), through the tutorial's check (which `tandem run` turns into its exit status): below
//! minimum fluidisation the run's Ksl against Gidaspow's published form (Ergun's, in this bed)
//! within 3 %, the probes' pressure drop against that form and against Ergun over the measured
//! bed within 15 % and 20 %; above it, the bed's buoyant weight per area within 5 %. The check's
//! table and plot are written. This bed is 2.6 cells tall: its dp row is loose for a reason the
//! check states; the Ksl row is what a wrong law fails (tests/cfdem.rs runs the 7-cell bed).
//! The first 40 steps again on one coupler thread give the same bytes as the default's (on two
//! or more cores, "auto" runs the coupling step on several).

use tandem_tests::*;

#[test]
fn packed_bed_pressure_drop_follows_ergun_then_the_bed_weight() {
    let case = repo_root().join("tutorials/packedBed/ci.toml");
    let out = scratch("packed-bed").join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    println!("{t}");
    assert!(o.status.success(), "tandem run failed:\n{t}");
    assert!(t.contains("fixed-bed Ksl vs GidaspowDrag's published form") && t.contains("fixed-bed dp vs Ergun") && t.contains("overall: PASS"), "{t}");
    assert!(!t.contains("n/a"), "every row evaluated:\n{t}");
    let table = std::fs::read_to_string(out.join("pressure_drop.csv")).unwrap();
    assert_eq!(table.lines().count(), 201, "one row per CFD step plus the header");
    let svg = std::fs::read_to_string(out.join("pressure_drop.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Ergun"));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["spheres"], 4000);
    assert_eq!(report["spheres_outside_mesh"], 0);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert_eq!(report["coupler_threads"], cores as u64, "auto: every core, both codes on one rank each");

    let one = tutorial_copy("packed-bed-one-thread", "packedBed", "ci.toml", &[("end_time = 0.1", "end_time = 0.02\nthreads = 1"), ("[check]", "[unchecked]")]);
    let one = one.with_file_name("ci-one-thread.toml");
    let text_of = |p: &std::path::Path| std::fs::read_to_string(p).unwrap();
    std::fs::write(&one, text_of(&one.with_file_name("ci.toml")).split("[unchecked]").next().unwrap()).unwrap();
    let out1 = one.with_file_name("run");
    let o = tandem(&["run", one.to_str().unwrap(), "--out", out1.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "tandem run on one thread failed:\n{}", text(&o));
    let r1: serde_json::Value = serde_json::from_str(&text_of(&out1.join("run.json"))).unwrap();
    assert_eq!(r1["coupler_threads"], 1);
    let (all, first) = (text_of(&out.join("series.csv")), text_of(&out1.join("series.csv")));
    assert_eq!(first.lines().count(), 41, "40 steps and the header");
    assert!(all.starts_with(&first), "the first 40 rows of series.csv differ between {cores} coupler threads and one");
    for step in ["000020", "000040"] {
        let name = format!("particles/particles_{step}.vtk");
        assert_eq!(text_of(&out.join(&name)), text_of(&out1.join(&name)), "{name}");
    }
}
