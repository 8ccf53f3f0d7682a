// SPDX-License-Identifier: GPL-3.0-or-later
use super::*;
use crate::mesh::{CellLocator, PolyMesh, Vec3};
use crate::voidfraction::{
    sphere_volume, Centre, SphereCellMap, VoidFractionFields, VoidFractionModel,
};

#[test]
fn buoyancy_is_archimedes_upward_and_skips_lost_spheres() {
    let x = [[0.0; 3]; 2];
    let r = [1e-3, 2e-3];
    let ctx = ForceContext::new(
        Spheres {
            x: &x,
            v: &x,
            r: &r,
            volume_scale: None,
            id: None,
        },
        &[Some(0), None],
        &[1000.0, 1000.0],
        &[1.0, 1.0],
        [0.0, 0.0, -9.81],
    );
    let b = by_name("buoyancy").unwrap();
    let mut f = [[1.0, 0.0, 0.0]; 2];
    b.add_to(&ctx, &mut f).unwrap();
    let expect = 1000.0 * sphere_volume(1e-3) * 9.81;
    assert_eq!(f[0][0], 1.0);
    assert!((f[0][2] - expect).abs() < 1e-15 * expect);
    assert_eq!(f[1], [1.0, 0.0, 0.0]);
    assert!(!b.reacts_on_fluid());
    assert!(by_name("lift")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
        .contains("buoyancy"));
    let mut short = [[0.0; 3]; 1];
    assert!(b.add_to(&ctx, &mut short).is_err());
}

#[test]
fn exchange_conserves_momentum() {
    let mesh =
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(2.0, 1.0, 1.0), [2, 1, 1]).unwrap();
    let loc = CellLocator::new(&mesh);
    let x = [
        [0.5, 0.5, 0.5],
        [0.6, 0.4, 0.5],
        [1.5, 0.5, 0.5],
        [3.0, 0.5, 0.5],
    ];
    let v = [
        [1.0, 0.0, 0.0],
        [0.0, 2.0, 0.0],
        [0.0, 0.0, -1.0],
        [5.0, 5.0, 5.0],
    ];
    let r = [0.01; 4];
    let mut cells = vec![None; 4];
    assert_eq!(loc.locate_many(&x, &mut cells), 1);
    let sph = Spheres {
        x: &x,
        v: &v,
        r: &r,
        volume_scale: None,
        id: None,
    };
    let mut map = SphereCellMap::default();
    Centre::new(0.3)
        .unwrap()
        .compute(
            &mesh,
            &loc,
            &sph,
            &cells,
            &mut map,
            &mut VoidFractionFields::default(),
        )
        .unwrap();
    let k = [2.0, 3.0, 4.0, 100.0];
    let fe = [[0.0, 0.0, 1.0]; 4];
    let mut ex = Exchange::default();
    form_exchange(&mesh, &map, &k, &v, &fe, &mut ex).unwrap();
    // Cell 0 holds spheres 0 and 1; the lost sphere 3 contributes nothing.
    assert_eq!(ex.ksl, vec![5.0, 4.0]);
    assert_eq!(ex.us[0], [2.0 / 5.0, 6.0 / 5.0, 0.0]);
    assert_eq!(ex.us[1], [0.0, 0.0, -1.0]);
    assert_eq!(ex.f_explicit[0], [0.0, 0.0, -2.0]);
    // For any fluid velocity U: -Ksl (U - Us) V = -sum K_i (U - v_i).
    let u = [0.3, -0.2, 0.7];
    for d in 0..3 {
        let fluid = -ex.ksl[0] * (u[d] - ex.us[0][d]) * mesh.cell_volumes()[0];
        let particles: f64 = (0..2).map(|i| k[i] * (u[d] - v[i][d])).sum();
        assert!((fluid + particles).abs() < 1e-14);
    }
    assert!(form_exchange(&mesh, &map, &k[..3], &v, &[], &mut ex).is_err());
}

/// One context over `n` spheres at rest in cell 0, radius `r`, fluid density `rho`, eps 0.5.
struct Scene {
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    r: Vec<f64>,
    cells: Vec<Option<usize>>,
    rho: Vec<f64>,
    eps: Vec<f64>,
}

impl Scene {
    fn new(r: &[f64], v: &[[f64; 3]], rho: f64) -> Scene {
        let n = r.len();
        let mut cells = vec![Some(0); n];
        cells[n - 1] = None; // the last sphere is outside the mesh
        Scene { x: vec![[0.0; 3]; n], v: v.to_vec(), r: r.to_vec(), cells, rho: vec![rho; n], eps: vec![0.5; n] }
    }
    fn ctx(&self) -> ForceContext<'_> {
        ForceContext::new(Spheres { x: &self.x, v: &self.v, r: &self.r, volume_scale: None, id: None }, &self.cells, &self.rho, &self.eps, [0.0, 0.0, -9.81])
    }
}

fn rel_close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol * b.abs().max(1e-300), "{a} vs {b} (rel {})", (a - b).abs() / b.abs());
}

#[test]
fn grad_p_force_is_minus_volume_times_gradient() {
    let sc = Scene::new(&[1e-3, 2e-3, 1e-3], &[[0.0; 3]; 3], 1000.0);
    let gp = [[120.0, -30.0, 9810.0]; 3];
    let mut ctx = sc.ctx();
    let f0 = GradPForce;
    let mut f = vec![[0.0; 3]; 3];
    assert!(matches!(f0.add_to(&ctx, &mut f), Err(ForceError::Missing { .. })));
    ctx.fluid.grad_p = Some(&gp);
    f0.add_to(&ctx, &mut f).unwrap();
    for i in 0..2 {
        let vp = 4.0 / 3.0 * std::f64::consts::PI * sc.r[i].powi(3);
        for k in 0..3 {
            rel_close(f[i][k], -vp * gp[i][k], 1e-14);
        }
    }
    assert_eq!(f[2], [0.0; 3]);
    assert!(!f0.reacts_on_fluid() && f0.needs().grad_p && !f0.has_torque());
    // A hydrostatic gradient rho g gives the Archimedes force.
    let hydro = [[0.0, 0.0, -1000.0 * 9.81]; 3];
    ctx.fluid.grad_p = Some(&hydro);
    let (mut a, mut b) = (vec![[0.0; 3]; 3], vec![[0.0; 3]; 3]);
    f0.add_to(&ctx, &mut a).unwrap();
    Buoyancy.add_to(&ctx, &mut b).unwrap();
    rel_close(a[0][2], b[0][2], 1e-14);
}

#[test]
fn visc_force_is_plus_volume_times_stress_divergence() {
    let sc = Scene::new(&[1e-3, 2e-3], &[[0.0; 3]; 2], 1000.0);
    let dt = [[3.0, -4.0, 5.0]; 2];
    let mut ctx = sc.ctx();
    ctx.fluid.div_tau = Some(&dt);
    let mut f = vec![[1.0, 0.0, 0.0]; 2];
    ViscForce.add_to(&ctx, &mut f).unwrap();
    let vp = sphere_volume(1e-3);
    rel_close(f[0][0], 1.0 + vp * 3.0, 1e-14);
    rel_close(f[0][1], -vp * 4.0, 1e-14);
    rel_close(f[0][2], vp * 5.0, 1e-14);
    assert_eq!(f[1], [1.0, 0.0, 0.0]);
    // Poiseuille-like check of the sign: fully developed channel flow has div tau = grad p, so
    // grad p and viscous forces cancel on a neutrally placed particle.
    let gp = dt;
    ctx.fluid.grad_p = Some(&gp);
    let mut g = vec![[0.0; 3]; 2];
    GradPForce.add_to(&ctx, &mut g).unwrap();
    ViscForce.add_to(&ctx, &mut g).unwrap();
    assert!(g[0].iter().all(|x| x.abs() < 1e-20));
}

#[test]
fn virtual_mass_is_cvm_rho_vp_times_slip_rate() {
    let v = [[0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0; 3], [0.0; 3]];
    let sc = Scene::new(&[1e-3, 1e-3, 1e-3, 1e-3], &v, 1000.0);
    let u = [[0.5, 0.2, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let old = [Some([0.3, 0.2, 0.1]), Some([0.0; 3]), None, Some([0.0; 3])];
    let mut ctx = sc.ctx();
    ctx.fluid.u = Some(&u);
    ctx.fluid.slip_old = Some(&old);
    let vm = VirtualMass { cvm: 0.5 };
    let mut f = vec![[0.0; 3]; 4];
    // dt not set: refused (there are old slips to differentiate).
    assert!(matches!(vm.add_to(&ctx, &mut f), Err(ForceError::Invalid { .. })));
    ctx.dt = 1e-3;
    vm.add_to(&ctx, &mut f).unwrap();
    let m = 0.5 * 1000.0 * sphere_volume(1e-3);
    // sphere 0: slip now (0.4, 0.2, 0), before (0.3, 0.2, 0.1)
    rel_close(f[0][0], m * 0.1 / 1e-3, 1e-12);
    assert!(f[0][1].abs() < 1e-15 * m / 1e-3);
    rel_close(f[0][2], -m * 0.1 / 1e-3, 1e-12);
    rel_close(f[1][0], m * 1.0 / 1e-3, 1e-14);
    assert_eq!(f[2], [0.0; 3], "no old slip: no force (CFDEM)");
    assert_eq!(f[3], [0.0; 3], "outside the mesh");
    assert!(vm.reacts_on_fluid() && vm.needs().slip_old);
    // Cvm scales linearly.
    let mut g = vec![[0.0; 3]; 4];
    VirtualMass { cvm: 1.0 }.add_to(&ctx, &mut g).unwrap();
    rel_close(g[1][0], 2.0 * f[1][0], 1e-14);
}

/// McLaughlin's J / 2.255 as published (Mei 1992 fit as in Loth & Dorgan 2009 eq. 32, with
/// the exact 2/3, and McLaughlin's asymptotes with the exact 32 pi^2 / 2.255), written in terms
/// of eps = sqrt(nu |w|) / |Ur| rather than the code's alpha* and Re_p.
fn j_star_published(eps: f64) -> f64 {
    if eps < 0.1 {
        -32.0 * std::f64::consts::PI.powi(2) / 2.255 * eps.powi(5) * (1.0 / (eps * eps)).ln()
    } else if eps > 20.0 {
        1.0 - 0.6463 / 2.255 / (eps * eps)
    } else {
        0.6765 / 2.255 * (1.0 + (2.5 * (eps.log10() + 0.191)).tanh()) * (2.0 / 3.0 + (6.0 * (eps - 0.32)).tanh())
    }
}

#[test]
fn mei_lift_matches_saffman_times_mclaughlin_correction() {
    let (d, nu, rho) = (1e-3, 1e-6, 1000.0);
    // (Re_p, eps) pairs covering the three branches of J*.
    for (re, eps) in [(1.0, 0.05), (1.0, 0.5), (10.0, 1.0), (50.0, 0.3), (5.0, 3.0), (2.0, 30.0), (100.0, 0.8)] {
        let ur = re * nu / d;
        let w = eps * eps * ur * ur / nu;
        // Shear flow u = (w y, 0, 0): curl u = (0, 0, -w); a sphere at rest lags by Ur = (ur, 0, 0).
        let sc = Scene::new(&[d / 2.0, d / 2.0], &[[0.0; 3]; 2], rho);
        let u = [[ur, 0.0, 0.0]; 2];
        let vort = [[0.0, 0.0, -w]; 2];
        let nus = [nu; 2];
        let mut ctx = sc.ctx();
        ctx.fluid.u = Some(&u);
        ctx.fluid.nu = Some(&nus);
        ctx.fluid.vorticity = Some(&vort);
        let mut f = vec![[0.0; 3]; 2];
        MeiLift { second_order_terms: false, divide_by_eps: false }.add_to(&ctx, &mut f).unwrap();
        // Saffman (1965): F = 1.615 rho sqrt(nu |w|) |Ur| d^2, times J*; towards the faster fluid (+y)
        // for a lagging sphere.
        let saffman = 1.615 * rho * (nu * w).sqrt() * ur * d * d;
        let expect = saffman * j_star_published(eps);
        rel_close(f[0][1], expect, 2e-3);
        assert!(f[0][0].abs() < 1e-12 * expect.abs() && f[0][2].abs() < 1e-12 * expect.abs());
        assert_eq!(f[1], [0.0; 3]);
        // Model B divides by eps (0.5 here).
        let mut g = vec![[0.0; 3]; 2];
        MeiLift { second_order_terms: false, divide_by_eps: true }.add_to(&ctx, &mut g).unwrap();
        rel_close(g[0][1], 2.0 * f[0][1], 1e-14);
        // Second-order terms (Loth & Dorgan 2009 eqs. 34, 38, 39) add Omega_eq Cl*.
        let alpha = 0.5 * w * d / ur;
        let re_w = w * d * d / nu;
        let cl_star = 1.0 - (0.675 + 0.15 * (1.0 + (0.28 * (alpha - 2.0)).tanh())) * (0.18 * re.sqrt()).tanh();
        let omega_eq = alpha * (1.0 - 0.0075 * re_w) * (1.0 - 0.062 * re.sqrt() - 0.001 * re);
        let cl1 = mei_lift_coefficient(ur, w, d, nu, false);
        let cl2 = mei_lift_coefficient(ur, w, d, nu, true);
        rel_close(cl2 - cl1, omega_eq * cl_star, 1e-12);
    }
    // No slip or no vorticity: no lift (and no NaN).
    let sc = Scene::new(&[5e-4, 5e-4], &[[1.0, 0.0, 0.0]; 2], rho);
    let u = [[1.0, 0.0, 0.0]; 2];
    let vort = [[0.0, 0.0, -3.0]; 2];
    let nus = [nu; 2];
    let mut ctx = sc.ctx();
    ctx.fluid.u = Some(&u);
    ctx.fluid.nu = Some(&nus);
    ctx.fluid.vorticity = Some(&vort);
    let mut f = vec![[0.0; 3]; 2];
    MeiLift::default().add_to(&ctx, &mut f).unwrap();
    assert_eq!(f[0], [0.0; 3]);
}

#[test]
fn viscous_torque_is_rotational_stokes() {
    let sc = Scene::new(&[1e-3, 1e-3, 1e-3], &[[0.0; 3]; 3], 1000.0);
    let nu = [1e-6; 3];
    let vort = [[0.0, 0.0, 4.0], [2.0, -6.0, 1.0], [1.0; 3]];
    // Sphere 0 at rest in fluid rotating at 2 rad/s; sphere 1 co-rotating with the fluid (omega = curl/2).
    let omega = [[0.0; 3], [1.0, -3.0, 0.5], [0.0; 3]];
    let mut ctx = sc.ctx();
    ctx.fluid.nu = Some(&nu);
    ctx.fluid.vorticity = Some(&vort);
    let tq = ViscousTorque;
    let mut t = vec![[0.0; 3]; 3];
    assert!(matches!(tq.add_torque_to(&ctx, &mut t), Err(ForceError::Missing { .. })));
    ctx.fluid.omega_p = Some(&omega);
    tq.add_torque_to(&ctx, &mut t).unwrap();
    let mu = 1000.0 * 1e-6;
    // T = 8 pi mu r^3 (Omega - omega) with Omega = curl U / 2 = 2 rad/s about z.
    rel_close(t[0][2], 8.0 * std::f64::consts::PI * mu * 1e-9 * 2.0, 1e-14);
    assert_eq!(&t[0][..2], &[0.0, 0.0]);
    assert!(t[1].iter().all(|x| x.abs() < 1e-25), "co-rotating sphere feels no torque: {:?}", t[1]);
    assert_eq!(t[2], [0.0; 3]);
    assert!(tq.has_torque() && !tq.reacts_on_fluid());
    let mut f = vec![[0.0; 3]; 3];
    tq.add_to(&ctx, &mut f).unwrap();
    assert_eq!(f, vec![[0.0; 3]; 3]);
}
