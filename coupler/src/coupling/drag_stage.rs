// SPDX-License-Identifier: GPL-3.0-or-later
//! Stage "drag": each sphere's drag force and coefficient K from the fluid at the particles.
//!
//! Implementations: [`SphereDrag`] (one sphere law per sphere) and, for clumps, the clump stage.
//! Both fill the same [`DragOutput`], so the exchange after them does not care which ran.

use super::fluid_at::FluidAt;
use crate::drag::{DragInput, DragLaw};
use crate::voidfraction::Spheres;
use rayon::prelude::*;

pub(super) use crate::voidfraction::PAR_MIN_SPHERES;

/// What the drag stage reads, per sphere (all slices of the step's sphere count).
pub(super) struct DragInputs<'a> {
    pub spheres: Spheres<'a>,
    pub cells: &'a [Option<usize>],
    pub sphere_eps: &'a [f64],
    pub fluid: &'a FluidAt,
    pub rho: f64,
    /// The clump bookkeeping of this step (a case with clumps).
    pub clumps: Option<&'a crate::clumps::bookkeeping::Book>,
}

/// Per-sphere results, sized and zeroed by the caller each step.
#[derive(Debug, Default)]
pub(super) struct DragOutput {
    /// Drag coefficient, N s/m: what the fluid's implicit term and a DEM-side integrator use.
    pub k: Vec<f64>,
    /// Drag force on the sphere, N.
    pub force: Vec<[f64; 3]>,
    /// The part of `force` the implicit term K (u_cells - v) does not carry, N: it reaches the
    /// fluid explicitly (zero unless [`DragStage::has_remainder`]).
    pub remainder: Vec<[f64; 3]>,
    /// Torque on the sphere from the drag stage itself, N m (empty unless
    /// [`DragStage::has_torque`]).
    pub torque: Vec<[f64; 3]>,
}

impl DragOutput {
    pub fn reset(&mut self, n: usize, torque: bool) {
        for v in [&mut self.force, &mut self.remainder] {
            v.clear();
            v.resize(n, [0.0; 3]);
        }
        self.k.clear();
        self.k.resize(n, 0.0);
        self.torque.clear();
        if torque {
            self.torque.resize(n, [0.0; 3]);
        }
    }
}

pub(super) trait DragStage: Send {
    fn compute(&mut self, inp: &DragInputs<'_>, out: &mut DragOutput) -> Result<(), super::CouplingError>;
    /// Whether a sphere's drag can differ from K (u_cells - v) (then the fluid needs the
    /// explicit-source array to stay momentum-conserving).
    fn has_remainder(&self) -> bool;
    /// Whether the stage puts torques on the spheres.
    fn has_torque(&self) -> bool;
}

/// One sphere law applied to every sphere at its own void fraction.
pub(super) struct SphereDrag {
    pub law: Box<dyn DragLaw>,
    /// The fluid velocity is reconstructed (linear), not the implicit term's weighted value.
    pub reconstructs: bool,
}

impl DragStage for SphereDrag {
    fn compute(&mut self, inp: &DragInputs<'_>, out: &mut DragOutput) -> Result<(), super::CouplingError> {
        let (s, fl) = (&inp.spheres, inp.fluid);
        let (law, reconstructs) = (&*self.law, self.reconstructs);
        // Spheres are independent: rayon across them gives the same bits as a serial loop.
        (&mut out.k[..], &mut out.force[..], &mut out.remainder[..]).into_par_iter().enumerate().with_min_len(PAR_MIN_SPHERES).for_each(|(i, (k_out, f_out, rem_out))| {
            if inp.cells[i].is_none() {
                return;
            }
            let (uf, v) = (fl.uf[i], s.v[i]);
            let ur = [uf[0] - v[0], uf[1] - v[1], uf[2] - v[2]];
            let k = law.coefficient(&DragInput { d: 2.0 * s.r[i], eps: inp.sphere_eps[i], ur, rho_f: inp.rho, nu: fl.nu[i] });
            *k_out = k;
            *f_out = ur.map(|u| k * u);
            if reconstructs {
                let uc = fl.u_cells[i];
                *rem_out = [k * (uf[0] - uc[0]), k * (uf[1] - uc[1]), k * (uf[2] - uc[2])];
            }
        });
        Ok(())
    }

    fn has_remainder(&self) -> bool {
        self.reconstructs
    }

    fn has_torque(&self) -> bool {
        false
    }
}
