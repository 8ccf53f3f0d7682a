// SPDX-License-Identifier: GPL-3.0-or-later
//! The coupling step with clumps, on synthetic LIGGGHTS rows: union volume in the cells, the
//! per-clump force at the centre of mass without a spurious torque, per-sphere shading, the
//! neighbour sums of the neighbour W form, and Newton's third law.

use super::*;
use crate::clumps::bookkeeping::ClumpKind;
use crate::clumps::resultant::{clump_resultant, Periodicity, SphereLoad, Wrench};
use crate::clumps::shapes::{generate, Shape};
use crate::clumps::{ClumpProperties, ClumpTemplate};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::path::Path;

fn mesh() -> PolyMesh {
    PolyMesh::structured_box(Vector3::zeros(), Vector3::new(0.04, 0.04, 0.04), [8, 8, 8]).unwrap()
}

fn spec(drag: &str, momentum: &str, vf: &str) -> CaseSpec {
    toml::from_str(&format!(
        r#"
        [case]
        name = "t"
        [fluid]
        case_dir = "."
        rho = 1000.0
        [dem]
        script = "x"
        [coupling]
        interval = 1
        end_time = 1.0
        momentum = "{momentum}"
        [void_fraction]
        model = "{vf}"
        [[forces]]
        {drag}
        [[forces]]
        model = "Archimedes"
        [clumps]
        "#
    ))
    .unwrap()
}

fn lcg(s: &mut u64) -> f64 {
    *s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

/// An overlapping 3-sphere chain (type 1) and a 12-sphere torus (type 2), radius 1 mm.
fn kinds() -> Vec<ClumpKind> {
    let chain = generate(Shape::Chain { n: 3 }, 1e-3, 0.7).unwrap();
    let torus = generate(Shape::Torus { n: 12 }, 1e-3, 1.0).unwrap();
    [chain, torus].into_iter().map(|t: ClumpTemplate| { let p = ClumpProperties::of(&t); ClumpKind::new(t, p) }).collect()
}

fn setup() -> ClumpSetup {
    ClumpSetup { kinds: kinds(), shading_resolution: 16, base_dir: ".".into() }
}

/// Rows as LIGGGHTS would publish them, with its body frame = the template frame about the
/// centroid; random positions, orientations and velocities; a quiescent-ish random fluid.
fn scene(c: &Coupling, n_clumps: usize) -> (Particles, FluidState) {
    let mut s = 17u64;
    let k = kinds();
    let mut p = Particles::default();
    let mut id = 1;
    for n in 0..n_clumps {
        let kind = n % 2;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5));
        let xcm = Vector3::new(0.006 + 0.028 * lcg(&mut s), 0.006 + 0.028 * lcg(&mut s), 0.006 + 0.028 * lcg(&mut s));
        let vcm = Vector3::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5) * 0.2;
        let omega = Vector3::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, lcg(&mut s) - 0.5) * 3.0;
        let tag = 1 + n as i32;
        let c0 = Vector3::from(k[kind].props.centroid);
        for sp in &k[kind].template.spheres {
            let arm = q * (Vector3::from(sp.x) - c0);
            let x = xcm + arm;
            let v = vcm + omega.cross(&arm);
            p.id.push(id);
            id += 1;
            p.radius.push(sp.r);
            p.x.push([x.x, x.y, x.z]);
            p.v.push([v.x, v.y, v.z]);
            p.molecule.push(tag);
        }
        let cl = &mut p.clumps;
        cl.tag.push(tag);
        cl.kind.push(kind as i32 + 1);
        cl.xcm.push([xcm.x, xcm.y, xcm.z]);
        cl.vcm.push([vcm.x, vcm.y, vcm.z]);
        cl.omega.push([omega.x, omega.y, omega.z]);
        let qq = q.quaternion();
        cl.quat.push([qq.w, qq.i, qq.j, qq.k]);
        cl.mass.push(1.0);
    }
    let nc = c.n_cells();
    let f = FluidState {
        u: (0..nc).map(|_| [0.3 * (lcg(&mut s) - 0.5), 0.3 * (lcg(&mut s) - 0.5), 0.3 * lcg(&mut s)]).collect(),
        nu: vec![1e-6; nc],
        p_kinematic: vec![0.0; nc],
        ..Default::default()
    };
    (p, f)
}

fn coupling(drag: &str, momentum: &str, vf: &str) -> Coupling {
    Coupling::with_clumps(&spec(drag, momentum, vf), mesh(), [0.0, 0.0, -9.81], setup()).unwrap()
}

fn sum(v: &[[f64; 3]]) -> Vector3<f64> {
    v.iter().fold(Vector3::zeros(), |s, f| s + Vector3::from(*f))
}

#[test]
fn the_cells_hold_the_union_volume_for_every_void_fraction_model() {
    let k = kinds();
    for vf in ["centre", "divided", "bigParticle"] {
        let mut c = coupling("model = \"HoelzerSommerfeldDrag\"", "implicit", vf);
        let (p, f) = scene(&c, 10);
        c.compute(&p, &f).unwrap();
        let union: f64 = (0..10).map(|n| k[n % 2].props.volume).sum();
        let spheres: f64 = (0..10).map(|n| k[n % 2].props.sphere_volume_sum).sum();
        let deposited: f64 = c.vf.solid_volume.iter().sum();
        assert!((deposited - union).abs() <= 1e-12 * union, "{vf}: {deposited} vs union {union} (sum of spheres {spheres})");
        assert!(spheres - union > 1e6 * 1e-12 * union, "the chains overlap: the sums must differ far beyond the tolerance");
    }
}

#[test]
fn a_per_clump_force_acts_at_the_centre_of_mass_without_a_spurious_torque() {
    let mut c = coupling("model = \"HoelzerSommerfeldDrag\"", "implicit", "divided");
    let (p, f) = scene(&c, 10);
    c.compute(&p, &f).unwrap();
    assert!(c.dem_arrays().contains(&ArrayId::Torque) && c.dem_arrays().contains(&ArrayId::ClumpOrientation));
    let book = c.book.as_ref().unwrap();
    for row in 0..book.n_clumps() {
        let members = book.members(row);
        let loads = members.iter().map(|&i| {
            let i = i as usize;
            SphereLoad { x: p.x[i], load: Wrench { force: c.drag_out.force[i], torque: c.drag_out.torque[i] } }
        });
        let w = clump_resultant(p.clumps.xcm[row], &Periodicity::NONE, loads);
        // The clump's force is K (u_clump - vcm) along the clump's slip ...
        let volume = |i: u32| crate::voidfraction::sphere_volume(p.radius[i as usize]) * book.volume_scale[i as usize];
        let vol: f64 = members.iter().map(|&i| volume(i)).sum();
        let u: Vector3<f64> = members.iter().map(|&i| Vector3::from(c.fluid_at.uf[i as usize]) * volume(i)).sum::<Vector3<f64>>() / vol;
        let ur = u - Vector3::from(p.clumps.vcm[row]);
        let f_c = Vector3::from(w.force);
        assert!(f_c.norm() > 0.0);
        assert!((f_c.normalize() - ur.normalize()).norm() < 1e-9, "force along the slip");
        // ... and LIGGGHTS' body gets no torque from it.
        let t = Vector3::from(w.torque);
        let scale = f_c.norm() * 5e-3;
        assert!(t.norm() <= 1e-12 * scale, "clump {row}: torque {t:?} for a force {f_c:?}");
    }
}

#[test]
fn newton_third_law_holds_with_clump_laws() {
    for drag in ["model = \"HoelzerSommerfeldDrag\"", "model = \"MultiSphereDrag\"\ncoefficients = \"placeholder\""] {
        for momentum in ["implicit", "explicit"] {
            let mut c = coupling(drag, momentum, "divided");
            let (p, f) = scene(&c, 10);
            c.compute(&p, &f).unwrap();
            let vols = c.mesh.cell_volumes();
            let ex = &c.exchange.fields;
            let mut on_fluid = Vector3::zeros();
            for cell in 0..c.n_cells() {
                for k in 0..3 {
                    on_fluid[k] += vols[cell] * (ex.f_explicit.get(cell).map_or(0.0, |x| x[k]) - ex.ksl.get(cell).map_or(0.0, |x| *x) * (f.u[cell][k] - ex.us.get(cell).map_or(0.0, |x| x[k])));
                }
            }
            let drag_total = sum(&c.drag_out.force);
            assert!(drag_total.norm() > 0.0);
            assert!((on_fluid + drag_total).norm() <= 1e-9 * drag_total.norm(), "{drag} {momentum}: fluid {on_fluid:?} vs drag {drag_total:?}");
        }
    }
}

#[test]
fn shaded_spheres_of_a_chain_along_the_slip_feel_less_drag() {
    // One chain at rest, aligned with a uniform flow along its axis: the upstream sphere is
    // unshaded, the others are in its shadow (placeholder W = 1 - 0.6 a_sh - 0.1 a_bs).
    let mut c = Coupling::with_clumps(&spec("model = \"MultiSphereDrag\"\ncoefficients = \"placeholder\"", "implicit", "centre"), mesh(), [0.0; 3], setup()).unwrap();
    let t = generate(Shape::Chain { n: 3 }, 1e-3, 0.7).unwrap();
    let mut p = Particles::default();
    let c0 = ClumpProperties::of(&t).centroid;
    for (j, sp) in t.spheres.iter().enumerate() {
        p.id.push(1 + j as i32);
        p.radius.push(sp.r);
        p.x.push([0.02 + sp.x[0] - c0[0], 0.02 + sp.x[1] - c0[1], 0.02 + sp.x[2] - c0[2]]);
        p.v.push([0.0; 3]);
        p.molecule.push(1);
    }
    p.clumps = ClumpState { tag: vec![1], kind: vec![1], xcm: vec![[0.02; 3]], vcm: vec![[0.0; 3]], omega: vec![[0.0; 3]], quat: vec![[1.0, 0.0, 0.0, 0.0]], mass: vec![1.0] };
    let nc = c.n_cells();
    // the chain's axis is z; the flow comes from -z
    let f = FluidState { u: vec![[0.0, 0.0, 0.05]; nc], nu: vec![1e-6; nc], p_kinematic: vec![0.0; nc], ..Default::default() };
    c.compute(&p, &f).unwrap();
    let k = &c.drag_out.k;
    let lead = (0..3).min_by(|&a, &b| p.x[a][2].total_cmp(&p.x[b][2])).unwrap();
    for i in 0..3 {
        if i != lead {
            assert!(k[i] < 0.8 * k[lead], "sphere {i} in the wake: K {} vs leading {}", k[i], k[lead]);
        }
    }
}

#[test]
fn the_neighbour_form_sees_spheres_side_by_side_in_the_template_frame() {
    // An overlapping 3-chain (spacing 0.7 d) turned by 90 degrees about y, so that its template
    // axis z lies along the world x; the flow along the world z crosses it. Every sphere is
    // unshaded (a_sh = a_bs = s = 0), so the seed's W cannot tell the middle sphere from the
    // ends; the neighbour factor can: n_perp = d/D summed = 1/0.7 + 1/1.4 at an end and 2/0.7
    // in the middle (neighbours.rs). Compared with the same coefficients without the factor,
    // each sphere's K must be L of its own n_perp at its own Re (eps and model B cancel).
    let dir = std::env::temp_dir().join(format!("tandem-neighbour-coupling-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let seed_text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/clumps/w_test.toml")).unwrap();
    let (seed, with) = (dir.join("seed.toml"), dir.join("neighbour.toml"));
    std::fs::write(&seed, &seed_text).unwrap();
    std::fs::write(&with, format!("{seed_text}\nk_n = 0.375\nkappa_n = 2.0\nre_n = 7.0\ngamma_n = 1.4\n")).unwrap();
    let (u, nu, d) = (0.005, 1e-6, 2e-3);
    let k_of = |file: &Path| {
        let law = format!("model = \"MultiSphereDrag\"\ncoefficients = \"{}\"", file.display());
        let mut c = Coupling::with_clumps(&spec(&law, "implicit", "centre"), mesh(), [0.0; 3], setup()).unwrap();
        let t = generate(Shape::Chain { n: 3 }, 1e-3, 0.7).unwrap();
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        let c0 = Vector3::from(ClumpProperties::of(&t).centroid);
        let xcm = Vector3::new(0.02, 0.02, 0.02);
        let mut p = Particles::default();
        for (j, sp) in t.spheres.iter().enumerate() {
            let x = xcm + q * (Vector3::from(sp.x) - c0);
            p.id.push(1 + j as i32);
            p.radius.push(sp.r);
            p.x.push([x.x, x.y, x.z]);
            p.v.push([0.0; 3]);
            p.molecule.push(1);
        }
        let qq = q.quaternion();
        p.clumps = ClumpState { tag: vec![1], kind: vec![1], xcm: vec![[0.02; 3]], vcm: vec![[0.0; 3]], omega: vec![[0.0; 3]], quat: vec![[qq.w, qq.i, qq.j, qq.k]], mass: vec![1.0] };
        let nc = c.n_cells();
        let f = FluidState { u: vec![[0.0, 0.0, u]; nc], nu: vec![nu; nc], p_kinematic: vec![0.0; nc], ..Default::default() };
        c.compute(&p, &f).unwrap();
        c.drag_out.k[..3].to_vec()
    };
    let (k_seed, k_with) = (k_of(&seed), k_of(&with));
    let re = d * u / nu;
    let l = |n_perp: f64| 1.0 / (1.0 + 0.375 * n_perp / (1.0 + (re / 7.0).powf(1.4)));
    let end = 1.0 / 0.7 + 1.0 / 1.4;
    for (i, n_perp) in [(0, end), (1, 2.0 / 0.7), (2, end)] {
        let ratio = k_with[i] / k_seed[i];
        assert!((ratio - l(n_perp)).abs() < 1e-12, "sphere {i}: K ratio {ratio} vs L {}", l(n_perp));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
