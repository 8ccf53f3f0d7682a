// SPDX-License-Identifier: GPL-3.0-or-later
//! Stage "fluid at the particles": the fluid velocity each sphere's drag sees, and the cell
//! values the other listed forces read (only those they read).
//!
//! The drag sees either the void-fraction-weighted values of the sphere's cells ("cell": the
//! implicit exchange then balances the drag exactly) or a limited linear reconstruction
//! ("linear", whose difference to the weighted value reaches the fluid explicitly).

use super::drag_stage::PAR_MIN_SPHERES;
use super::{CouplingError, FluidState};
use rayon::prelude::*;
use crate::case::Interpolation;
use crate::forces::Needs;
use crate::mesh::{GaussGradient, PolyMesh};
use crate::voidfraction::SphereCellMap;
use std::collections::HashMap;

/// Cells per thread below which a split costs more than it saves (a cell's gradient and
/// range is ~0.1 us).
const PAR_MIN_CELLS: usize = 512;

/// One cell's gradient of U and the range of U over it and its face neighbours.
type Prepared = ([[f64; 3]; 3], [f64; 3], [f64; 3]);

/// Per-sphere fluid quantities gathered for the listed non-drag forces (centre-cell values).
#[derive(Debug, Default)]
pub(super) struct AtSpheres {
    pub u: Vec<[f64; 3]>,
    pub nu: Vec<f64>,
    pub grad_p: Vec<[f64; 3]>,
    pub div_tau: Vec<[f64; 3]>,
    pub vorticity: Vec<[f64; 3]>,
    pub slip_old: Vec<Option<[f64; 3]>>,
}

pub(super) struct FluidAt {
    interpolation: Interpolation,
    /// Present when a force needs the vorticity or the drag the linear reconstruction.
    gradient: Option<GaussGradient>,
    rho: f64,
    // per cell, reused
    grad_u: Vec<[[f64; 3]; 3]>,
    /// The step at which each cell's `grad_u`, `u_lo`, `u_hi` were last computed (only cells
    /// that hold a sphere's centre are), and this step's number.
    prepared: Vec<u32>,
    step: u32,
    /// This step's cells to prepare, and their gradient and range (scratch, reused).
    todo: Vec<u32>,
    prepared_values: Vec<Prepared>,
    /// Range of U over each cell and its face neighbours (limits the linear reconstruction).
    u_lo: Vec<[f64; 3]>,
    u_hi: Vec<[f64; 3]>,
    vorticity: Vec<[f64; 3]>,
    // per sphere, for the drag (zero for a sphere outside the mesh)
    /// What the fluid's implicit term sees of the sphere: its cells' U with the void-fraction weights.
    pub u_cells: Vec<[f64; 3]>,
    /// The fluid velocity the drag uses (`u_cells`, or the linear reconstruction).
    pub uf: Vec<[f64; 3]>,
    /// Laminar kinematic viscosity at the sphere's centre cell.
    pub nu: Vec<f64>,
    pub at: AtSpheres,
    /// Slip U - v per particle id at the previous compute (virtual mass), and the one being built.
    slip_prev: HashMap<i32, [f64; 3]>,
    slip_next: HashMap<i32, [f64; 3]>,
}

/// Copies a cell field to the spheres (zero for spheres outside the mesh), checking its length.
fn gather<T: Copy + Default>(what: &str, field: &[T], cells: &[Option<usize>], n_cells: usize, out: &mut Vec<T>) -> Result<(), CouplingError> {
    check_rows(what, field.len(), n_cells)?;
    out.clear();
    out.extend(cells.iter().map(|c| c.map(|c| field[c]).unwrap_or_default()));
    Ok(())
}

fn check_rows(what: &str, got: usize, n_cells: usize) -> Result<(), CouplingError> {
    if got != n_cells {
        return Err(CouplingError::Model(format!(
            "fluid array {what} has {got} rows, expected one per cell ({n_cells}); the fluid solver did not publish it"
        )));
    }
    Ok(())
}

impl FluidAt {
    pub fn new(mesh: &PolyMesh, interpolation: Interpolation, needs: Needs, has_drag: bool, rho: f64) -> FluidAt {
        let linear = interpolation == Interpolation::Linear && has_drag;
        FluidAt {
            interpolation,
            gradient: (needs.vorticity || linear).then(|| GaussGradient::new(mesh)),
            rho,
            grad_u: vec![],
            prepared: vec![],
            step: 0,
            todo: vec![],
            prepared_values: vec![],
            u_lo: vec![],
            u_hi: vec![],
            vorticity: vec![],
            u_cells: vec![],
            uf: vec![],
            nu: vec![],
            at: AtSpheres::default(),
            slip_prev: HashMap::new(),
            slip_next: HashMap::new(),
        }
    }

    /// What [`for_drag`](Self::for_drag) needs per cell (the linear reconstruction's gradient
    /// and limits), from the spheres' centre cells alone: it does not wait for the void fraction.
    pub fn prepare(&mut self, mesh: &PolyMesh, f: &FluidState, cells: &[Option<usize>]) -> Result<(), CouplingError> {
        match self.interpolation {
            Interpolation::Linear => self.prepare_linear(mesh, f, cells),
            Interpolation::Cell => Ok(()),
        }
    }

    /// The drag's fluid velocity and viscosity at every sphere, after [`prepare`](Self::prepare).
    pub fn for_drag(&mut self, mesh: &PolyMesh, f: &FluidState, x: &[[f64; 3]], cells: &[Option<usize>], map: &SphereCellMap) -> Result<(), CouplingError> {
        let n = cells.len();
        self.u_cells.clear();
        self.u_cells.resize(n, [0.0; 3]);
        self.uf.clear();
        self.uf.resize(n, [0.0; 3]);
        self.nu.clear();
        self.nu.resize(n, 0.0);
        let (mut u_cells, mut uf, mut nu) = (std::mem::take(&mut self.u_cells), std::mem::take(&mut self.uf), std::mem::take(&mut self.nu));
        let this = &*self;
        // Spheres are independent (each sums its own cells in map order): same bits as serial.
        (&mut u_cells[..], &mut uf[..], &mut nu[..]).into_par_iter().enumerate().with_min_len(PAR_MIN_SPHERES).for_each(|(i, (uc_out, uf_out, nu_out))| {
            let Some(c) = cells[i] else { return };
            let (cs, ws) = map.sphere(i);
            let mut u = [0.0; 3];
            for (&cc, &w) in cs.iter().zip(ws) {
                let uc = f.u.get(cc as usize).copied().unwrap_or([0.0; 3]);
                for k in 0..3 {
                    u[k] += w * uc[k];
                }
            }
            *uc_out = u;
            *uf_out = match this.interpolation {
                Interpolation::Cell => u,
                Interpolation::Linear => this.linear_u(mesh, f, c, x[i]),
            };
            *nu_out = f.nu.get(c).copied().unwrap_or(0.0);
        });
        (self.u_cells, self.uf, self.nu) = (u_cells, uf, nu);
        Ok(())
    }

    /// Whether the drag's velocity can differ from what the implicit term sees.
    pub fn reconstructs(&self) -> bool {
        self.interpolation == Interpolation::Linear
    }

    /// Gauss gradient of U and the range of U over each cell and its face neighbours, once per
    /// step, in the cells that hold a sphere's centre (a bed fills part of the mesh: the
    /// whole-field face loop cost ErgunTestMPI 0.4-0.9 ms a step, as much as its 10,000 spheres'
    /// reconstruction).
    fn prepare_linear(&mut self, mesh: &PolyMesh, f: &FluidState, cells: &[Option<usize>]) -> Result<(), CouplingError> {
        let nc = mesh.n_cells();
        check_rows("U", f.u.len(), nc)?;
        let Some(g) = &self.gradient else { return Ok(()) };
        if self.prepared.len() != nc {
            self.prepared.clear();
            self.prepared.resize(nc, 0);
            self.grad_u.resize(nc, [[0.0; 3]; 3]);
            self.u_lo.resize(nc, [0.0; 3]);
            self.u_hi.resize(nc, [0.0; 3]);
            self.step = 0;
        }
        self.step = self.step.wrapping_add(1);
        if self.step == 0 {
            // Wrapped: every stamp could now look current.
            self.prepared.fill(0);
            self.step = 1;
        }
        self.todo.clear();
        for &c in cells.iter().flatten() {
            if self.prepared[c] != self.step {
                self.prepared[c] = self.step;
                self.todo.push(c as u32);
            }
        }
        // Each cell's values are its own: split between threads, the same bits as serial.
        let (own, nei) = (mesh.owner(), mesh.neighbour());
        let u = &f.u;
        let prepare = |&c: &u32| {
            let c = c as usize;
            let (mut lo, mut hi) = (u[c], u[c]);
            for &face in mesh.cell_faces(c) {
                let face = face as usize;
                if face >= nei.len() {
                    continue;
                }
                let other = if own[face] as usize == c { nei[face] } else { own[face] } as usize;
                for k in 0..3 {
                    lo[k] = lo[k].min(u[other][k]);
                    hi[k] = hi[k].max(u[other][k]);
                }
            }
            (g.cell_vector_gradient(mesh, u, c), lo, hi)
        };
        self.todo.par_iter().with_min_len(PAR_MIN_CELLS).map(prepare).collect_into_vec(&mut self.prepared_values);
        for (&c, &(grad, lo, hi)) in self.todo.iter().zip(&self.prepared_values) {
            let c = c as usize;
            (self.grad_u[c], self.u_lo[c], self.u_hi[c]) = (grad, lo, hi);
        }
        Ok(())
    }

    /// U at `x` in cell `c`: cell value plus gradient times offset, clamped to the neighbourhood.
    fn linear_u(&self, mesh: &PolyMesh, f: &FluidState, c: usize, x: [f64; 3]) -> [f64; 3] {
        let xc = mesh.cell_centres()[c];
        let dx = [x[0] - xc[0], x[1] - xc[1], x[2] - xc[2]];
        let g = self.grad_u[c];
        let mut u = f.u[c];
        for j in 0..3 {
            u[j] += dx[0] * g[0][j] + dx[1] * g[1][j] + dx[2] * g[2][j];
            u[j] = u[j].clamp(self.u_lo[c][j], self.u_hi[c][j]);
        }
        u
    }

    /// Gathers the cell values the listed forces need at the spheres (SI: pressure gradient and
    /// stress divergence times rho), the vorticity per cell, and the previous slip by id.
    pub fn for_forces(&mut self, mesh: &PolyMesh, needs: Needs, f: &FluidState, ids: &[i32], cells: &[Option<usize>]) -> Result<(), CouplingError> {
        let nc = mesh.n_cells();
        if needs.u || needs.slip_old {
            gather("U", &f.u, cells, nc, &mut self.at.u)?;
        }
        if needs.nu {
            gather("Nu", &f.nu, cells, nc, &mut self.at.nu)?;
        }
        let rho = self.rho;
        if needs.grad_p {
            gather("GradPKinematic", &f.grad_p_kinematic, cells, nc, &mut self.at.grad_p)?;
            self.at.grad_p.iter_mut().flatten().for_each(|x| *x *= rho);
        }
        if needs.div_tau {
            gather("DivTauKinematic", &f.div_tau_kinematic, cells, nc, &mut self.at.div_tau)?;
            self.at.div_tau.iter_mut().flatten().for_each(|x| *x *= rho);
        }
        if let (true, Some(g)) = (needs.vorticity, &self.gradient) {
            check_rows("U", f.u.len(), nc)?;
            g.curl(mesh, &f.u, &mut self.grad_u, &mut self.vorticity);
            gather("vorticity", &self.vorticity, cells, nc, &mut self.at.vorticity)?;
        }
        if needs.slip_old {
            self.at.slip_old.clear();
            let prev = &self.slip_prev;
            self.at.slip_old.extend(ids.iter().zip(cells).map(|(id, c)| c.and_then(|_| prev.get(id).copied())));
        }
        Ok(())
    }

    /// The slip per particle id the next step's virtual mass will read (resume).
    pub fn slip_history(&self) -> &HashMap<i32, [f64; 3]> {
        &self.slip_prev
    }

    pub fn set_slip_history(&mut self, slip: HashMap<i32, [f64; 3]>) {
        self.slip_prev = slip;
    }

    /// Remembers this step's slip per particle id for the next step's virtual mass.
    pub fn remember_slip(&mut self, ids: &[i32], cells: &[Option<usize>], v: &[[f64; 3]]) {
        self.slip_next.clear();
        for i in 0..ids.len() {
            if cells[i].is_some() {
                let u = self.at.u[i];
                self.slip_next.insert(ids[i], [u[0] - v[i][0], u[1] - v[i][1], u[2] - v[i][2]]);
            }
        }
        std::mem::swap(&mut self.slip_prev, &mut self.slip_next);
    }
}
