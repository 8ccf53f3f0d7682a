// SPDX-License-Identifier: GPL-3.0-or-later
//! The fluid solver's own impulse response near the particle: the velocity that a unit velocity
//! increment of one cell's fluid leaves in the cells around it after m time steps, for the
//! discretization tandemPisoFoam uses on a uniform mesh of cells dx x dy x dz:
//!
//! - each step, viscous diffusion with implicit Euler and the compact (7-point) Laplacian,
//!   symbol L(k) = sum_i 4 sin^2(k_i dx_i / 2) / dx_i^2: u* = u / (1 + nu dt L);
//! - then the pressure projection of a collocated PISO with Rhie-Chow face fluxes: the pressure
//!   equation has the compact Laplacian, the velocity correction the central cell gradient
//!   d_i = sin(k_i dx_i) / dx_i, so u = u* - d (d . u*) / L. Since |d|^2 < L at short wavelengths
//!   the projection is incomplete there: a single cell keeps more of its impulse than the 2/3 of
//!   the continuous projection (which is why the continuous kernel under-predicts what the solver
//!   does in the particle's own cell by about a factor 1.5).
//!
//! Computed once in Fourier space on a periodic lattice of N^3 cells (the mean mode removed: a
//! closed box carries no net flow), transformed back with rustfft and kept for offsets within
//! `radius` cells and `ages` steps. Hand-written around the FFT because no crate models a
//! particular finite-volume scheme.

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Lattice size: periodic images 32 cells away leave the near field unchanged to < 0.1 %.
const N: usize = 32;

pub struct LatticeKernel {
    radius: i32,
    ages: usize,
    /// [age - 1][impulse direction b][offset][component a], dimensionless.
    data: Vec<f32>,
}

fn wavenumber(i: usize) -> f64 {
    let k = if i < N / 2 { i as f64 } else { i as f64 - N as f64 };
    2.0 * std::f64::consts::PI * k / N as f64
}

/// In-place 3-D inverse FFT of an N^3 array (index (i * N + j) * N + k), normalized.
/// The FFT of every strided line of the cube: `at(u, v, w)` is the flat index of point w of line
/// (u, v).
fn along(a: &mut [Complex<f64>], fft: &dyn Fft<f64>, line: &mut [Complex<f64>], at: impl Fn(usize, usize, usize) -> usize) {
    for u in 0..N {
        for v in 0..N {
            for (w, x) in line.iter_mut().enumerate() {
                *x = a[at(u, v, w)];
            }
            fft.process(line);
            for (w, x) in line.iter().enumerate() {
                a[at(u, v, w)] = *x;
            }
        }
    }
}

fn inverse_3d(a: &mut [Complex<f64>], planner: &mut FftPlanner<f64>) {
    let fft = planner.plan_fft_inverse(N);
    let mut line = vec![Complex::new(0.0, 0.0); N];
    // along k (contiguous)
    for chunk in a.chunks_exact_mut(N) {
        fft.process(chunk);
    }
    along(a, fft.as_ref(), &mut line, |i, k, j| (i * N + j) * N + k);
    along(a, fft.as_ref(), &mut line, |j, k, i| (i * N + j) * N + k);
    let scale = 1.0 / (N * N * N) as f64;
    a.iter_mut().for_each(|c| *c *= scale);
}

impl LatticeKernel {
    /// The kernel of cells `dims` (m), viscosity `nu` (m^2/s) and time step `dt` (s).
    pub fn new(dims: [f64; 3], nu: f64, dt: f64, radius: i32, ages: usize) -> LatticeKernel {
        Self::build(dims, nu, dt, radius, ages, None)
    }

    /// As [`new`](Self::new), but only the response along `axis` to an impulse along `axis`
    /// (the other entries are 0): all that a sphere moving along one axis needs, at a ninth of
    /// the transforms (~0.35 s of every `tandem run`'s start went to the scene's full kernel).
    /// Its entries are bit for bit the full kernel's.
    pub fn along(axis: usize, dims: [f64; 3], nu: f64, dt: f64, radius: i32, ages: usize) -> LatticeKernel {
        Self::build(dims, nu, dt, radius, ages, Some(axis.min(2)))
    }

    fn build(dims: [f64; 3], nu: f64, dt: f64, radius: i32, ages: usize, only: Option<usize>) -> LatticeKernel {
        let axes = only.map_or(0..3, |x| x..x + 1);
        let n3 = N * N * N;
        let side = (2 * radius + 1) as usize;
        let n_off = side * side * side;
        let mut data = vec![0.0f32; ages * 3 * n_off * 3];
        // symbols per wavenumber
        let mut lap = vec![0.0; n3];
        let mut grad = vec![[0.0; 3]; n3];
        for i in 0..N {
            for j in 0..N {
                for k in 0..N {
                    let th = [wavenumber(i), wavenumber(j), wavenumber(k)];
                    let idx = (i * N + j) * N + k;
                    lap[idx] = (0..3).map(|a| 4.0 * (0.5 * th[a]).sin().powi(2) / (dims[a] * dims[a])).sum();
                    grad[idx] = [0, 1, 2].map(|a| th[a].sin() / dims[a]);
                }
            }
        }
        let mut planner = FftPlanner::new();
        let mut field = vec![Complex::new(0.0, 0.0); n3];
        for b in axes.clone() {
            // spectrum of a unit increment of one cell's velocity component b, mean mode removed
            let mut spec = vec![[Complex::new(0.0, 0.0); 3]; n3];
            for (idx, s) in spec.iter_mut().enumerate() {
                if idx != 0 {
                    s[b] = Complex::new(1.0, 0.0);
                }
            }
            for m in 0..ages {
                for idx in 1..n3 {
                    let s = &mut spec[idx];
                    let f = 1.0 / (1.0 + nu * dt * lap[idx]);
                    for c in s.iter_mut() {
                        *c *= f;
                    }
                    let d = grad[idx];
                    let div = s[0] * d[0] + s[1] * d[1] + s[2] * d[2];
                    let phi = div / lap[idx];
                    for a in 0..3 {
                        s[a] -= phi * d[a];
                    }
                }
                for a in axes.clone() {
                    for (f, s) in field.iter_mut().zip(&spec) {
                        *f = s[a];
                    }
                    inverse_3d(&mut field, &mut planner);
                    for (o, (ox, oy, oz)) in offsets(radius).enumerate() {
                        let wrap = |x: i32| x.rem_euclid(N as i32) as usize;
                        let v = field[(wrap(ox) * N + wrap(oy)) * N + wrap(oz)].re;
                        data[((m * 3 + b) * n_off + o) * 3 + a] = v as f32;
                    }
                }
            }
        }
        LatticeKernel { radius, ages, data }
    }

    /// [`LatticeKernel::response`] at a fractional offset (in cells), trilinear between the eight
    /// lattice offsets around it; `None` when any of them is out of reach.
    pub fn response_at(&self, age: usize, o: [f64; 3]) -> Option<[[f64; 3]; 3]> {
        let base = o.map(|x| x.floor());
        let f = [o[0] - base[0], o[1] - base[1], o[2] - base[2]];
        let mut t = [[0.0; 3]; 3];
        for corner in 0..8 {
            let bit = |a: usize| (corner >> a) & 1;
            let w: f64 = (0..3).map(|a| if bit(a) == 1 { f[a] } else { 1.0 - f[a] }).product();
            if w == 0.0 {
                continue;
            }
            let oi = [0, 1, 2].map(|a| base[a] as i32 + bit(a) as i32);
            let r = self.response(age, oi)?;
            for a in 0..3 {
                for b in 0..3 {
                    t[a][b] += w * r[a][b];
                }
            }
        }
        Some(t)
    }

    /// t[a][b]: component a of the velocity at cell offset `o` after `age` steps (1 = the step
    /// the impulse was given in) per unit velocity increment along b of the source cell; `None`
    /// outside the kernel's reach.
    pub fn response(&self, age: usize, o: [i32; 3]) -> Option<[[f64; 3]; 3]> {
        let r = self.radius;
        if age == 0 || age > self.ages || o.iter().any(|x| x.abs() > r) {
            return None;
        }
        let side = (2 * r + 1) as usize;
        let n_off = side * side * side;
        let oi = (((o[0] + r) as usize * side) + (o[1] + r) as usize) * side + (o[2] + r) as usize;
        let mut t = [[0.0; 3]; 3];
        for b in 0..3 {
            for a in 0..3 {
                t[a][b] = self.data[(((age - 1) * 3 + b) * n_off + oi) * 3 + a] as f64;
            }
        }
        Some(t)
    }
}

/// Offsets of the kernel's cube in storage order.
fn offsets(r: i32) -> impl Iterator<Item = (i32, i32, i32)> {
    (-r..=r).flat_map(move |x| (-r..=r).flat_map(move |y| (-r..=r).map(move |z| (x, y, z))))
}
