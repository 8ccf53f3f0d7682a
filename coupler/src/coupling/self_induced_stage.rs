// SPDX-License-Identifier: GPL-3.0-or-later
//! Part of the stage "fluid at the particles" (`coupling.self_induced = "transient_stokeslet"`):
//! the drag of a sphere alone in its cells sees the fluid without its own disturbance, and eps = 1
//! (no other particle's volume), as the single-particle and dilute laws assume. The disturbance
//! is estimated by [`crate::self_induced`] from the momentum the sphere really gave the fluid in
//! each past step (the implicit part K (v - U_new) with the fluid velocity the step produced, plus
//! the explicit reactions), so no assumption about the exchange scheme is made.
//!
//! Spheres that share a cell with another keep the cells' values: the dense laws are written for
//! the interstitial mean, which holds every particle's disturbance; their history is dropped. Not
//! saved in resume states: a resumed run rebuilds the history from its first step on.

use super::fluid_at::FluidAt;
use crate::case::Momentum;
use crate::mesh::PolyMesh;
use crate::self_induced::{Cells, Deposit, Estimator, SourceCell, HISTORY_STEPS};
use crate::voidfraction::{SphereCellMap, Spheres, VoidFractionFields};
use std::collections::{HashMap, HashSet, VecDeque};

/// What a sphere gave the fluid at the last compute, completed once the fluid has stepped.
struct Pending {
    id: i32,
    cells: Vec<SourceCell>,
    k: f64,
    v: [f64; 3],
    /// Force on the fluid sent explicitly, N (reactions; with momentum = "explicit" all of it).
    explicit: [f64; 3],
}

pub(super) struct SelfInducedStage {
    estimator: Estimator,
    centre: Vec<[f64; 3]>,
    dims: Vec<[f64; 3]>,
    momentum: Momentum,
    rho: f64,
    history: HashMap<i32, VecDeque<Deposit>>,
    pending: Vec<Pending>,
    /// Spheres corrected at the last compute.
    pub corrected: Vec<bool>,
}

/// Bounding box extent of every cell, m.
fn cell_dims(mesh: &PolyMesh) -> Vec<[f64; 3]> {
    let pts = mesh.points();
    (0..mesh.n_cells())
        .map(|c| {
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for &f in mesh.cell_faces(c) {
                for &p in mesh.face(f as usize) {
                    let x = pts[p as usize];
                    for k in 0..3 {
                        lo[k] = lo[k].min(x[k]);
                        hi[k] = hi[k].max(x[k]);
                    }
                }
            }
            [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]
        })
        .collect()
}

impl SelfInducedStage {
    pub fn new(mesh: &PolyMesh, momentum: Momentum, rho: f64) -> SelfInducedStage {
        SelfInducedStage {
            estimator: Estimator::default(),
            centre: mesh.cell_centres().iter().map(|c| [c[0], c[1], c[2]]).collect(),
            dims: cell_dims(mesh),
            momentum,
            rho,
            history: HashMap::new(),
            pending: vec![],
            corrected: vec![],
        }
    }

    /// Completes last compute's deposits with the fluid velocity `u` the step produced.
    fn complete(&mut self, u: &[[f64; 3]], dt: f64) {
        for p in self.pending.drain(..) {
            let mut u_new = [0.0; 3];
            for s in &p.cells {
                let uc = u.get(s.cell as usize).copied().unwrap_or([0.0; 3]);
                for k in 0..3 {
                    u_new[k] += s.weight * uc[k];
                }
            }
            let force: [f64; 3] = match self.momentum {
                Momentum::Explicit => p.explicit,
                Momentum::Implicit | Momentum::ImplicitParticle => [0, 1, 2].map(|k| p.k * (p.v[k] - u_new[k]) + p.explicit[k]),
            };
            let h = self.history.entry(p.id).or_default();
            h.push_front(Deposit { cells: p.cells, impulse: force.map(|f| f * dt) });
            h.truncate(HISTORY_STEPS);
        }
    }

    /// Whether sphere `i` is the only particle in all its cells.
    fn alone(map: &SphereCellMap, vf: &VoidFractionFields, spheres: &Spheres<'_>, i: usize) -> bool {
        let (cells, w) = map.sphere(i);
        let vp = spheres.volume(i);
        !cells.is_empty() && cells.iter().zip(w).all(|(&c, &w)| vf.solid_volume[c as usize] <= w * vp * (1.0 + 1e-9))
    }

    /// Corrects `fluid.uf` and `drag_eps` of the spheres alone in their cells.
    #[allow(clippy::too_many_arguments)]
    pub fn correct(&mut self, ids: &[i32], spheres: &Spheres<'_>, map: &SphereCellMap, vf: &VoidFractionFields, u: &[[f64; 3]], dt: f64, fluid: &mut FluidAt, drag_eps: &mut Vec<f64>) {
        self.complete(u, dt);
        let n = spheres.len();
        drag_eps.clear();
        drag_eps.extend_from_slice(&vf.sphere_eps);
        self.corrected.clear();
        self.corrected.resize(n, false);
        let cells = Cells { centre: &self.centre, dims: &self.dims };
        let mut seen = HashSet::with_capacity(n);
        for i in 0..n {
            if !Self::alone(map, vf, spheres, i) {
                self.history.remove(&ids[i]);
                continue;
            }
            seen.insert(ids[i]);
            drag_eps[i] = 1.0;
            self.corrected[i] = true;
            let Some(h) = self.history.get(&ids[i]) else { continue };
            let (cs, ws) = map.sphere(i);
            let now: Vec<(usize, f64)> = cs.iter().zip(ws).map(|(&c, &w)| (c as usize, w)).collect();
            let nu = fluid.nu[i];
            let du = self.estimator.velocity(&now, h.iter(), cells, nu, dt, self.rho);
            for k in 0..3 {
                fluid.uf[i][k] -= du[k];
            }
        }
        // spheres gone from the DEM (or the mesh) leave no history behind
        self.history.retain(|id, _| seen.contains(id));
    }

    /// Remembers what each corrected sphere gives the fluid in this step.
    #[allow(clippy::too_many_arguments)]
    pub fn record(&mut self, mesh: &PolyMesh, ids: &[i32], map: &SphereCellMap, vf: &VoidFractionFields, k: &[f64], v: &[[f64; 3]], drag: &[[f64; 3]], reacting: &[[f64; 3]]) {
        self.pending.clear();
        let vols = mesh.cell_volumes();
        for (i, &on) in self.corrected.iter().enumerate() {
            if !on {
                continue;
            }
            let (cs, ws) = map.sphere(i);
            let cells = cs
                .iter()
                .zip(ws)
                .map(|(&c, &w)| SourceCell { cell: c, weight: w, inv_mass: 1.0 / (self.rho * vf.eps[c as usize] * vols[c as usize]) })
                .collect();
            let r = reacting.get(i).copied().unwrap_or([0.0; 3]);
            let explicit = match self.momentum {
                Momentum::Explicit => [0, 1, 2].map(|a| -(drag[i][a] + r[a])),
                _ => r.map(|x| -x),
            };
            self.pending.push(Pending { id: ids[i], cells, k: k[i], v: v[i], explicit });
        }
    }
}
