// SPDX-License-Identifier: GPL-3.0-or-later
//! Non-finite values (issue 8, item 4) on the real codes are caught by tandem at the channel, with
//! the code, the array, the row and the time, instead of surfacing as OpenFOAM's SIGFPE:
//! - LIGGGHTS: a `fix addforce` whose force is exp(2000 (step - 1099.5)) - exp(...), 0 before DEM
//!   step 1100 and inf - inf = NaN from it on: the sphere's velocity is NaN at the end of coupling
//!   step 11 (DEM steps 1001..1100) while its position is still finite;
//! - OpenFOAM: the settling box started with U = 100 m/s everywhere (Courant number ~ 40 in a
//!   closed box) blows up within a few steps.

use tandem_tests::*;

#[test]
fn a_nan_from_liggghts_is_named_by_array_sphere_and_time() {
    let dem = [(
        "# apply nve integration",
        "variable    fx equal exp(2000*(step-1099.5))-exp(2000*(step-1099.5))\nfix         nanforce all addforce v_fx 0 0\n\n# apply nve integration",
    )];
    let case = settling("nan-dem", &[("end_time = 0.15", "end_time = 0.03")], &dem);
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "{t}");
    assert!(
        t.contains("LIGGGHTS (liggghts-bridge) published a non-finite value at t = 0.011 s: V of sphere id 1 (row 0) = (NaN,"),
        "the code, array, sphere and time are named:\n{t}"
    );
    assert!(!t.contains("SIGFPE") && !t.contains("OpenFOAM (tandemPisoFoam) died"), "{t}");
    assert_eq!(report(&out)["coupling_steps"], 10, "stopped right after the step that produced it");
}

#[test]
fn a_fluid_blow_up_is_named_by_array_cell_and_time() {
    let case = settling(
        "nan-fluid",
        &[("end_time = 0.15", "end_time = 0.05"), ("momentum = \"implicit\"", "momentum = \"implicit\"\non_particle_loss = \"warn\"")],
        &[],
    );
    edit(&case.parent().unwrap().join("CFD/0/U"), &[("internalField   uniform (0 0 0);", "internalField   uniform (0 100 0);")]);
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("OpenFOAM (tandemPisoFoam) published a non-finite value at t = "), "{t}");
    assert!(t.contains(": U of cell ") && t.contains("(centre ("), "the array and the cell are named:\n{t}");
    assert!(!t.contains("SIGFPE") && !t.contains("#1  "), "no floating-point trap, no backtrace:\n{t}");
}
