// SPDX-License-Identifier: GPL-3.0-or-later
//! The particle's own disturbance of the fluid (the "self-induced velocity" of unresolved
//! CFD-DEM): what a sphere's momentum exchange did to the fluid velocity the coupler samples at
//! that sphere, so that the drag law can be given the undisturbed velocity it was written for.
//!
//! Approach: Evrard, Chandran, Cortez & van Wachem (2024), "Undisturbed velocity recovery with
//! transient and weak inertia effects in volume-filtered simulations of particle-laden flows"
//! (arXiv:2405.08188, J. Comput. Phys.): the disturbance is the linear response of the fluid to
//! the particle's own momentum feedback, a sum of regularized *transient* Stokeslets, one per
//! past time step, each evaluated where the particle samples the fluid now. The regularized
//! Stokeslet idea and its finite-Reynolds form are Balachandar, Liu & Lakhote (2019),
//! "Self-induced velocity correction for improved drag estimation in Euler-Lagrange
//! point-particle simulations", J. Comput. Phys. 376, 160-185.
//!
//! Where tandem differs, and why: those papers spread the feedback with a Gaussian kernel that
//! the mesh resolves; tandem puts it into the cells of the void-fraction model (one cell for
//! "centre") and reads back cell values, so the regularization is the fluid solver's own. The
//! near field is therefore the impulse response of the discretized unsteady Stokes equations
//! tandemPisoFoam solves ([`lattice`]: implicit Euler, compact Laplacian, central-gradient
//! projection as PISO with Rhie-Chow fluxes), computed once per cell shape on a periodic
//! lattice; beyond a few cells and a few dozen steps the continuous transient Stokeslet of a
//! Gaussian with the cells' second moment takes over ([`far_field`]), where the discretization
//! no longer matters. Measured on the settling sphere through cells of 5 d, 3.33 d and 2.5 d, the
//! corrected terminal velocity is within 0.5 % of the force balance, against +3.8 % to +7.4 %
//! uncorrected (docs/results/fine-mesh.md; 2 d and 1.5 d not measured yet). Unbounded fluid at rest
//! around the particle is assumed: walls
//! closer than a few cells and the fluid's own advection of the disturbance are left out.

pub mod far_field;
pub mod lattice;

pub use far_field::transient_stokeslet;
pub use lattice::LatticeKernel;

/// A cell that took part of one step's momentum feedback.
#[derive(Debug, Clone, Copy)]
pub struct SourceCell {
    pub cell: u32,
    /// The fraction of the particle's feedback that went to this cell.
    pub weight: f64,
    /// 1 / (rho_f eps V_cell), 1/kg: the velocity a unit impulse gives the cell's fluid.
    pub inv_mass: f64,
}

/// The momentum one particle gave the fluid in one coupling step.
#[derive(Debug, Clone)]
pub struct Deposit {
    pub cells: Vec<SourceCell>,
    /// Impulse on the fluid, N s (the fluid-side force times the step).
    pub impulse: [f64; 3],
}

/// Cell geometry, per cell: centre and extent (bounding box) along x, y, z, m.
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    pub centre: &'a [[f64; 3]],
    pub dims: &'a [[f64; 3]],
}

/// How far the lattice kernel reaches, in cells and steps; beyond it the far field is used.
pub const KERNEL_RADIUS: i32 = 6;
pub const KERNEL_AGES: usize = 96;
/// Steps of feedback history that count: a sphere that moved on has left older feedback far
/// behind, and a contribution 400 steps old has diffused over sqrt(800 nu dt).
pub const HISTORY_STEPS: usize = 400;

/// The disturbance estimate: kernels per cell shape, viscosity and time step, built when first
/// needed.
#[derive(Default)]
pub struct Estimator {
    kernels: Vec<([f64; 3], f64, f64, LatticeKernel)>,
    /// Some(axis): impulses and the velocity asked for are along that axis only (the kernels
    /// are then built for it alone, see `LatticeKernel::along`).
    axis: Option<usize>,
}

impl Estimator {
    /// An estimator for impulses along `axis` whose velocity is read along `axis` only (its other
    /// components are not computed and come out 0).
    pub fn along(axis: usize) -> Estimator {
        Estimator { kernels: vec![], axis: Some(axis) }
    }

    fn kernel(&mut self, dims: [f64; 3], nu: f64, dt: f64) -> usize {
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(b.abs());
        if let Some(i) = self.kernels.iter().position(|(d, n, h, _)| (0..3).all(|k| same(d[k], dims[k])) && same(*n, nu) && same(*h, dt)) {
            return i;
        }
        let kernel = match self.axis {
            Some(a) => LatticeKernel::along(a, dims, nu, dt, KERNEL_RADIUS, KERNEL_AGES),
            None => LatticeKernel::new(dims, nu, dt, KERNEL_RADIUS, KERNEL_AGES),
        };
        self.kernels.push((dims, nu, dt, kernel));
        self.kernels.len() - 1
    }

    /// The velocity the particle's own past feedback (`history`, newest first: the first entry
    /// is one step old) gives the fluid it samples now in `now` ((cell, weight) pairs), m/s.
    /// `nu` kinematic viscosity, `dt` the coupling step, `rho` the fluid density.
    pub fn velocity<'h>(&mut self, now: &[(usize, f64)], history: impl Iterator<Item = &'h Deposit>, cells: Cells<'_>, nu: f64, dt: f64, rho: f64) -> [f64; 3] {
        let mut u = [0.0; 3];
        let Some(&(first, _)) = now.first() else { return u };
        let dims = cells.dims[first];
        let k = self.kernel(dims, nu, dt);
        let kernel = &self.kernels[k].3;
        // Second moment of a cell (deposit) plus that of the sampling cell, per axis, averaged.
        let s0 = (dims[0] * dims[0] + dims[1] * dims[1] + dims[2] * dims[2]) / 18.0;
        for (m, dep) in history.enumerate().map(|(i, d)| (i + 1, d)) {
            let s = (s0 + 2.0 * nu * m as f64 * dt).sqrt();
            for &(c, w) in now {
                let xc = cells.centre[c];
                for src in &dep.cells {
                    let xs = cells.centre[src.cell as usize];
                    let r = [xc[0] - xs[0], xc[1] - xs[1], xc[2] - xs[2]];
                    let o = [0, 1, 2].map(|a| r[a] / dims[a]);
                    let j = dep.impulse.map(|x| x * w * src.weight);
                    match kernel.response_at(m, o) {
                        Some(t) => {
                            for a in 0..3 {
                                u[a] += src.inv_mass * (t[a][0] * j[0] + t[a][1] * j[1] + t[a][2] * j[2]);
                            }
                        }
                        None => {
                            let t = transient_stokeslet(r, s);
                            for a in 0..3 {
                                u[a] += (t[a][0] * j[0] + t[a][1] * j[1] + t[a][2] * j[2]) / rho;
                            }
                        }
                    }
                }
            }
        }
        u
    }
}

#[cfg(test)]
mod tests;
