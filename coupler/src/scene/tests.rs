// SPDX-License-Identifier: GPL-3.0-or-later
//! Each rule: a scene that triggers it and one that does not. The scenes are built from plain
//! numbers (a glass sphere in water or air); thresholds come from the rules' own constants and
//! the time scales the tests compute from the same drag law, never from a report printed before.

use super::facts::{ClumpFact, Effects, Scene, SphereFact};
use super::report::{Kind, SceneReport};
use super::rules::{self, derive};
use super::stability::Scheme;
use crate::case::ModelType;
use crate::drag::SchillerNaumann;

fn sphere(d: f64, rho_p: f64, cell_over_d: f64) -> SphereFact {
    let cell = cell_over_d * d;
    let v_cell = cell.powi(3);
    SphereFact { d, rho_p, eps: 1.0, cell, cell_volume: v_cell, cell_eps: 1.0 - std::f64::consts::PI / 6.0 * d.powi(3) / v_cell, in_cell: 1, speed: 0.0, slip: 0.0, spin: 0.0, vorticity: 0.0 }
}

/// A 1 mm glass sphere at rest in water at rest, cells of 5 d, a short coupling interval.
fn water() -> Scene {
    Scene {
        name: "test".into(),
        rho_f: 1000.0,
        nu: 1e-6,
        g: 9.81,
        dt_cfd: 1e-5,
        dt_dem: 1e-6,
        end_time: 1.0,
        scheme: Scheme::Implicit,
        model_type: ModelType::B,
        void_fraction: "divided".into(),
        eps_floor: 0.3,
        self_induced: false,
        effects: Effects { archimedes: true, virtual_mass: Some(0.5), ..Effects::default() },
        drag_word: Some("SchillerNaumannDrag".into()),
        drag_validity: crate::scene::validity::of("SchillerNaumannDrag"),
        drag: Some(Box::new(SchillerNaumann { model: crate::drag::ModelType::B, cap: false, floor: false })),
        spheres: vec![sphere(1e-3, 2500.0, 5.0)],
        clumps: vec![],
        cell_min: 5e-3,
        cell_max: 5e-3,
        domain: 0.1,
        fluid_speed: 0.0,
        fluid_known: true,
        contact: Some((1e7, 0.3)),
        eps_min_unclamped: 0.99,
        clamped_cells: 0,
        unknown: vec![],
    }
}

/// The same sphere in air.
fn air() -> Scene {
    Scene { rho_f: 1.2, nu: 1.5e-5, effects: Effects { archimedes: true, ..Effects::default() }, ..water() }
}

fn kind_of(r: &SceneReport, topic: &str) -> Option<Kind> {
    let mut k: Vec<Kind> = r.findings.iter().filter(|f| f.topic == topic).map(|f| f.kind).collect();
    k.sort();
    k.pop()
}

fn report(sc: &Scene) -> SceneReport {
    rules::assess(sc)
}

fn tau(sc: &Scene) -> f64 {
    derive(sc)[0].tau()
}

#[test]
fn drag_law_range_flags_reynolds_numbers_beyond_the_law() {
    // 1 mm glass in water: Re ~ 150 at terminal speed, inside Schiller-Naumann's Re < 1000
    assert_eq!(kind_of(&report(&water()), "drag law range"), Some(Kind::Fine));
    // 2 cm steel: terminal Re ~ 3e4
    let big = Scene { spheres: vec![sphere(2e-2, 7800.0, 5.0)], ..water() };
    let re = derive(&big)[0].re_high;
    assert!(re > 1000.0, "{re}");
    assert_eq!(kind_of(&report(&big), "drag law range"), Some(Kind::Warn));
}

#[test]
fn drag_law_voidage_flags_a_dense_region_under_a_single_particle_law() {
    assert_eq!(kind_of(&report(&water()), "drag law voidage"), Some(Kind::Fine));
    let dense = Scene { spheres: vec![SphereFact { eps: 0.5, ..sphere(1e-3, 2500.0, 5.0) }], ..water() };
    assert_eq!(kind_of(&report(&dense), "drag law voidage"), Some(Kind::Warn));
}

#[test]
fn coupling_interval_beyond_twice_the_response_time_is_unstable_and_names_the_scheme_limits() {
    let base = water();
    let t = tau(&base);
    // forward Euler in the particle velocity: stable below 2 tau_p (a lone sphere, heavy cell)
    let fine = Scene { dt_cfd: t / 100.0, dt_dem: t / 1000.0, ..water() };
    assert_eq!(kind_of(&report(&fine), "coupling interval"), Some(Kind::Fine));
    let bad = Scene { dt_cfd: 2.5 * t, dt_dem: t / 100.0, end_time: 200.0 * t, ..water() };
    let r = report(&bad);
    assert_eq!(kind_of(&r, "coupling interval"), Some(Kind::Unstable));
    let f = r.findings.iter().find(|f| f.topic == "coupling interval").unwrap();
    assert!(f.says.contains("implicit_particle any"), "{}", f.says);
    // the same interval with implicit_particle (drag integrated every DEM step) is stable
    let ip = Scene { scheme: Scheme::ImplicitParticle, ..bad };
    assert_eq!(kind_of(&report(&ip), "coupling interval"), Some(Kind::Fine));
}

#[test]
fn an_interval_of_half_the_response_time_makes_the_transient_wrong() {
    let t = tau(&water());
    let coarse = Scene { dt_cfd: 0.5 * t, dt_dem: t / 100.0, end_time: 30.0 * t, ..water() };
    assert_eq!(kind_of(&report(&coarse), "transient"), Some(Kind::Warn));
    let fine = Scene { dt_cfd: t / 200.0, dt_dem: t / 2000.0, end_time: 30.0 * t, ..water() };
    assert_eq!(kind_of(&report(&fine), "transient"), Some(Kind::Fine));
}

#[test]
fn explicit_added_mass_heavier_than_the_particle_is_unstable_at_any_interval() {
    // rho_p = 400 in water: the added mass 0.5 rho_f V is 1.25 times the particle's
    let light = Scene { spheres: vec![sphere(1e-3, 400.0, 5.0)], ..water() };
    let r = report(&light);
    let f = r.findings.iter().find(|f| f.topic == "coupling interval").unwrap();
    assert_eq!(f.kind, Kind::Unstable, "{f:?}");
    // virtual mass is held explicitly in every momentum scheme
    for s in ["implicit none", "explicit none", "implicit_particle none"] {
        assert!(f.says.contains("at any coupling interval") && f.says.contains(s), "{s}: {}", f.says);
    }
    // a rising particle: its stepped rise is judged with a positive terminal speed
    let rise = r.findings.iter().find(|f| f.topic == "settling, stepped").unwrap();
    let (_, vt) = rules::derive(&light).iter().map(|x| (x.weight, x.terminal.unwrap())).next().unwrap();
    assert!(vt > 1e-3 && rise.number.contains(&format!("terminal {} m/s", rules::fmt(vt))), "{vt}: {}", rise.number);
    // the same particle without virtual mass, and the glass sphere with it: stable here
    let no_vm = Scene { effects: Effects { archimedes: true, ..Effects::default() }, ..light };
    assert_eq!(kind_of(&report(&no_vm), "coupling interval"), Some(Kind::Fine));
    assert_eq!(kind_of(&report(&water()), "coupling interval"), Some(Kind::Fine));
}

#[test]
fn virtual_mass_is_missing_in_water_and_negligible_in_air() {
    let no_vm = Scene { effects: Effects { archimedes: true, ..Effects::default() }, ..water() };
    assert_eq!(kind_of(&report(&no_vm), "virtual mass"), Some(Kind::Missing));
    assert_eq!(kind_of(&report(&water()), "virtual mass"), Some(Kind::Fine));
    let air_vm = Scene { effects: Effects { archimedes: true, virtual_mass: Some(0.5), ..Effects::default() }, ..air() };
    // 0.5 * 1.2 / 2500 = 2.4e-4 of the particle's mass, below NEGLIGIBLE
    assert!(0.5 * 1.2 / 2500.0 < rules::NEGLIGIBLE);
    assert_eq!(kind_of(&report(&air_vm), "virtual mass"), Some(Kind::Negligible));
    assert_eq!(kind_of(&report(&air()), "virtual mass"), Some(Kind::Fine));
}

#[test]
fn buoyancy_is_missing_in_water_without_archimedes_but_not_in_air() {
    let w = Scene { effects: Effects { virtual_mass: Some(0.5), ..Effects::default() }, ..water() };
    assert_eq!(kind_of(&report(&w), "buoyancy"), Some(Kind::Missing));
    assert_eq!(kind_of(&report(&water()), "buoyancy"), None);
    let a = Scene { effects: Effects::default(), ..air() };
    assert_eq!(kind_of(&report(&a), "buoyancy"), None);
}

#[test]
fn centre_void_fraction_on_cells_under_three_diameters_is_flagged() {
    let coarse = Scene { void_fraction: "centre".into(), ..water() };
    assert_eq!(kind_of(&report(&coarse), "void fraction model"), Some(Kind::Fine));
    let fine = Scene { void_fraction: "centre".into(), spheres: vec![sphere(1e-3, 2500.0, 2.0)], ..water() };
    assert_eq!(kind_of(&report(&fine), "void fraction model"), Some(Kind::Warn));
}

#[test]
fn a_dense_bed_on_cells_under_two_diameters_is_flagged() {
    let mut many = vec![sphere(1e-3, 2500.0, 1.5); 4];
    for s in &mut many {
        s.in_cell = 4;
    }
    let dense = Scene { spheres: many.clone(), eps_min_unclamped: 0.45, ..water() };
    assert_eq!(kind_of(&report(&dense), "dense bed on fine cells"), Some(Kind::Warn));
    let coarse: Vec<SphereFact> = (0..4).map(|_| SphereFact { in_cell: 4, ..sphere(1e-3, 2500.0, 3.0) }).collect();
    let ok = Scene { spheres: coarse, eps_min_unclamped: 0.45, ..water() };
    assert_eq!(kind_of(&report(&ok), "dense bed on fine cells"), None);
    let dilute = Scene { spheres: many, eps_min_unclamped: 0.95, ..water() };
    assert_eq!(kind_of(&report(&dilute), "dense bed on fine cells"), None);
}

/// A clump at rest alone in a water cell of `cell` m: d_v 2 mm, 5 spheres.
fn clump(extent: f64, cell: f64) -> ClumpFact {
    ClumpFact { spheres: 5, d_v: 2e-3, extent, rho_p: 2500.0, cell, cell_volume: cell.powi(3), eps: 1.0, cell_eps: 1.0, in_cell: 1, speed: 0.0 }
}

/// A scene of one clump and no free sphere.
fn clump_scene(c: ClumpFact) -> Scene {
    Scene { spheres: vec![], clumps: vec![c], ..water() }
}

fn clump_tau(sc: &Scene) -> f64 {
    rules::derive_clumps(sc)[0].tau()
}

#[test]
fn a_clump_coupling_interval_beyond_twice_its_response_time_is_unstable() {
    let base = clump_scene(clump(3e-3, 1e-2));
    let t = clump_tau(&base);
    // the volume-equivalent sphere's m / (dF/dslip): 2 mm glass in water, of order 0.05 s
    assert!(t > 1e-3 && t < 1.0, "{t}");
    let fine = Scene { dt_cfd: t / 100.0, dt_dem: t / 1000.0, ..clump_scene(clump(3e-3, 1e-2)) };
    assert_eq!(kind_of(&report(&fine), "clump coupling interval"), Some(Kind::Fine));
    let bad = Scene { dt_cfd: 2.5 * t, dt_dem: t / 100.0, end_time: 200.0 * t, ..clump_scene(clump(3e-3, 1e-2)) };
    let r = report(&bad);
    assert_eq!(kind_of(&r, "clump coupling interval"), Some(Kind::Unstable));
    let f = r.findings.iter().find(|f| f.topic == "clump coupling interval").unwrap();
    assert!(f.number.starts_with("clumps as volume-equivalent spheres") && f.says.contains("implicit_particle any"), "{f:?}");
    // the sphere rules do not see the clumps
    assert_eq!(kind_of(&r, "coupling interval"), None);
}

#[test]
fn a_clump_drag_law_range_is_judged_at_its_volume_equivalent_reynolds_number() {
    // at rest in still water: terminal Re = d_v v_t / nu of a 2 mm glass sphere ~ 500 < 1000
    let still = clump_scene(clump(3e-3, 1e-2));
    let re = rules::derive_clumps(&still)[0].re_high;
    assert!(re > 100.0 && re < 1000.0, "{re}");
    assert_eq!(kind_of(&report(&still), "clump drag law range"), Some(Kind::Fine));
    // a 5 m/s flow: Re = 2e-3 * 5 / 1e-6 = 1e4, beyond Schiller-Naumann's 1000
    let jet = Scene { fluid_speed: 5.0, ..clump_scene(clump(3e-3, 1e-2)) };
    assert_eq!(kind_of(&report(&jet), "clump drag law range"), Some(Kind::Warn));
}

#[test]
fn a_calibrated_clump_law_is_judged_against_the_reynolds_numbers_it_was_fitted_on() {
    let fitted = |hi: f64| crate::scene::validity::fitted((0.1, hi), "the fit of w.toml (its re_range)".into());
    // terminal Re ~500 of the glass clump in still water (test above): beyond a fit to 300 ...
    let narrow = Scene { drag_word: Some("MultiSphereDrag".into()), drag_validity: Some(fitted(300.0)), ..clump_scene(clump(3e-3, 1e-2)) };
    let r = report(&narrow);
    assert_eq!(kind_of(&r, "clump drag law range"), Some(Kind::Warn));
    let f = r.findings.iter().find(|f| f.topic == "clump drag law range").unwrap();
    assert!(f.says.contains("0.1..300") && f.says.contains("the fit of w.toml"), "{f:?}");
    // ... within a fit to 1000
    let wide = Scene { drag_validity: Some(fitted(1000.0)), ..narrow };
    assert_eq!(kind_of(&report(&wide), "clump drag law range"), Some(Kind::Fine));
    // no range known: a note, not a verdict
    let unknown = Scene { drag_validity: None, ..wide };
    let r = report(&unknown);
    assert_eq!(kind_of(&r, "clump drag law range"), Some(Kind::Note));
}

#[test]
fn a_clump_density_ratio_calls_for_virtual_mass_in_water_not_in_air() {
    // rho_f / rho_p = 0.4: added mass 0.5 * 0.4 = 20 % of the clump's
    let water_no_vm = Scene { effects: Effects { archimedes: true, ..Effects::default() }, ..clump_scene(clump(3e-3, 1e-2)) };
    assert_eq!(kind_of(&report(&water_no_vm), "clump virtual mass"), Some(Kind::Missing));
    // in air 0.5 * 1.2 / 2500 = 0.024 %: not needed, rightly not listed
    let in_air = Scene { spheres: vec![], clumps: vec![clump(3e-3, 1e-2)], ..air() };
    assert_eq!(kind_of(&report(&in_air), "clump virtual mass"), Some(Kind::Fine));
    // without Archimedes in water every clump is too heavy by rho_f / rho_p
    let no_buoyancy = Scene { effects: Effects::default(), ..clump_scene(clump(3e-3, 1e-2)) };
    assert_eq!(kind_of(&report(&no_buoyancy), "clump buoyancy"), Some(Kind::Missing));
}

#[test]
fn a_clump_larger_than_its_cell_is_flagged() {
    let big = Scene { spheres: vec![], clumps: vec![clump(6e-3, 4e-3)], ..water() };
    assert_eq!(kind_of(&report(&big), "clump larger than a cell"), Some(Kind::Warn));
    let small = Scene { spheres: vec![], clumps: vec![clump(6e-3, 1e-2)], ..water() };
    assert_eq!(kind_of(&report(&small), "clump larger than a cell"), None);
}

#[test]
fn the_self_induced_velocity_is_flagged_on_cells_near_the_particle_size_unless_corrected() {
    let t = tau(&water());
    let on = |cell_over_d: f64, corrected: bool| Scene { spheres: vec![sphere(1e-3, 2500.0, cell_over_d)], self_induced: corrected, dt_cfd: t / 20.0, dt_dem: t / 200.0, ..water() };
    assert_eq!(kind_of(&report(&on(2.5, false)), "self-induced velocity"), Some(Kind::Warn));
    assert_eq!(kind_of(&report(&on(2.5, true)), "self-induced velocity"), Some(Kind::Fine));
    // in a bed the lone-sphere estimate does not apply
    let bed = Scene { eps_min_unclamped: 0.5, ..on(2.5, false) };
    assert_eq!(kind_of(&report(&bed), "self-induced velocity"), None);
    // much coarser cells: the feedback spreads over a large fluid mass
    assert_eq!(kind_of(&report(&on(40.0, false)), "self-induced velocity"), None);
}

#[test]
fn shear_lift_is_missing_in_strong_shear_and_negligible_without_it() {
    // Re_shear = d^2 |curl u| / nu = 1e-6 * 100 / 1e-6 = 100: Saffman ~ 0.171 * 10 of the drag
    let sheared = Scene { spheres: vec![SphereFact { vorticity: 100.0, ..sphere(1e-3, 2500.0, 5.0) }], ..water() };
    assert_eq!(kind_of(&report(&sheared), "shear lift"), Some(Kind::Missing));
    let listed = Scene { effects: Effects { archimedes: true, virtual_mass: Some(0.5), lift: true, ..Effects::default() }, ..water() };
    assert_eq!(kind_of(&report(&listed), "shear lift"), Some(Kind::Negligible));
    assert_eq!(kind_of(&report(&water()), "shear lift"), Some(Kind::Fine));
}

#[test]
fn viscous_torque_is_negligible_on_a_lone_still_sphere_and_missing_on_a_spinning_one() {
    let listed = Scene { effects: Effects { archimedes: true, torque: true, ..Effects::default() }, ..water() };
    assert_eq!(kind_of(&report(&listed), "viscous torque"), Some(Kind::Negligible));
    // Re_rotation = d^2 omega / nu = 1e-6 * 10 / 1e-6 = 10; spin stopped in 2500e-6 / 60e-3 s
    let spinning = Scene { spheres: vec![SphereFact { spin: 10.0, ..sphere(1e-3, 2500.0, 5.0) }], ..water() };
    assert_eq!(kind_of(&report(&spinning), "viscous torque"), Some(Kind::Missing));
    assert_eq!(kind_of(&report(&water()), "viscous torque"), Some(Kind::Fine));
}

#[test]
fn a_courant_number_above_one_is_flagged() {
    // Co = U dt / dx: 1 m/s * 1e-5 s / 5e-3 m = 2e-3
    assert_eq!(kind_of(&report(&water()), "CFD Courant number"), Some(Kind::Fine));
    let fast = Scene { fluid_speed: 1000.0, ..water() };
    assert_eq!(kind_of(&report(&fast), "CFD Courant number"), Some(Kind::Warn));
}

#[test]
fn a_dem_step_beyond_a_fifth_of_the_rayleigh_time_is_unstable() {
    let tr = super::numbers::rayleigh_time(0.5e-3, 2500.0, 1e7, 0.3);
    let ok = Scene { dt_dem: 0.1 * tr, ..water() };
    assert_eq!(kind_of(&report(&ok), "DEM step"), Some(Kind::Fine));
    let two = vec![sphere(1e-3, 2500.0, 5.0); 2];
    let bad = Scene { dt_dem: 0.5 * tr, spheres: two, ..water() };
    assert_eq!(kind_of(&report(&bad), "DEM step"), Some(Kind::Unstable));
    assert!(report(&bad).verdict().contains("UNSTABLE"));
    // a lone sphere has nothing to collide with but walls: said, not judged unstable
    let lone = Scene { dt_dem: 0.5 * tr, ..water() };
    assert_eq!(kind_of(&report(&lone), "DEM step"), Some(Kind::Note));
}

#[test]
fn the_speed_bound_exceeds_every_speed_drag_allows() {
    let sc = water();
    let r = report(&sc);
    let vt = derive(&sc)[0].terminal.unwrap();
    let bound = r.speed_bound.unwrap();
    assert!(bound >= 10.0 * vt && bound.is_finite(), "{bound} vs {vt}");
}

#[test]
fn a_dem_step_beyond_a_tenth_of_the_hertz_time_at_jet_speed_is_unstable() {
    let (r, rho, e, nu) = (0.5e-3, 2500.0, 1e7, 0.3);
    let two = vec![sphere(1e-3, rho, 5.0); 2];
    // a 40 m/s jet: impacts at 40 m/s last th; a DEM step of 0.15 th (still under 20 % of the
    // Rayleigh time: the speed-free rule passes it)
    let th = super::numbers::hertz_time(r, rho, e, nu, 40.0);
    let tr = super::numbers::rayleigh_time(r, rho, e, nu);
    assert!(0.15 * th < 0.2 * tr, "{th} {tr}");
    let jet = Scene { fluid_speed: 40.0, dt_dem: 0.15 * th, dt_cfd: 1.5 * th, spheres: two.clone(), ..water() };
    let r_jet = report(&jet);
    assert_eq!(kind_of(&r_jet, "DEM step"), Some(Kind::Fine));
    assert_eq!(kind_of(&r_jet, "DEM step at impact speed"), Some(Kind::Unstable));
    // the same step in still water: impacts at the terminal speed (~0.15 m/s) last (40 / 0.15)^0.2
    // ~ 3 times longer
    let still = Scene { dt_dem: 0.15 * th, dt_cfd: 1.5 * th, spheres: two, ..water() };
    assert_eq!(kind_of(&report(&still), "DEM step at impact speed"), Some(Kind::Fine));
}

#[test]
fn the_hertz_time_has_its_closed_form() {
    // m_eff = m / 2, r_eff = r / 2, Y_eff = E / (2 (1 - nu^2)): 2.87 (m_eff^2 / (r_eff Y_eff^2 v))^0.2
    let (r, rho, e, nu, v) = (1.5e-3f64, 2505.0, 1e7, 0.45, 10.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let y = e / (2.0 * (1.0 - nu * nu));
    let expected = 2.87 * ((m / 2.0).powi(2) / (r / 2.0 * y * y * v)).powf(0.2);
    assert!((super::numbers::hertz_time(r, rho, e, nu, v) / expected - 1.0).abs() < 1e-12);
    // v^-1/5: 32 times faster, half the time
    assert!((super::numbers::hertz_time(r, rho, e, nu, 32.0 * v) / expected - 0.5).abs() < 1e-12);
}
