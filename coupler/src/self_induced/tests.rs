// SPDX-License-Identifier: GPL-3.0-or-later
use super::*;
use std::f64::consts::PI;

#[test]
fn the_transient_stokeslet_keeps_two_thirds_locally_and_is_a_potential_dipole_far_away() {
    let s = 1e-4;
    let g0 = 1.0 / (2.0 * PI * s * s).powf(1.5);
    let t0 = transient_stokeslet([0.0; 3], s);
    assert!((t0[1][1] / (2.0 / 3.0 * g0) - 1.0).abs() < 1e-12 && t0[0][1] == 0.0);
    // far away: J / (4 pi r^3) (3 r^ r^ - I), 1 % at 8 s (the Gaussian is then e^-32)
    let r = 8.0 * s;
    let along = transient_stokeslet([0.0, r, 0.0], s);
    let across = transient_stokeslet([r, 0.0, 0.0], s);
    let dipole = 1.0 / (4.0 * PI * r * r * r);
    assert!((along[1][1] / (2.0 * dipole) - 1.0).abs() < 1e-9, "{}", along[1][1] / (2.0 * dipole));
    assert!((across[1][1] / (-dipole) - 1.0).abs() < 1e-9);
}

#[test]
fn summed_over_time_the_transient_stokeslet_is_the_steady_regularized_one() {
    // Integral over t of (2/3) g0(s(t)), s^2 = s0^2 + 2 nu t, is the steady Gaussian-regularized
    // Stokeslet at its centre: u = (2/3) F / ((2 pi)^(3/2) mu s0) (Fourier integral of
    // (I - k k / k^2) exp(-s0^2 k^2 / 2) / (mu k^2); the same gives Maxey & Patel's FCM width
    // s0 = a / sqrt(pi) for a sphere of radius a with a doubly filtered velocity).
    let (s0, nu, rho, f) = (1e-4, 1e-5, 10.0, 1.0);
    let mu = nu * rho;
    let steady = 2.0 / 3.0 * f / ((2.0 * PI).powf(1.5) * mu * s0);
    // t = s0^2 / (2 nu) * (x^2 - 1), x from 1 to 2000: a smooth integrand in log x
    let n = 200_000;
    let (lo, hi) = (0.0f64, (2000.0f64).ln());
    let mut sum = 0.0;
    for i in 0..n {
        let y = lo + (i as f64 + 0.5) * (hi - lo) / n as f64;
        let x = y.exp();
        let dt_dy = s0 * s0 / nu * x * x;
        let s = s0 * x;
        sum += transient_stokeslet([0.0; 3], s)[2][2] * f / rho * dt_dy * (hi - lo) / n as f64;
    }
    // the tail beyond x = 2000 is (2/3) / ((2 pi)^1.5 nu s0 2000): 0.05 %
    assert!((sum / steady - 1.0).abs() < 1e-3, "{sum} vs {steady}");
}

#[test]
fn the_lattice_kernel_keeps_more_than_two_thirds_in_its_cell_and_is_symmetric() {
    let dx = 2.5e-4;
    // without diffusion: the collocated projection removes less than the continuous 1/3 at the
    // cell scale
    let inviscid = LatticeKernel::new([dx; 3], 1e-15, 5e-4, 0, 1).response(1, [0, 0, 0]).unwrap()[1][1];
    assert!(inviscid > 2.0 / 3.0 && inviscid < 1.0, "{inviscid}");
    let k = LatticeKernel::new([dx; 3], 1e-5, 5e-4, 2, 4);
    let t = k.response(1, [0, 0, 0]).unwrap();
    assert!(t[1][1] < inviscid);
    // the operator is symmetric and the lattice cubic: t_ab(o) = t_ba(o), axes interchangeable
    let o = k.response(2, [1, 2, 0]).unwrap();
    assert!((o[0][1] - o[1][0]).abs() < 1e-6 * o[0][0].abs().max(1e-12));
    let swapped = k.response(2, [2, 1, 0]).unwrap();
    assert!((o[0][0] - swapped[1][1]).abs() < 1e-6);
    assert!(k.response(5, [0, 0, 0]).is_none() && k.response(1, [3, 0, 0]).is_none());
    // momentum leaves the cell: the centre value falls with age
    assert!(k.response(4, [0, 0, 0]).unwrap()[1][1] < t[1][1]);
    // a fractional offset interpolates between lattice offsets
    let half = k.response_at(1, [0.5, 0.0, 0.0]).unwrap();
    let e = k.response(1, [1, 0, 0]).unwrap();
    assert!((half[1][1] - 0.5 * (t[1][1] + e[1][1])).abs() < 1e-12);
}

#[test]
fn the_centre_value_of_the_lattice_kernel_is_the_direct_sum_of_its_symbol() {
    // u(0) after one step = mean over k != 0 of (1 - d_b^2 / L) / (1 + nu dt L), evaluated here by
    // a direct sum over the 32^3 wavenumbers, apart from the FFT path.
    let (dx, nu, dt) = (3e-4, 1e-5, 5e-4);
    let k = LatticeKernel::new([dx; 3], nu, dt, 1, 1);
    let n = 32usize;
    let th = |i: usize| 2.0 * PI * (if i < n / 2 { i as f64 } else { i as f64 - n as f64 }) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            for l in 0..n {
                if i + j + l == 0 {
                    continue;
                }
                let t = [th(i), th(j), th(l)];
                let lap: f64 = t.iter().map(|x| 4.0 * (0.5 * x).sin().powi(2) / (dx * dx)).sum();
                let d1 = t[1].sin() / dx;
                sum += (1.0 - d1 * d1 / lap) / (1.0 + nu * dt * lap);
            }
        }
    }
    let direct = sum / (n * n * n) as f64;
    let got = k.response(1, [0, 0, 0]).unwrap()[1][1];
    assert!((got / direct - 1.0).abs() < 1e-5, "{got} vs {direct}");
}

#[test]
fn a_lone_impulse_history_gives_a_disturbance_along_the_feedback() {
    // A particle that pushed the fluid down (-y) for 20 steps while sitting in one cell sees the
    // fluid moving down; twice the feedback, twice the disturbance (linear).
    let dx = 2.5e-4;
    let centre = vec![[0.0; 3], [0.0, -dx, 0.0]];
    let dims = vec![[dx; 3]; 2];
    let cells = Cells { centre: &centre, dims: &dims };
    let dep = |j: f64| Deposit { cells: vec![SourceCell { cell: 0, weight: 1.0, inv_mass: 1.0 / (10.0 * dx * dx * dx) }], impulse: [0.0, -j, 0.0] };
    let one: Vec<Deposit> = (0..20).map(|_| dep(1e-12)).collect();
    let two: Vec<Deposit> = (0..20).map(|_| dep(2e-12)).collect();
    let mut e = Estimator::default();
    let u1 = e.velocity(&[(0, 1.0)], one.iter(), cells, 1e-5, 5e-4, 10.0);
    let u2 = e.velocity(&[(0, 1.0)], two.iter(), cells, 1e-5, 5e-4, 10.0);
    assert!(u1[1] < 0.0 && u1[0].abs() < 1e-9 * u1[1].abs(), "{u1:?}");
    assert!((u2[1] / u1[1] - 2.0).abs() < 1e-12);
    // the cell below, on the axis of the feedback, moves down too, less than the source cell
    let below = e.velocity(&[(1, 1.0)], one.iter(), cells, 1e-5, 5e-4, 10.0);
    assert!(below[1] < 0.0 && below[1] > u1[1], "{below:?} {u1:?}");
}

/// The one-axis kernel (what the scene's estimate builds) is the full kernel's entry along that
/// axis bit for bit, zero elsewhere, on anisotropic cells.
#[test]
fn the_one_axis_kernel_is_the_full_kernels_entry() {
    let dims = [1e-3, 1.5e-3, 0.8e-3];
    let full = LatticeKernel::new(dims, 1e-5, 5e-4, 2, 6);
    let y = LatticeKernel::along(1, dims, 1e-5, 5e-4, 2, 6);
    for age in 1..=6 {
        for o in [[0, 0, 0], [0, 1, 0], [1, -2, 0], [2, 2, -1]] {
            let (f, p) = (full.response(age, o).unwrap(), y.response(age, o).unwrap());
            assert_eq!(f[1][1].to_bits(), p[1][1].to_bits(), "age {age} offset {o:?}");
            assert!((0..3).all(|a| (0..3).all(|b| (a, b) == (1, 1) || p[a][b] == 0.0)));
        }
    }
}
