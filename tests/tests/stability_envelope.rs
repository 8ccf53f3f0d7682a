// SPDX-License-Identifier: GPL-3.0-or-later
//! The stability envelope, on the real coupled codes: settings known to be bad are flagged by the
//! scene report before the first step, and a run that goes unstable by nature stops with a clear
//! message instead of producing NaN or running on; the same scene with a stable setting stays
//! finite and within the physical bound. Cheap cases only (the settling sphere, a few coupling
//! steps; the packed bed's scene without its run): the long hard cases are in stability.rs.

use std::path::Path;

use tandem_tests::*;

/// The settling sphere (d = 100 um, rho_p = 3000, rho_f = 10, nu = 1e-5, Di Felice) has its
/// drag slope K = dF/dslip at the terminal velocity; tau_p = m / K ~ 0.012 s. A coupling step of
/// 0.03 s is ~2.5 tau_p: the drag of each compute, held over the step, overshoots (forward Euler
/// in the particle velocity is stable below 2 tau_p only).
const H_BAD: &str = "0.03";

fn long_step_case(test: &str, momentum: &str) -> std::path::PathBuf {
    let mut dem = vec![];
    if momentum == "implicit_particle" {
        dem.push(("fix     cfd2 all couple/cfd/force", "fix     cfd2 all couple/cfd/force/implicit"));
    }
    settling(
        test,
        &[
            ("interval = 100 ", "interval = 3000 "),
            // 5 steps: ~12 tau_p, before the sphere (2.5 cm above the floor) lands
            ("end_time = 0.15", "end_time = 0.15"),
            ("rho = 10.0", &format!("rho = 10.0\ndt = {H_BAD}")),
            ("momentum = \"implicit\"", &format!("momentum = \"{momentum}\"")),
        ],
        &dem,
    )
}

fn finite_series(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (h, rows) = series(out);
    for (i, r) in rows.iter().enumerate() {
        assert!(r.iter().all(|v| v.is_finite()), "series row {i} is not finite: {r:?}");
    }
    (h, rows)
}

/// The settling sphere under Di Felice's law at eps = 1 (Cd = (0.63 + 4.8 / sqrt(Re))^2): the
/// force balance's terminal velocity (bisection), and W / K(0), the speed it heads for with the
/// drag coefficient frozen at rest (implicit_particle's first step: K = F / slip grows with the
/// slip for this law, so no step can freeze a smaller K), m/s.
fn terminal_velocity() -> (f64, f64) {
    let (d, rho_p, rho_f, nu, g) = (1e-4f64, 3000.0, 10.0, 1e-5, 9.81);
    let w = (rho_p - rho_f) * std::f64::consts::PI / 6.0 * d.powi(3) * g;
    let area = std::f64::consts::PI / 4.0 * d * d;
    let drag = |u: f64| {
        let cd = (0.63 + 4.8 / (d * u / nu).sqrt()).powi(2);
        0.5 * rho_f * u * u * cd * area
    };
    // u -> 0: F -> 0.5 rho_f u^2 area 4.8^2 nu / (d u)
    let k0 = 0.5 * rho_f * area * 4.8 * 4.8 * nu / d;
    (balance_speed(w, &drag), w / k0)
}

/// The speed at which `drag` (increasing) equals `force`, by bisection, m/s.
fn balance_speed(force: f64, drag: &dyn Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (1e-9, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if drag(mid) < force {
            lo = mid
        } else {
            hi = mid
        }
    }
    lo
}

fn scene_kinds(out: &Path, topic: &str) -> Vec<String> {
    let r = report(out);
    r["scene"]["findings"].as_array().unwrap_or(&vec![]).iter().filter(|f| f["topic"] == topic).map(|f| f["kind"].as_str().unwrap_or_default().to_string()).collect()
}

#[test]
fn a_coupling_step_beyond_twice_the_response_time_is_flagged_and_stopped_before_nan() {
    let case = long_step_case("envelope-long-step", "implicit");
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    // flagged before the first step, with the way out named
    assert!(t.contains("scene: verdict: UNSTABLE"), "{t}");
    assert!(t.contains("coupling interval") && t.contains("implicit_particle any"), "{t}");
    assert_eq!(scene_kinds(&out, "coupling interval"), ["unstable"]);
    // the oscillation grows (the drag law stiffens with speed): the run must stop with the
    // diverging message, every value it wrote finite
    assert!(!o.status.success(), "a growing oscillation ran on:\n{t}");
    assert!(t.contains("diverging:") && t.contains("stable coupling interval"), "{t}");
    let (h, rows) = finite_series(&out);
    let n = column(&h, "spheres_inside");
    assert!(rows.iter().all(|r| r[n] == 1.0), "sphere count");
}

#[test]
fn the_same_step_with_implicit_particle_is_not_flagged_and_settles_at_the_force_balance() {
    let case = long_step_case("envelope-long-step-ip", "implicit_particle");
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    assert_eq!(scene_kinds(&out, "coupling interval"), ["fine"]);
    let (h, rows) = finite_series(&out);
    let (vy, n) = (column(&h, "v_mean_y"), column(&h, "spheres_inside"));
    let (vt, v_frozen) = terminal_velocity();
    assert!(v_frozen > vt);
    for r in &rows {
        assert!(r[n] == 1.0, "sphere count");
        // 0.1 %: the DEM's own integration of the frozen drag over 3000 steps
        assert!(-r[vy] <= 1.001 * v_frozen && r[vy] <= 1e-9, "v_y = {} vs W / K(0) = {v_frozen}", r[vy]);
    }
    // after 12 tau_p it has settled at the force balance within the tutorial check's 5 %
    let last = rows.last().unwrap()[vy];
    assert!(((-last) / vt - 1.0).abs() < 0.05, "{last} vs {vt}");
}

#[test]
fn a_dense_bed_on_cells_under_two_diameters_is_flagged_before_it_runs() {
    // tutorials/packedBed/ci.toml: 4000 spheres of 1 mm poured into cells of 1.6 mm
    let case = tutorial_copy("envelope-dense-bed", "packedBed", "ci.toml", &[]);
    let (o, t) = run(&["scene", case.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{t}");
    let json_start = t.find('{').unwrap();
    let r: serde_json::Value = serde_json::from_str(t[json_start..].trim_end()).unwrap_or_else(|e| panic!("{e}: {t}"));
    let kinds = |topic: &str| r["findings"].as_array().unwrap().iter().filter(|f| f["topic"] == topic).map(|f| f["kind"].as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(kinds("dense bed on fine cells"), ["warn"], "{t}");
    // a bed's spheres share cells: the lone-sphere self-induced estimate is not applied to them
    assert!(kinds("self-induced velocity").is_empty(), "{t}");
}

/// A 200 um sphere of 400 kg/m^3 rising in water, explicit coupling, virtual mass listed, a short
/// coupling step (0.175 tau_p): virtualMassForce is formed from the slip change between computes
/// and held over the interval, so with an added mass 0.5 rho_f V = 1.25 times the particle's every
/// disturbance grows whatever the interval. The scene says so before the first step, and the run
/// stops as diverging; without virtual mass the same particle rises steadily, and the settling
/// check measures it along its net weight (rising), its t63 as early as the scene predicted.
fn light_particle_case(test: &str, virtual_mass: bool) -> std::path::PathBuf {
    let vm = if virtual_mass { "[[forces]]\nmodel = \"Archimedes\"\n\n[[forces]]\nmodel = \"virtualMassForce\"" } else { "[[forces]]\nmodel = \"Archimedes\"" };
    let case = settling(
        test,
        &[
            ("rho = 10.0", "rho = 1000.0\ndt = 1e-4"),
            ("interval = 100", "interval = 10"),
            ("end_time = 0.15", "end_time = 0.05"),
            ("momentum = \"implicit\"", "momentum = \"explicit\""),
            ("[[forces]]\nmodel = \"Archimedes\"", vm),
        ],
        &[("diameter 0.0001 density 3000", "diameter 0.0002 density 400"), ("couple_every 100", "couple_every 10")],
    );
    edit(&case.parent().unwrap().join("CFD/constant/transportProperties"), &[("nu [ 0 2 -1 0 0 0 0 ] 1e-05;", "nu [ 0 2 -1 0 0 0 0 ] 1e-06;")]);
    case
}

#[test]
fn a_light_particle_with_explicit_added_mass_is_flagged_and_stopped_before_nan() {
    let case = light_particle_case("envelope-light-vm", true);
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(t.contains("scene: verdict: UNSTABLE") && t.contains("unstable at any coupling interval"), "{t}");
    assert_eq!(scene_kinds(&out, "coupling interval"), ["unstable"]);
    assert!(!o.status.success() && t.contains("diverging:"), "an unstable added mass ran on:\n{t}");
    let (h, rows) = finite_series(&out);
    let n = column(&h, "spheres_inside");
    assert!(rows.iter().all(|r| r[n] == 1.0), "sphere count");

    let case = light_particle_case("envelope-light", false);
    // the settling tutorial's check on the rising particle: it measures along the net weight
    let mut text = std::fs::read_to_string(&case).unwrap();
    text.push_str("\n[check]\nkind = \"settling\"\nparticle_density = 400.0\nparticle_diameter = 2e-4\n");
    std::fs::write(&case, text).unwrap();
    let out = root_of(&case).join("run");
    let (_, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    // the run completes; the check's verdict is judged row by row below
    assert_eq!(report(&out)["status"], "completed", "{t}");
    assert!(t.contains("settling check, rising: rho_p < rho_f"), "{t}");
    let row = |q: &str| t.lines().find(|l| l.contains(q) && (l.contains(" pass ") || l.contains(" FAIL "))).unwrap_or_else(|| panic!("no evaluated row '{q}':\n{t}")).to_string();
    for q in ["terminal velocity [m/s]", "terminal velocity vs the law's published form"] {
        let r = row(q);
        assert!(r.contains(" pass "), "{r}");
    }
    // h = 0.175 tau_p: the scene warned beforehand that the transient is ~7 % early (each interval
    // holds the drag of its start), and the check's t63 row sees it; the stepped t63 the scene
    // predicted matches the run's within 1 % (the scene prints 3 digits, 0.1 %; the run's sphere
    // also feels the fluid its drag moves, ~0.35 % on its terminal velocity here)
    assert_eq!(scene_kinds(&out, "transient"), ["warn"]);
    let r = report(&out);
    let said = r["scene"]["findings"].as_array().unwrap().iter().find(|f| f["topic"] == "transient").unwrap()["number"].as_str().unwrap().to_string();
    let predicted: f64 = said.split_whitespace().nth(1).unwrap().parse().unwrap();
    let t63 = row("time to 63 %");
    // the row prints "... [s]   <run>   <reference> ..."
    let measured: f64 = t63.split("[s]").nth(1).and_then(|r| r.split_whitespace().next()).and_then(|w| w.parse().ok()).unwrap_or(f64::NAN);
    assert!(measured.is_finite() && t63.contains(" FAIL "), "{t63}");
    assert!((measured / predicted - 1.0).abs() < 0.01, "run t63 {measured} vs the scene's stepped t63 {predicted} ({said})");
    assert_eq!(scene_kinds(&out, "coupling interval"), ["fine"]);
    let (h, rows) = finite_series(&out);
    let vy = column(&h, "v_mean_y");
    // it rises, never faster than the force balance of Di Felice's law with the buoyancy excess
    let (d, rho_p, rho_f, nu, g) = (2e-4f64, 400.0, 1000.0, 1e-6, 9.81);
    let lift = (rho_f - rho_p) * std::f64::consts::PI / 6.0 * d.powi(3) * g;
    let drag = |u: f64| 0.5 * rho_f * u * u * (0.63 + 4.8 / (d * u / nu).sqrt()).powi(2) * std::f64::consts::PI / 4.0 * d * d;
    let lo = balance_speed(lift, &drag);
    // 1 %: the tutorial check's tolerance on the terminal velocity (its own wake in cells of 12 d)
    for r in &rows {
        assert!(r[vy] >= -1e-9 && r[vy] <= 1.01 * lo, "v_y = {} vs the force balance {lo}", r[vy]);
    }
}

/// tutorials/clumpSettling/cylinder.toml (4 spheres of 2 mm in a row, rho_p 2500, in water) on
/// cells 6 x finer (5 mm: the 8 mm clump spans 1.6 cells); 100 coupling steps of 1 ms.
fn clump_on_fine_cells(test: &str) -> (std::path::PathBuf, String, Vec<String>, Vec<Vec<f64>>) {
    let case = tutorial_copy(test, "clumpSettling", "cylinder.toml", &[("[fluid]", "[fluid]\nmesh_refinement = 6"), ("end_time = 0.6", "end_time = 0.1")]);
    let text = std::fs::read_to_string(&case).unwrap();
    std::fs::write(&case, &text[..text.find("\n[check]").unwrap() + 1]).unwrap();
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "{t}");
    let (h, rows) = finite_series(&out);
    (out, t, h, rows)
}

#[test]
fn a_clump_larger_than_its_cells_is_flagged_and_stays_finite() {
    let (out, t, h, rows) = clump_on_fine_cells("envelope-clump-cells");
    assert_eq!(scene_kinds(&out, "clump larger than a cell"), ["warn"], "{t}");
    let (time, vy, n) = (column(&h, "time"), column(&h, "v_mean_y"), column(&h, "spheres_inside"));
    let (eps, clamped) = (column(&h, "eps_min_unclamped"), column(&h, "eps_clamped_cells"));
    for r in &rows {
        assert_eq!(r[n], 4.0, "sphere count");
        assert!(r[eps] > 0.0 && r[eps] <= 1.0 && r[clamped] == 0.0, "eps_min_unclamped {} with {} clamped cells", r[eps], r[clamped]);
        assert!(r[vy] <= 1e-9, "v_y {} at t = {}: it must fall", r[vy], r[time]);
    }
    // drag-limited, not stuck: past a tenth of the drag-free fall g (1 - rho_f / rho_p) t
    let last = rows.last().unwrap();
    assert!(-last[vy] > 0.1 * 9.81 * 0.6 * last[time], "{last:?}");
}

/// From rest, weight less buoyancy against a drag that opposes the fall, a body is never faster
/// than the drag-free fall g (1 - rho_f / rho_p) t. It caught the clump tutorials starting half a
/// DEM step of gravity ahead (fix insert places a clump after its step's first half kick; the
/// scripts now switch gravity on after the insertion step).
#[test]
fn a_clump_from_rest_is_never_faster_than_its_drag_free_fall() {
    let (_, _, h, rows) = clump_on_fine_cells("envelope-clump-free-fall");
    let (time, vy) = (column(&h, "time"), column(&h, "v_mean_y"));
    let g_reduced = 9.81 * (1.0 - 1000.0 / 2500.0);
    for r in &rows {
        assert!(-r[vy] <= g_reduced * r[time] * (1.0 + 1e-6), "v_y {} at t = {} above the drag-free fall {}", r[vy], r[time], g_reduced * r[time]);
    }
}

/// tutorials/spoutFluidBed/ci.toml: a 43.5 m/s jet (5 mm wide) into 2,000 spheres of 3 mm
/// (rho_p 2505, E 1e7, Poisson 0.45) in air (nu 1.5e-5), dt_CFD 5e-4 s, dt_DEM 1e-5 s. The scene
/// alone (the peers start, the init script pours the bed, nothing is coupled): the jet's
/// particle Reynolds number is beyond Di Felice's range, its Courant number beyond 1, and the
/// DEM step, though short against the Rayleigh time, is judged against impacts at jet speed.
/// The coupled run's finiteness and bounds are tests/tests/spout_bed.rs's (on a coarser mesh),
/// which also asserts these flags in its run.json.
#[test]
fn a_high_re_jet_into_a_bed_is_flagged_beforehand() {
    let case = tutorial_copy("envelope-spout", "spoutFluidBed", "ci.toml", &[]);
    let (o, t) = run(&["scene", case.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{t}");
    let json_start = t.find("{\n").unwrap_or_else(|| panic!("{t}"));
    let r: serde_json::Value = serde_json::from_str(t[json_start..].trim_end()).unwrap_or_else(|e| panic!("{e}: {t}"));
    let finding = |topic: &str| r["findings"].as_array().unwrap().iter().find(|f| f["topic"] == topic).unwrap_or_else(|| panic!("no '{topic}': {t}")).clone();
    let (d, jet, nu, dt_cfd, dt_dem, spout_cell) = (3e-3f64, 43.5, 1.5e-5, 5e-4, 1e-5, 5e-3);
    // Re of a particle held in the jet, at the jet's superficial speed: d U / nu = 8,700; the
    // scene takes the interstitial speed U / eps, higher still; Di Felice's data end at 1e4
    let re_jet = d * jet / nu;
    let f = finding("drag law range");
    assert_eq!(f["kind"], "warn", "{f}");
    let re_hi: f64 = f["number"].as_str().unwrap().split("..").nth(1).and_then(|s| s.split_whitespace().next()).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN);
    assert!(re_hi >= re_jet && re_hi > 1e4, "scene's Re up to {re_hi} vs the jet's {re_jet}: {f}");
    // the jet crosses its own 5 mm cell 4.35 times per CFD step
    assert!(jet * dt_cfd / spout_cell > 1.0);
    assert_eq!(finding("CFD Courant number")["kind"], "warn");
    // contact stiffness is read through the script's includes (bed.setup)
    assert!(!t.contains("contact stiffness"), "{t}");
    // Hertz time at impacts of twice the jet speed, computed here: 2.87 (m_eff^2/(r_eff Y_eff^2 v))^0.2
    let (r_p, rho, e, pois) = (d / 2.0, 2505.0, 1e7, 0.45);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r_p.powi(3);
    let y = e / (2.0 * (1.0 - pois * pois));
    let th = 2.87 * ((m / 2.0).powi(2) / (r_p / 2.0 * y * y * 2.0 * jet)).powf(0.2);
    // dt_DEM is 8.4 % of it: under the 10 % the scene (and LIGGGHTS' check) asks
    assert!(dt_dem / th < 0.1, "{}", dt_dem / th);
    assert_eq!(finding("DEM step at impact speed")["kind"], "fine", "{t}");
    assert_eq!(finding("DEM step")["kind"], "fine", "{t}");
    assert_eq!(finding("coupling interval")["kind"], "fine", "{t}");
}
