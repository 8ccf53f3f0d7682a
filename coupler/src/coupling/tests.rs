// SPDX-License-Identifier: GPL-3.0-or-later
//! The coupling step's balances and channel contracts on a synthetic scene.

use super::*;
use crate::case::Interpolation;
use nalgebra::Vector3;

/// A case with model type `model_type` and the force words `forces` (each `model = "..."`
/// line of a `[[forces]]` table, parameters allowed after the word).
fn spec_with(momentum: &str, model_type: &str, forces: &[&str]) -> CaseSpec {
    let tables: String = forces.iter().map(|f| format!("[[forces]]\nmodel = {f}\n")).collect();
    toml::from_str(&format!(
        r#"
        [case]
        name = "t"
        [fluid]
        case_dir = "."
        rho = 10.0
        [dem]
        script = "x"
        [coupling]
        interval = 1
        end_time = 1.0
        momentum = "{momentum}"
        model_type = "{model_type}"
{tables}
        "#
    ))
    .unwrap()
}

fn spec(momentum: &str) -> CaseSpec {
    toml::from_str(&format!(
        r#"
        [case]
        name = "t"
        [fluid]
        case_dir = "."
        rho = 10.0
        [dem]
        script = "x"
        [coupling]
        interval = 1
        end_time = 1.0
        momentum = "{momentum}"
        [[forces]]
        model = "DiFeliceDrag"
        [[forces]]
        model = "Archimedes"
        "#
    ))
    .unwrap()
}

/// Deterministic pseudo-random numbers in [0, 1) (no dependency needed for a test).
fn lcg(state: &mut u64) -> f64 {
    *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn scene(coupling: &Coupling) -> (Particles, FluidState) {
    let mut s = 7u64;
    let n = 300;
    let mut p = Particles::default();
    for i in 0..n {
        p.id.push(i);
        p.radius.push(2e-4 + 1e-4 * lcg(&mut s));
        p.x.push([0.01 * lcg(&mut s), 0.01 * lcg(&mut s), 0.01 * lcg(&mut s)]);
        p.v.push([lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5]);
    }
    let nc = coupling.n_cells();
    let f = FluidState {
        u: (0..nc).map(|_| [lcg(&mut s), lcg(&mut s) - 0.5, 0.3 * lcg(&mut s)]).collect(),
        nu: vec![1.5e-4; nc],
        p_kinematic: vec![0.0; nc],
        grad_p_kinematic: (0..nc).map(|_| [lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, 9.81 + lcg(&mut s)]).collect(),
        div_tau_kinematic: (0..nc).map(|_| [lcg(&mut s) - 0.5, 0.1 * lcg(&mut s), lcg(&mut s) - 0.5]).collect(),
    };
    (p, f)
}

fn mesh() -> PolyMesh {
    PolyMesh::structured_box(Vector3::zeros(), Vector3::new(0.01, 0.01, 0.01), [6, 5, 4]).unwrap()
}

fn total_drag(c: &Coupling) -> [f64; 3] {
    c.drag_out.force.iter().fold([0.0; 3], |s, f| [s[0] + f[0], s[1] + f[1], s[2] + f[2]])
}

fn assert_close(a: [f64; 3], b: [f64; 3]) {
    let scale = b.iter().map(|x| x.abs()).fold(0.0, f64::max);
    for k in 0..3 {
        assert!((a[k] - b[k]).abs() <= 1e-9 * scale, "component {k}: {} vs {}", a[k], b[k]);
    }
}

#[test]
fn implicit_exchange_is_minus_the_drag_on_the_particles() {
    let mut c = Coupling::new(&spec("implicit"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let (p, f) = scene(&c);
    c.compute(&p, &f).unwrap();
    // The fluid feels -Ksl (U - Us) per unit volume; summed over cells it must cancel the drag.
    let vols = c.mesh.cell_volumes();
    let mut on_fluid = [0.0; 3];
    for cell in 0..c.n_cells() {
        for k in 0..3 {
            on_fluid[k] -= c.exchange.fields.ksl[cell] * vols[cell] * (f.u[cell][k] - c.exchange.fields.us[cell][k]);
        }
    }
    let drag = total_drag(&c);
    assert_close(on_fluid.map(|x| -x), drag);
}

#[test]
fn explicit_exchange_is_minus_the_drag_on_the_particles() {
    let mut c = Coupling::new(&spec("explicit"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let (p, f) = scene(&c);
    c.compute(&p, &f).unwrap();
    let vols = c.mesh.cell_volumes();
    let mut on_fluid = [0.0; 3];
    for cell in 0..c.n_cells() {
        for k in 0..3 {
            on_fluid[k] += c.exchange.fields.f_explicit[cell][k] * vols[cell];
        }
    }
    assert_close(on_fluid.map(|x| -x), total_drag(&c));
}

#[test]
fn only_listed_effects_reach_the_channels() {
    let mut s = spec("implicit");
    s.forces.clear();
    let c = Coupling::new(&s, mesh(), [0.0, 0.0, -9.81]).unwrap();
    let fluid = c.fluid_arrays();
    assert!(!fluid.contains(&ArrayId::Ksl) && !fluid.contains(&ArrayId::Us) && !fluid.contains(&ArrayId::Nu));
    let c = Coupling::new(&spec("explicit"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let fluid = c.fluid_arrays();
    assert!(fluid.contains(&ArrayId::FExplicit) && !fluid.contains(&ArrayId::Ksl));
}

fn sum(v: &[[f64; 3]]) -> [f64; 3] {
    v.iter().fold([0.0; 3], |s, f| [s[0] + f[0], s[1] + f[1], s[2] + f[2]])
}

#[test]
fn fluid_and_dem_arrays_follow_the_listed_forces() {
    // Model B, drag + buoyancy: no pressure gradient, stress divergence, Omega or Torque (and,
    // without a Ksl limit, no explicit source).
    let c = Coupling::new(&no_limit(spec("implicit")), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let fluid = c.fluid_arrays();
    for a in [ArrayId::GradPKinematic, ArrayId::DivTauKinematic, ArrayId::FExplicit] {
        assert!(!fluid.contains(&a), "{a:?} in {fluid:?}");
    }
    let dem = c.dem_arrays();
    assert!(!dem.contains(&ArrayId::Omega) && !dem.contains(&ArrayId::Torque));
    // Model A with grad p and viscous forces: both arrays, nothing else new.
    let s = no_limit(spec_with("implicit", "A", &["\"DiFeliceDrag\"", "\"gradPForce\"", "\"viscForce\""]));
    let fluid = Coupling::new(&s, mesh(), [0.0; 3]).unwrap().fluid_arrays();
    assert!(fluid.contains(&ArrayId::GradPKinematic) && fluid.contains(&ArrayId::DivTauKinematic));
    assert!(!fluid.contains(&ArrayId::FExplicit));
    // gradPForce alone (Bfull-like) asks only for the pressure gradient.
    let s = spec_with("implicit", "Bfull", &["\"gradPForce\""]);
    let fluid = Coupling::new(&s, mesh(), [0.0; 3]).unwrap().fluid_arrays();
    assert!(fluid.contains(&ArrayId::GradPKinematic) && !fluid.contains(&ArrayId::DivTauKinematic));
    // Lift in implicit mode adds the explicit source (once) and nu; a torque model adds Omega/Torque.
    let s = spec_with("implicit", "B", &["\"DiFeliceDrag\"", "\"Archimedes\"", "\"MeiLift\"", "\"viscousTorque\""]);
    let c = Coupling::new(&s, mesh(), [0.0; 3]).unwrap();
    let fluid = c.fluid_arrays();
    assert!(fluid.contains(&ArrayId::Ksl) && fluid.contains(&ArrayId::Nu));
    assert_eq!(fluid.iter().filter(|a| **a == ArrayId::FExplicit).count(), 1);
    assert!(!fluid.contains(&ArrayId::GradPKinematic));
    let dem = c.dem_arrays();
    assert!(dem.contains(&ArrayId::Omega) && dem.contains(&ArrayId::Torque));
    let s = spec_with("explicit", "B", &["\"DiFeliceDrag\"", "\"Archimedes\"", "\"virtualMassForce\""]);
    let fluid = Coupling::new(&s, mesh(), [0.0; 3]).unwrap().fluid_arrays();
    assert_eq!(fluid.iter().filter(|a| **a == ArrayId::FExplicit).count(), 1);
}

/// Without a Ksl limit (and minimum solid fraction 0) nothing can move into the explicit source.
fn no_limit(mut s: CaseSpec) -> CaseSpec {
    s.coupling.ksl_limit = f64::INFINITY;
    s.coupling.min_solid_fraction = 0.0;
    s
}

fn with_limits(momentum: &str, ksl_limit: f64, min_solid_fraction: f64) -> CaseSpec {
    let mut s = spec(momentum);
    s.coupling.ksl_limit = ksl_limit;
    s.coupling.min_solid_fraction = min_solid_fraction;
    s
}

/// Sum over cells of the force on the fluid: implicit -Ksl (U - Us) plus explicit source, N.
fn force_on_fluid(c: &Coupling, f: &FluidState) -> [f64; 3] {
    let vols = c.mesh.cell_volumes();
    let mut on_fluid = [0.0; 3];
    for cell in 0..c.n_cells() {
        for k in 0..3 {
            on_fluid[k] += vols[cell]
                * (c.exchange.fields.f_explicit[cell][k] - c.exchange.fields.ksl[cell] * (f.u[cell][k] - c.exchange.fields.us[cell][k]));
        }
    }
    on_fluid
}

#[test]
fn case_file_keys_for_the_ksl_limit_have_cfdem_defaults() {
    let s = spec("implicit_particle");
    assert_eq!(s.coupling.momentum, Momentum::ImplicitParticle);
    assert!(s.coupling.ksl_limit.is_infinite(), "no cap unless asked");
    assert_eq!(s.coupling.min_solid_fraction, 0.0);
    let text = "interval = 1\nend_time = 1.0\nmomentum = \"implicit\"\nksl_limit = inf\nmin_solid_fraction = 0.25\n";
    let back: crate::case::CouplingSpec = toml::from_str(text).unwrap();
    assert!(back.ksl_limit.is_infinite() && back.min_solid_fraction == 0.25);
    for (limit, min) in [(0.0, 0.0), (-1.0, 0.0), (f64::NAN, 0.0), (1e10, -0.1), (1e10, 1.0)] {
        let err = Coupling::new(&with_limits("implicit", limit, min), mesh(), [0.0; 3]).err().expect("refused");
        assert!(err.to_string().contains("coupling."), "{err}");
    }
}

#[test]
fn newton_third_law_holds_with_the_ksl_cap_and_minimum_solid_fraction() {
    for momentum in ["implicit", "implicit_particle"] {
        // The unlimited exchange first, to construct the limits from it.
        let mut free = Coupling::new(&with_limits(momentum, f64::INFINITY, 0.0), mesh(), [0.0, 0.0, -9.81]).unwrap();
        let (p, f) = scene(&free);
        free.compute(&p, &f).unwrap();
        let occupied: Vec<usize> = (0..free.n_cells()).filter(|&c| free.exchange.fields.ksl[c] > 0.0).collect();
        assert!(occupied.len() > 20);
        // The minimum solid fraction is the median of the occupied cells'; the limit is the
        // Ksl of one cell above that minimum exactly (that cell is at the cap, not above it).
        let mut solid: Vec<f64> = occupied.iter().map(|&c| 1.0 - free.vf.eps[c]).collect();
        solid.sort_by(f64::total_cmp);
        let min_solid = solid[solid.len() / 2];
        let mut ksl: Vec<f64> = occupied.iter().filter(|&&c| 1.0 - free.vf.eps[c] >= min_solid).map(|&c| free.exchange.fields.ksl[c]).collect();
        ksl.sort_by(f64::total_cmp);
        let limit = ksl[3 * ksl.len() / 4];
        let at_cap = occupied.iter().copied().find(|&c| free.exchange.fields.ksl[c] == limit && 1.0 - free.vf.eps[c] >= min_solid).unwrap();

        let mut c = Coupling::new(&with_limits(momentum, limit, min_solid), mesh(), [0.0, 0.0, -9.81]).unwrap();
        let stats = c.compute(&p, &f).unwrap();
        let (mut capped, mut off) = (0, 0);
        for &cell in &occupied {
            let (before, after, phi) = (free.exchange.fields.ksl[cell], c.exchange.fields.ksl[cell], 1.0 - c.vf.eps[cell]);
            if phi < min_solid {
                assert_eq!(after, 0.0, "cell {cell} below the minimum solid fraction");
                off += 1;
            } else if before > limit {
                assert_eq!(after, limit, "cell {cell} capped");
                capped += 1;
            } else {
                assert_eq!(after, before, "cell {cell} untouched");
            }
        }
        assert_eq!(c.exchange.fields.ksl[at_cap], limit, "exactly at the cap: kept");
        assert!(capped > 0 && off > 0, "{momentum}: capped {capped}, off {off}");
        assert_eq!(stats.ksl_limited, capped + off);
        assert!(c.exchange.fields.ksl.iter().all(|k| *k <= limit));
        // Newton's third law: the fluid feels minus the drag on the particles, as unlimited.
        let on_fluid = force_on_fluid(&c, &f);
        assert_close(on_fluid.map(|x| -x), total_drag(&c));
        assert_close(on_fluid, force_on_fluid(&free, &f));
        assert!(c.exchange.fields.f_explicit.iter().flatten().any(|x| *x != 0.0));
        assert!(c.fluid_arrays().contains(&ArrayId::FExplicit));
    }
}

#[test]
fn arrays_follow_the_momentum_options() {
    let g = [0.0, 0.0, -9.81];
    let fluid = |s: CaseSpec| Coupling::new(&s, mesh(), g).unwrap().fluid_arrays();
    let dem = |s: CaseSpec| Coupling::new(&s, mesh(), g).unwrap().dem_arrays();
    let has = |a: &[ArrayId], id| a.contains(&id);
    // Implicit with the defaults (no cap, no minimum): no explicit source is exchanged.
    let a = fluid(spec("implicit"));
    assert!(has(&a, ArrayId::Ksl) && has(&a, ArrayId::Us) && !has(&a, ArrayId::FExplicit));
    // A finite cap may move part of the drag to the explicit source.
    let a = fluid(with_limits("implicit", 1e10, 0.0));
    assert!(has(&a, ArrayId::Ksl) && has(&a, ArrayId::FExplicit));
    let a = fluid(with_limits("implicit", f64::INFINITY, 0.0));
    assert!(has(&a, ArrayId::Ksl) && !has(&a, ArrayId::FExplicit));
    let a = fluid(with_limits("implicit", f64::INFINITY, 0.05));
    assert!(has(&a, ArrayId::Ksl) && has(&a, ArrayId::FExplicit));
    // Explicit: no Ksl whatever the limits; the DEM gets the whole force.
    let a = fluid(with_limits("explicit", 1.0, 0.5));
    assert!(!has(&a, ArrayId::Ksl) && !has(&a, ArrayId::Us) && has(&a, ArrayId::FExplicit));
    let d = dem(spec("explicit"));
    assert!(has(&d, ArrayId::Force) && !has(&d, ArrayId::DragCoefficient) && !has(&d, ArrayId::FluidVelocity));
    assert!(!has(&dem(spec("implicit")), ArrayId::DragCoefficient));
    // Implicit particle-side: fluid as implicit, DEM gets K and uf besides Force.
    assert_eq!(fluid(with_limits("implicit_particle", f64::INFINITY, 0.0)), fluid(with_limits("implicit", f64::INFINITY, 0.0)));
    assert_eq!(fluid(spec("implicit_particle")), fluid(spec("implicit")));
    let d = dem(spec("implicit_particle"));
    assert!(has(&d, ArrayId::Force) && has(&d, ArrayId::DragCoefficient) && has(&d, ArrayId::FluidVelocity));
    // No drag law: nothing for the DEM to integrate, nothing to limit.
    let mut s = spec("implicit_particle");
    s.forces.retain(|f| f.model != "DiFeliceDrag");
    assert!(!has(&dem(s.clone()), ArrayId::DragCoefficient));
    assert!(!has(&fluid(s), ArrayId::FExplicit));
}

#[test]
fn implicit_particle_sends_k_and_uf_and_keeps_the_drag_out_of_force() {
    let g = [0.0, 0.0, -9.81];
    let mut c = Coupling::new(&spec("implicit_particle"), mesh(), g).unwrap();
    let (p, f) = scene(&c);
    c.compute(&p, &f).unwrap();
    // The same case without the drag law: its force is exactly the non-drag force.
    let mut s = spec("implicit");
    s.forces.retain(|f| f.model != "DiFeliceDrag");
    let mut b = Coupling::new(&s, mesh(), g).unwrap();
    b.compute(&p, &f).unwrap();
    let name = format!("/tandem-coupling-test-{}", std::process::id());
    let specs: Vec<tandem_channel::ArraySpec> = c.dem_arrays().into_iter().map(tandem_channel::ArraySpec).collect();
    let mut seg = Segment::create(&name, tandem_channel::PeerKind::Dem, p.len(), &specs).unwrap();
    seg.unlink();
    c.write_dem(&mut seg);
    let force = seg.f64s(ArrayId::Force).unwrap();
    let k = seg.f64s(ArrayId::DragCoefficient).unwrap();
    let uf = seg.f64s(ArrayId::FluidVelocity).unwrap();
    let mut with_drag = 0;
    for i in 0..p.len() {
        assert_eq!(&force[3 * i..3 * i + 3], &b.force[i][..], "sphere {i}: Force row holds no drag");
        match c.cell[i] {
            Some(cell) => {
                assert!(k[i] > 0.0);
                assert_eq!(&uf[3 * i..3 * i + 3], &f.u[cell][..]);
                with_drag += 1;
            }
            None => assert!(k[i] == 0.0 && uf[3 * i..3 * i + 3] == [0.0; 3]),
        }
        // What LIGGGHTS will apply at the published velocity is the drag computed here.
        for d in 0..3 {
            let drag = k[i] * (uf[3 * i + d] - p.v[i][d]);
            assert!((drag - c.drag_out.force[i][d]).abs() <= 1e-15 * c.drag_out.force[i][d].abs().max(1e-30));
            // particle_forces() still reports the whole fluid force (monitors).
            let total = c.particle_forces()[i][d];
            assert!((total - (b.force[i][d] + c.drag_out.force[i][d])).abs() <= 1e-12 * total.abs().max(1e-20));
        }
    }
    assert!(with_drag > 100);
}

#[test]
fn model_a_adds_grad_p_and_viscous_forces_in_si() {
    let s = spec_with("implicit", "A", &["\"gradPForce\"", "\"viscForce\""]);
    let mut c = Coupling::new(&s, mesh(), [0.0, 0.0, -9.81]).unwrap();
    let (p, f) = scene(&c);
    c.compute(&p, &f).unwrap();
    for i in 0..p.len() {
        let Some(cell) = c.cell[i] else {
            assert_eq!(c.force[i], [0.0; 3]);
            continue;
        };
        let vp = sphere_volume(p.radius[i]);
        for k in 0..3 {
            let expect = vp * 10.0 * (f.div_tau_kinematic[cell][k] - f.grad_p_kinematic[cell][k]);
            assert!((c.force[i][k] - expect).abs() <= 1e-12 * expect.abs().max(1e-30));
        }
    }
    // Neither has an explicit reaction on the fluid (CFDEM: DEM side only).
    assert!(c.exchange.fields.f_explicit.iter().flatten().all(|x| *x == 0.0));
}

#[test]
fn newton_third_law_holds_with_lift_and_virtual_mass() {
    for momentum in ["implicit", "explicit"] {
        let s = spec_with(momentum, "B", &["\"DiFeliceDrag\"", "\"Archimedes\"", "\"MeiLift\"", "\"virtualMassForce\""]);
        let mut c = Coupling::new(&s, mesh(), [0.0, 0.0, -9.81]).unwrap();
        c.set_coupling_dt(1e-3);
        let (mut p, mut f) = scene(&c);
        c.compute(&p, &f).unwrap();
        // Second step: particles moved on and the fluid changed, so virtual mass acts.
        for v in p.v.iter_mut() {
            v[0] += 0.05;
        }
        for u in f.u.iter_mut() {
            u[2] -= 0.02;
        }
        c.compute(&p, &f).unwrap();
        let reacting = sum(&c.reacting);
        assert!(reacting.iter().any(|x| x.abs() > 0.0));
        let vols = c.mesh.cell_volumes();
        let explicit = c.exchange.fields.f_explicit.iter().zip(vols).fold([0.0; 3], |s, (f, v)| [s[0] + f[0] * v, s[1] + f[1] * v, s[2] + f[2] * v]);
        let on_particles = match momentum {
            // Drag goes through Ksl/Us (checked by its own test); the rest is explicit.
            "implicit" => reacting,
            _ => {
                let d = total_drag(&c);
                [d[0] + reacting[0], d[1] + reacting[1], d[2] + reacting[2]]
            }
        };
        assert_close(explicit.map(|x| -x), on_particles);
    }
}

#[test]
fn virtual_mass_follows_particles_by_id_when_rows_are_reordered() {
    let s = spec_with("implicit", "B", &["\"virtualMassForce\"", "\"Archimedes\""]);
    let mut c = Coupling::new(&s, mesh(), [0.0; 3]).unwrap();
    c.set_coupling_dt(2e-3);
    let (p, f) = scene(&c);
    c.compute(&p, &f).unwrap();
    assert!(c.reacting.iter().all(|x| *x == [0.0; 3]), "no history on the first step");
    // Next step: every particle accelerates by a known amount and rows come in reverse order.
    let mut q = Particles::default();
    for i in (0..p.len()).rev() {
        q.id.push(p.id[i]);
        q.radius.push(p.radius[i]);
        q.x.push(p.x[i]);
        q.v.push([p.v[i][0] + 0.01 * i as f64, p.v[i][1], p.v[i][2]]);
    }
    c.compute(&q, &f).unwrap();
    for (row, i) in (0..p.len()).rev().enumerate() {
        let expect = if c.cell[row].is_some() {
            // Same fluid velocity, v up by 0.01 i: slip down by 0.01 i over dt.
            -0.5 * 10.0 * sphere_volume(p.radius[i]) * 0.01 * i as f64 / 2e-3
        } else {
            0.0
        };
        let got = c.reacting[row][0];
        assert!((got - expect).abs() <= 1e-9 * expect.abs().max(1e-20), "id {i}: {got} vs {expect}");
    }
}

#[test]
fn viscous_torque_uses_gauss_vorticity_and_dem_omega() {
    let s = spec_with("implicit", "B", &["\"viscousTorque\"", "\"Archimedes\""]);
    let mut c = Coupling::new(&s, mesh(), [0.0; 3]).unwrap();
    let (mut p, mut f) = scene(&c);
    // Rigid rotation about z at 3 rad/s: curl U = (0, 0, 6) in interior cells.
    let centres: Vec<_> = c.mesh.cell_centres().to_vec();
    f.u = centres.iter().map(|x| [-3.0 * (x.y - 0.005), 3.0 * (x.x - 0.005), 0.0]).collect();
    assert!(c.compute(&p, &f).is_err(), "Omega missing from the DEM rows");
    p.omega = vec![[0.0, 0.0, 1.0]; p.len()];
    c.compute(&p, &f).unwrap();
    let ni = c.mesh.n_internal_faces() as u32;
    let mut checked = 0;
    for i in 0..p.len() {
        let Some(cell) = c.cell[i] else { continue };
        if !c.mesh.cell_faces(cell).iter().all(|&f| f < ni) {
            continue;
        }
        let mu = 10.0 * 1.5e-4;
        let expect = 8.0 * std::f64::consts::PI * mu * p.radius[i].powi(3) * (3.0 - 1.0);
        assert!((c.torque[i][2] - expect).abs() < 1e-9 * expect);
        assert!(c.torque[i][0].abs() < 1e-9 * expect && c.torque[i][1].abs() < 1e-9 * expect);
        checked += 1;
    }
    assert!(checked > 10);
}

fn spec_vf_interp(vf: &str, interp: &str) -> CaseSpec {
    let mut s = spec("implicit");
    s.void_fraction.model = vf.into();
    s.coupling.interpolation = match interp {
        "linear" => Interpolation::Linear,
        _ => Interpolation::Cell,
    };
    s
}

/// Force on the fluid: implicit part -Ksl V (U - Us) plus the explicit source.
fn on_fluid_total(c: &Coupling, f: &FluidState) -> [f64; 3] {
    let vols = c.mesh.cell_volumes();
    let mut t = [0.0; 3];
    for cell in 0..c.n_cells() {
        for k in 0..3 {
            t[k] -= c.exchange.fields.ksl[cell] * vols[cell] * (f.u[cell][k] - c.exchange.fields.us[cell][k]);
            if let Some(fe) = c.exchange.fields.f_explicit.get(cell) {
                t[k] += fe[k] * vols[cell];
            }
        }
    }
    t
}

#[test]
fn drag_and_exchange_balance_for_every_void_fraction_model_and_interpolation() {
    for vf in ["centre", "divided", "bigParticle"] {
        for interp in ["cell", "linear"] {
            let mut c = Coupling::new(&spec_vf_interp(vf, interp), mesh(), [0.0, 0.0, -9.81]).unwrap();
            let (p, f) = scene(&c);
            c.compute(&p, &f).unwrap();
            let on_fluid = on_fluid_total(&c, &f);
            assert_close(on_fluid.map(|x| -x), total_drag(&c));
        }
    }
}

#[test]
fn linear_interpolation_is_exact_for_a_linear_field_inside() {
    let mut c = Coupling::new(&spec_vf_interp("centre", "linear"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let centres: Vec<[f64; 3]> = c.mesh.cell_centres().iter().map(|x| [x[0], x[1], x[2]]).collect();
    let field = |x: [f64; 3]| [0.1 + 3.0 * x[0] - 2.0 * x[2], -0.2 + 5.0 * x[1], 0.05 + 1.0 * x[0] + 4.0 * x[1]];
    let nc = c.n_cells();
    let f = FluidState { u: centres.iter().map(|x| field(*x)).collect(), nu: vec![1.5e-4; nc], ..Default::default() };
    // one sphere well inside the box, off its cell centre
    let p = Particles { id: vec![1], radius: vec![1e-4], x: vec![[0.0051, 0.0047, 0.0052]], v: vec![[0.0; 3]], ..Default::default() };
    c.compute(&p, &f).unwrap();
    let exact = field(p.x[0]);
    for k in 0..3 {
        assert!((c.fluid_at.uf[0][k] - exact[k]).abs() < 1e-12, "component {k}: {} vs {}", c.fluid_at.uf[0][k], exact[k]);
    }
    // and "cell" gives the cell value instead
    let mut c2 = Coupling::new(&spec_vf_interp("centre", "cell"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    c2.compute(&p, &f).unwrap();
    let cell = c2.cell[0].unwrap();
    assert_eq!(c2.fluid_at.uf[0], f.u[cell]);
}


/// A scene big enough that rayon splits every per-sphere stage (PAR_MIN_SPHERES rows a task).
fn big_scene(c: &Coupling, n: usize) -> (Particles, FluidState) {
    let (_, f) = scene(c);
    let mut s = 11u64;
    let mut p = Particles::default();
    for i in 0..n {
        p.id.push(i as i32);
        p.radius.push(1e-4 + 1e-4 * lcg(&mut s));
        p.x.push([0.01 * lcg(&mut s), 0.01 * lcg(&mut s), 0.01 * lcg(&mut s)]);
        p.v.push([lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5]);
    }
    (p, f)
}

#[test]
fn threads_do_not_change_a_single_bit() {
    // The per-sphere stages run on rayon; each sphere's arithmetic is the serial one, so one
    // thread and four give identical forces and exchange fields (no tolerance).
    for interp in ["cell", "linear"] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut c = Coupling::new(&spec_vf_interp("divided", interp), mesh(), [0.0, 0.0, -9.81]).unwrap();
                let (p, f) = big_scene(&c, 5 * drag_stage::PAR_MIN_SPHERES + 17);
                c.compute(&p, &f).unwrap();
                (c.force.clone(), c.drag_out.k.clone(), c.exchange.fields.ksl.clone(), c.exchange.fields.f_explicit.clone(), c.cell.clone())
            })
        };
        let (one, four) = (run(1), run(4));
        assert!(one == four, "{interp}: results differ between 1 and 4 threads");
    }
}

#[test]
fn each_rank_gets_back_the_forces_of_its_own_rows() {
    use tandem_channel::{ArraySpec, PeerKind};
    let mut c = Coupling::new(&spec("implicit"), mesh(), [0.0, 0.0, -9.81]).unwrap();
    let (p, f) = scene(&c);
    // Two ranks' channels holding rows 0..120 and 120..300 of the scene.
    let arrays: Vec<ArraySpec> = c.dem_arrays().into_iter().map(ArraySpec).collect();
    let split = 120;
    let mut segs: Vec<Segment> = (0..2).map(|r| Segment::create(&format!("/tandem-unit-{}-{r}", std::process::id()), PeerKind::Dem, 400, &arrays).unwrap()).collect();
    for (seg, rows) in segs.iter_mut().zip([0..split, split..p.len()]) {
        seg.i32s_mut(ArrayId::Id).unwrap()[..rows.len()].copy_from_slice(&p.id[rows.clone()]);
        seg.f64s_mut(ArrayId::Radius).unwrap()[..rows.len()].copy_from_slice(&p.radius[rows.clone()]);
        seg.f64s_mut(ArrayId::X).unwrap()[..3 * rows.len()].copy_from_slice(p.x[rows.clone()].as_flattened());
        seg.f64s_mut(ArrayId::V).unwrap()[..3 * rows.len()].copy_from_slice(p.v[rows.clone()].as_flattened());
    }
    let ranges = [0..split, split..p.len()];
    let mut gathered = Particles::default();
    gathered.read_ranks(segs.iter().zip(ranges.clone()));
    assert_eq!((gathered.id.clone(), gathered.x.clone(), gathered.v.clone()), (p.id.clone(), p.x.clone(), p.v.clone()));
    c.compute(&gathered, &f).unwrap();
    for (seg, rows) in segs.iter_mut().zip(ranges) {
        c.write_dem_rows(seg, rows.clone());
        let back = &seg.f64s(ArrayId::Force).unwrap()[..3 * rows.len()];
        assert_eq!(back, c.particle_forces()[rows].as_flattened());
    }
}

#[test]
fn measuring_force_magnitudes_changes_no_force_and_sums_each_forces_size() {
    // the same two steps with and without the force_magnitudes monitor
    let forces = ["\"DiFeliceDrag\"", "\"Archimedes\"", "\"MeiLift\"", "\"virtualMassForce\""];
    let run = |measure: bool| {
        let mut s = spec_with("implicit", "B", &forces);
        if measure {
            s.output.monitors.push(crate::case::Monitor::ForceMagnitudes);
        }
        let mut c = Coupling::new(&s, mesh(), [0.0, 0.0, -9.81]).unwrap();
        c.set_coupling_dt(1e-3);
        let (mut p, f) = scene(&c);
        p.mass = p.radius.iter().map(|r| 2500.0 * sphere_volume(*r)).collect();
        c.compute(&p, &f).unwrap();
        for v in p.v.iter_mut() {
            v[0] += 0.05;
        }
        c.compute(&p, &f).unwrap();
        (c, p)
    };
    let (plain, _) = run(false);
    let (measured, p) = run(true);
    assert!(plain.force_magnitudes(&p).is_none());
    assert_eq!(plain.particle_forces(), measured.particle_forces());
    assert_eq!(plain.reacting, measured.reacting);
    let m = measured.force_magnitudes(&p).unwrap();
    assert_eq!(measured.other_force_words(), ["Archimedes", "MeiLift", "virtualMassForce"]);
    // Archimedes: rho_f Vp |g| on each sphere in the mesh; weight: m |g| on every sphere
    let inside: f64 = p.radius.iter().zip(&measured.cell).filter(|(_, c)| c.is_some()).map(|(r, _)| 10.0 * sphere_volume(*r) * 9.81).sum();
    assert!((m.others[0] / inside - 1.0).abs() < 1e-12, "{} vs {inside}", m.others[0]);
    let weight: f64 = p.mass.iter().sum::<f64>() * 9.81;
    assert!((m.weight / weight - 1.0).abs() < 1e-12);
    let drag: f64 = measured.drag_out.force.iter().map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()).sum();
    assert!(m.drag == drag && drag > 0.0 && m.others[1] > 0.0 && m.others[2] > 0.0, "{m:?}");
}
