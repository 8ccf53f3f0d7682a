// SPDX-License-Identifier: GPL-3.0-or-later
//! The clump settling tutorial on the real coupled codes (fix multisphere in LIGGGHTS, the
//! clump stages in tandem): a cylinder per clump (Hoelzer-Sommerfeld, force at the centre of
//! mass) and a torus per sphere (the multi-sphere shading model), each against the integrated
//! equation of motion of its own law; and the clump case errors that must come before anything
//! starts.

use tandem_tests::*;

fn run(case: &std::path::Path, test: &str) -> (std::path::PathBuf, String) {
    let out = scratch(test).join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let t = text(&o);
    println!("{t}");
    assert!(o.status.success(), "tandem run failed:\n{t}");
    (out, t)
}


#[test]
fn a_cylinder_settles_broadside_at_its_hoelzer_sommerfeld_terminal_velocity() {
    let case = repo_root().join("tutorials/clumpSettling/cylinder.toml");
    let (out, t) = run(&case, "clump-cyl");
    assert!(t.contains("clump settling check (HoelzerSommerfeldDrag") && t.contains("overall: PASS"), "{t}");
    let r = report(&out);
    assert_eq!(r["status"], "completed");
    assert_eq!(r["spheres"], 4);
    // the clump stages ran (bookkeeping every step) and cost something measurable
    assert!(r["coupling_stages"]["clumps"].as_f64().unwrap() > 0.0);
    assert!(r["coupling_stages"]["drag"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_torus_settles_flat_with_the_per_sphere_shading_model() {
    let case = tutorial_copy("clump-torus", "clumpSettling", "torus.toml", &[("model = \"HoelzerSommerfeldDrag\"", "model = \"MultiSphereDrag\"\ncoefficients = \"placeholder\"")]);
    let (_, t) = run(&case, "clump-torus-run");
    assert!(t.contains("clump settling check (MultiSphereDrag; 12 spheres") && t.contains("overall: PASS"), "{t}");
}

/// `clumps.resolution = 2`: the torus rebuilt with 24 spheres on the same ring in the run copy
/// (LIGGGHTS' template and mass) and in the coupler (its law's template): the check integrates
/// the equation of motion with the coupler's template, so a LIGGGHTS clump of another mass or
/// shape would fail it. The rebuilt union (overlapping spheres) holds more volume per area seen
/// by the flow than the 12 touching ones: a heavier torus of about the same frontal area
/// settles faster.
#[test]
fn a_torus_rebuilt_with_twice_the_spheres_settles_as_its_own_law_says_and_faster() {
    let terminal = |out: &std::path::Path| {
        let (h, rows) = series(out);
        -rows.last().unwrap()[column(&h, "v_mean_y")]
    };
    let base = tutorial_copy("clump-torus-n12", "clumpSettling", "torus.toml", &[]);
    let (out12, _) = run(&base, "clump-torus-n12-run");
    let case = tutorial_copy("clump-torus-n24", "clumpSettling", "torus.toml", &[("[clumps]", "[clumps]\nresolution = 2.0")]);
    let (out24, t) = run(&case, "clump-torus-n24-run");
    assert!(t.contains("clump settling check (HoelzerSommerfeldDrag; 24 spheres") && t.contains("overall: PASS"), "{t}");
    let r = report(&out24);
    assert_eq!(r["spheres"], 24);
    assert!(r["translations"].as_array().unwrap().iter().any(|x| x.as_str().unwrap().contains("torus12-n24.multisphere (24 spheres")), "{r}");
    assert!(r["translations"].as_array().unwrap().iter().any(|x| x.as_str().unwrap().contains("dem.max_spheres") && x.as_str().unwrap().contains("clumps.resolution = 2")), "{r}");
    assert!(terminal(&out24) > terminal(&out12), "{} vs {}", terminal(&out24), terminal(&out12));
}

/// `tandem check` on an edited copy of the cylinder case: one line naming file and key.
fn refused(test: &str, file: &str, edits: &[(&str, &str)], expect: &[&str]) {
    let case = tutorial_copy(test, "clumpSettling", file, edits);
    let o = tandem(&["check", case.to_str().unwrap()]);
    let t = text(&o);
    assert!(!o.status.success(), "accepted:\n{t}");
    for e in expect {
        assert!(t.contains(e), "'{e}' not in:\n{t}");
    }
    assert_eq!(t.trim().lines().count(), 1, "one line:\n{t}");
}

#[test]
fn clump_case_errors_come_before_anything_starts() {
    // a clump law on a case without clumps
    refused("clump-nosec", "cylinder.toml", &[("[clumps]", "")], &["key 'forces'", "HoelzerSommerfeldDrag", "no [clumps] section"]);
    // LIGGGHTS integrating each sphere's drag itself cannot work with fix multisphere
    refused("clump-ip", "cylinder.toml", &[("momentum = \"implicit\"", "momentum = \"implicit_particle\"")], &["key 'coupling.momentum'", "implicit_particle"]);
    refused("clump-fast", "cylinder.toml", &[("script = \"DEM/in.cylinder\"", "script = \"DEM/in.cylinder\"\nrun_style = \"fast\"")], &["key 'dem.run_style'"]);
    // a template the case names that is not the script's
    refused(
        "clump-mismatch",
        "cylinder.toml",
        &[("[clumps]              # templates: read from DEM/in.cylinder's particletemplate/multisphere", "[clumps]\ntemplates = [{ type = 1, file = \"DEM/torus12.multisphere\" }]")],
        &["key 'clumps.templates[0].file'", "is not the one", "in.cylinder"],
    );
    // the fix order that delays the fluid forces by half a DEM step
    let case = tutorial_copy("clump-order", "clumpSettling", "cylinder.toml", &[]);
    let script = case.parent().unwrap().join("DEM/in.cylinder");
    let text0 = std::fs::read_to_string(&script).unwrap();
    let moved = text0.replace("fix     cfd2 all couple/cfd/force\nfix     ms all multisphere\n", "fix     ms all multisphere\nfix     cfd2 all couple/cfd/force\n");
    assert_ne!(moved, text0, "the script's fix lines moved");
    std::fs::write(&script, moved).unwrap();
    let o = tandem(&["check", case.to_str().unwrap()]);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("key 'dem.script'") && t.contains("couple/cfd/force") && t.contains("half a DEM step late"), "{t}");
    // a template file in pieces
    let case = tutorial_copy("clump-pieces", "clumpSettling", "cylinder.toml", &[("[clumps]              # templates: read from DEM/in.cylinder's particletemplate/multisphere", "[clumps]\ntemplates = [{ type = 1, file = \"DEM/pieces.multisphere\" }]")]);
    std::fs::write(case.parent().unwrap().join("DEM/pieces.multisphere"), "0 0 0 0.001\n0 0 0.005 0.001\n").unwrap();
    let o = tandem(&["check", case.to_str().unwrap()]);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("clumps.templates[0].file") && t.contains("2 pieces"), "{t}");
}

#[test]
fn clumps_settle_alike_in_model_a_with_explicit_coupling_and_big_particle_void_fraction() {
    // Model A: the particles feel -Vp grad p and Vp div tau (each sphere its share of the union
    // volume), the fluid -eps grad p; the drag reaches the fluid as an explicit source.
    let case = tutorial_copy(
        "clump-a-explicit",
        "clumpSettling",
        "cylinder.toml",
        &[
            ("model_type = \"B\"", "model_type = \"A\""),
            ("momentum = \"implicit\"", "momentum = \"explicit\""),
            ("model = \"divided\"", "model = \"bigParticle\""),
            ("[[forces]]\nmodel = \"Archimedes\"", "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"gradPForce\"\n\n[[forces]]\nmodel = \"viscForce\""),
        ],
    );
    let (_, t) = run(&case, "clump-a-explicit-run");
    assert!(t.contains("clump settling check (HoelzerSommerfeldDrag") && t.contains("overall: PASS"), "{t}");
}
