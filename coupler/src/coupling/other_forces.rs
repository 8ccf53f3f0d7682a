// SPDX-License-Identifier: GPL-3.0-or-later
//! Stage "forces": the listed non-drag forces (buoyancy, grad p, viscous stress, virtual mass,
//! lift, viscous torque), in case-file order.

use super::fluid_at::AtSpheres;
use super::CouplingError;
use crate::forces::{FluidAtSpheres, ForceContext, Needs, ParticleForce};

pub(super) struct OtherForces {
    pub list: Vec<Box<dyn ParticleForce>>,
    /// Union of what the listed forces read.
    pub needs: Needs,
    scratch: Vec<[f64; 3]>,
    /// Per listed force, the sum over spheres of |F| at the last apply (N); None unless a
    /// monitor asks for it (the probe): measuring costs one scratch pass per force.
    magnitudes: Option<Vec<f64>>,
}

/// Where the forces go: all of them onto `force`; those whose reaction reaches the fluid
/// explicitly also onto `reacting`; torques onto `torque` (empty without a torque model).
pub(super) struct ForceSinks<'a> {
    pub force: &'a mut [[f64; 3]],
    pub reacting: &'a mut [[f64; 3]],
    pub torque: &'a mut [[f64; 3]],
}

impl OtherForces {
    pub fn new(list: Vec<Box<dyn ParticleForce>>) -> OtherForces {
        let needs = list.iter().fold(Needs::default(), |n, f| n.union(f.needs()));
        OtherForces { list, needs, scratch: vec![], magnitudes: None }
    }

    /// Measure each force's sum of |F| over the spheres every step (off by default).
    pub fn measure(&mut self) {
        self.magnitudes = Some(vec![0.0; self.list.len()]);
    }

    /// Sum over spheres of |F| of each listed force at the last apply, in list order (None
    /// unless measuring).
    pub fn magnitudes(&self) -> Option<&[f64]> {
        self.magnitudes.as_deref()
    }

    /// Lift, virtual mass: their reaction goes to the fluid explicitly.
    pub fn has_reacting(&self) -> bool {
        self.list.iter().any(|f| f.reacts_on_fluid())
    }

    pub fn has_torque(&self) -> bool {
        self.list.iter().any(|f| f.has_torque())
    }

    /// Applies every listed force. `omega` is the DEM's angular velocity rows (checked here
    /// when a force needs them).
    pub fn apply(&mut self, base: ForceContext<'_>, at: &AtSpheres, omega: &[[f64; 3]], out: ForceSinks<'_>) -> Result<(), CouplingError> {
        if self.list.is_empty() {
            return Ok(());
        }
        let (needs, n) = (self.needs, base.spheres.len());
        let omega_p = if needs.omega_p {
            if omega.len() != n {
                return Err(CouplingError::Model(format!(
                    "a torque model needs the particles' angular velocity, but the DEM published {} rows of Omega for {n} spheres",
                    omega.len()
                )));
            }
            Some(omega)
        } else {
            None
        };
        let ctx = ForceContext {
            fluid: FluidAtSpheres {
                u: needs.u.then_some(&at.u[..]),
                nu: needs.nu.then_some(&at.nu[..]),
                grad_p: needs.grad_p.then_some(&at.grad_p[..]),
                div_tau: needs.div_tau.then_some(&at.div_tau[..]),
                vorticity: needs.vorticity.then_some(&at.vorticity[..]),
                omega_p,
                slip_old: needs.slip_old.then_some(&at.slip_old[..]),
            },
            ..base
        };
        for (i, force) in self.list.iter().enumerate() {
            if let Some(m) = self.magnitudes.as_mut() {
                // Measuring: each force apart in the scratch, then onto the sinks as below.
                self.scratch.clear();
                self.scratch.resize(n, [0.0; 3]);
                force.add_to(&ctx, &mut self.scratch)?;
                m[i] = self.scratch.iter().map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()).sum();
                let add = |to: &mut [[f64; 3]], from: &[[f64; 3]]| {
                    for (t, s) in to.iter_mut().zip(from) {
                        *t = [t[0] + s[0], t[1] + s[1], t[2] + s[2]];
                    }
                };
                add(out.force, &self.scratch);
                if force.reacts_on_fluid() {
                    add(out.reacting, &self.scratch);
                }
            } else if force.reacts_on_fluid() {
                // On the particles, and -F on the fluid explicitly.
                self.scratch.clear();
                self.scratch.resize(n, [0.0; 3]);
                force.add_to(&ctx, &mut self.scratch)?;
                for ((t, r), s) in out.force.iter_mut().zip(out.reacting.iter_mut()).zip(&self.scratch) {
                    for k in 0..3 {
                        t[k] += s[k];
                        r[k] += s[k];
                    }
                }
            } else {
                // Buoyancy, grad p, viscous stress: particles only; the fluid carries their
                // reaction through its own pressure and stress terms (CFDEM's treatDEM).
                force.add_to(&ctx, out.force)?;
            }
            if force.has_torque() {
                force.add_torque_to(&ctx, out.torque)?;
            }
        }
        Ok(())
    }
}
