// SPDX-License-Identifier: GPL-3.0-or-later
//! Particle accounting (issue 8, item 3) on the real codes, with the settling tutorial's one
//! sphere: created outside the fluid mesh (fails by default, warns with "warn"), and falling out
//! of the DEM box through the bottom of the mesh (left the mesh, then lost from the DEM; with
//! "warn" the run completes and says that no sphere is left). Counts per step in series.csv.

use tandem_tests::*;

/// The DEM box one cell (2.5 mm) above the fluid domain's top at y = 0.05, the sphere created in
/// that strip at y = 0.055, 5 mm above the mesh.
const ABOVE_THE_MESH: &[(&str, &str)] = &[
    ("region          reg block 0.045 0.055 0 0.05 0.045 0.055 units box", "region          reg block 0.045 0.055 0 0.06 0.045 0.055 units box"),
    ("yplane 0.05", "yplane 0.06"),
    ("create_atoms    1 single 0.05 0.025  0.05 units box", "create_atoms    1 single 0.05 0.055  0.05 units box"),
];

#[test]
fn a_sphere_created_outside_the_mesh_fails_the_run_by_default_and_warns_when_asked() {
    let case = settling("acc-outside", &[("end_time = 0.15", "end_time = 0.1")], ABOVE_THE_MESH);
    let root = root_of(&case);
    let out = root.join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "a sphere outside the mesh must fail the run by default:\n{t}");
    assert!(t.contains("at t = 0 s, 1 sphere(s) are outside the fluid mesh where they first appear"), "{t}");
    assert!(t.contains("id 1 at (5.000000e-2, 5.500000e-2, 5.000000e-2) m"), "the id and position are named:\n{t}");
    assert!(t.contains("on_particle_loss"), "the message says how to go on:\n{t}");
    assert_eq!(report(&out)["status"], "failed");

    edit(&case, &[("momentum = \"implicit\"", "momentum = \"implicit\"\non_particle_loss = \"warn\"")]);
    let out = root.join("warn");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("tandem: warning: at t = 0 s, 1 sphere(s) are outside the fluid mesh"), "{t}");
    let r = report(&out);
    assert!(r["warnings"][0].as_str().unwrap().contains("id 1 at"), "{r}");
    let (h, rows) = series(&out);
    let (inside, outside) = (column(&h, "spheres_inside"), column(&h, "spheres_outside"));
    assert_eq!(rows[0][outside], 1.0, "outside at the first step");
    assert_eq!(rows.last().unwrap()[inside], 1.0, "inside once it fell 5 mm");
    assert!(rows.iter().all(|r| r[inside] + r[outside] == 1.0));
}

#[test]
fn a_sphere_falling_out_of_the_dem_box_is_reported_with_time_id_and_position() {
    // No bottom wall; the sphere starts 3 mm above the bottom of box and mesh (y = 0).
    let dem = [
        ("fix     ywalls1 all wall/gran model hertz tangential history primitive type 1 yplane 0.0\n", ""),
        ("create_atoms    1 single 0.05 0.025  0.05 units box", "create_atoms    1 single 0.05 0.003  0.05 units box"),
    ];
    let case = settling("acc-lost", &[("end_time = 0.15", "end_time = 0.06")], &dem);
    let root = root_of(&case);
    let out = root.join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("sphere(s) left the fluid mesh") || t.contains("sphere(s) disappeared from the DEM"), "{t}");
    // Named with its position, just below the bottom (y < 0) of box and mesh.
    let at = t.find("id 1 at (").unwrap_or_else(|| panic!("no id and position:\n{t}"));
    let y = t[at..].split(", ").nth(1).unwrap();
    assert!(y.starts_with('-'), "y = {y}:\n{t}");
    let failed_at = report(&out)["coupling_steps"].as_u64().unwrap();
    assert!(failed_at > 10 && failed_at < 60, "stopped at the first loss, step {failed_at}");

    edit(&case, &[("momentum = \"implicit\"", "momentum = \"implicit\"\non_particle_loss = \"warn\"")]);
    let out = root.join("warn");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("sphere(s) disappeared from the DEM") && t.contains("(last positions)"), "{t}");
    assert!(t.contains("no sphere is left: all 1 were lost"), "{t}");
    let (h, rows) = series(&out);
    let (count, lost) = (column(&h, "spheres [-]"), column(&h, "spheres_lost"));
    let last = rows.last().unwrap();
    assert_eq!((last[count], last[lost]), (0.0, 1.0));
    assert_eq!(rows[0][lost], 0.0);
    let r = report(&out);
    assert_eq!(r["particles"]["lost"], 1);
    assert!(r["warnings"].as_array().unwrap().iter().any(|w| w.as_str().unwrap().contains("disappeared")));
}
