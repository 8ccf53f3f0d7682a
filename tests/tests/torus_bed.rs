// SPDX-License-Identifier: GPL-3.0-or-later
//! The torus bed (tutorials/torusBed) at CI size on the real codes: 60 tori of 12 spheres
//! (fix multisphere) poured and settled by the init script, then 0.05 s of water through the
//! spout (0.8 m/s) and the background (0.02 m/s), kOmegaSST in tandemPisoFoam, multi-sphere drag
//! (placeholder W) with a swarm correction. Asserts stability from the run's
//! files (nothing non-finite, 0 < eps <= 1, no sphere lost, no particle faster than the spout's
//! water) and the time-averaged particle distribution against bounds set by the bed's volume.

use tandem_tests::*;

/// The spout's inlet velocity (tutorials/torusBed/CFD/0/U).
const SPOUT: f64 = 0.8;

#[test]
fn a_ci_sized_torus_bed_stays_stable_and_its_averaged_distribution_is_where_the_bed_is() {
    let case = tutorial_copy("torus-ci", "torusBed", "ci.toml", &[]);
    let out = scratch("torus-ci-run").join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    println!("{t}");
    assert!(o.status.success(), "tandem run failed:\n{t}");
    assert!(t.contains("spout-fluid bed check") && t.contains("overall: PASS"), "{t}");

    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(report["status"], "completed");
    assert_eq!(report["spheres"], 720, "the init script poured 60 tori of 12 spheres");

    let (header, rows) = series(&out);
    let (vmax, eps, lost, count) = (column(&header, "v_max ["), column(&header, "eps_min_unclamped ["), column(&header, "spheres_lost ["), column(&header, "spheres ["));
    let mut fastest: f64 = 0.0;
    for f in &rows {
        assert!(f.iter().all(|v| v.is_finite()), "non-finite value in series.csv: {f:?}");
        assert!(f[eps] > 0.0 && f[eps] <= 1.0, "eps_min out of (0, 1]: {f:?}");
        assert_eq!((f[lost], f[count]), (0.0, 720.0), "a sphere left: {f:?}");
        assert!(f[vmax] <= SPOUT, "a particle faster than the spout's water: {f:?}");
        fastest = fastest.max(f[vmax]);
    }
    assert_eq!(rows.len(), 50, "0.05 s in coupling steps of 1e-3 s");
    // the water acted: the settled bed ends its init at rest
    assert!(fastest > 0.05, "the spout did not move the bed: fastest particle {fastest} m/s");

    // the averaged distribution: a PNG of the box's width x three widths at a third of a sphere
    // radius per pixel (0.5 mm), and row means in [0, 1]
    let png = std::fs::read(out.join("distribution.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (w, h) = (u32::from_be_bytes(png[16..20].try_into().unwrap()), u32::from_be_bytes(png[20..24].try_into().unwrap()));
    assert_eq!((w, h), (200, 600), "100 mm x 300 mm at 0.5 mm");
    let csv = std::fs::read_to_string(out.join("distribution.csv")).unwrap();
    let means: Vec<(f64, f64)> = csv.lines().skip(1).map(|l| {
        let mut c = l.split(',').map(|v| v.parse::<f64>().unwrap());
        (c.next().unwrap(), c.next().unwrap())
    }).collect();
    assert_eq!(means.len(), 600);
    assert!(means.iter().all(|(_, m)| (0.0..=1.0).contains(m)), "coverage outside [0, 1]");
    // the bed: 60 tori of 1.696e-7 m^3 on 100 x 20 mm are 5.1 mm of solid; poured tori pack at a
    // solid fraction above 0.1, so the bed ends below 51 mm, and in 0.05 s at under 0.8 m/s no
    // particle rises 40 mm above it: nothing is seen above 0.1 m; and the bed's surface (the
    // highest row covered half the time on average) lies above one layer of spheres (3 mm)
    let solid_height = 60.0 * 1.696_46e-7 / (0.1 * 0.02);
    assert!(means.iter().filter(|(z, _)| *z > 10.0 * solid_height + 0.04).all(|(_, m)| *m == 0.0), "particles seen above the bed's reach");
    let surface = means.iter().filter(|(_, m)| *m >= 0.5).map(|(z, _)| *z).fold(f64::NAN, f64::max);
    assert!(surface > 3e-3 && surface < 10.0 * solid_height, "bed surface at {surface} m");
    assert!(t.contains("bed surface (highest row with mean coverage >= 0.5)"), "{t}");
}
