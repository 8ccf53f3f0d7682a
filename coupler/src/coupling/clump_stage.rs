// SPDX-License-Identifier: GPL-3.0-or-later
//! Stage "drag" for clumps: a clump law per clump (force at the centre of mass) or per sphere
//! (the multi-sphere shading model), from the clump's slip in its template frame.
//!
//! A clump's slip is its spheres' fluid velocity, averaged with their volumes, minus its
//! centre-of-mass velocity; its void fraction and viscosity are averaged the same way. A sphere
//! outside the mesh feels no fluid and carries no weight. A free sphere (not in any clump) in a
//! clump case is a clump of one sphere.
//!
//! A per-clump force F acts at LIGGGHTS' centre of mass (the point it integrates the body
//! about): it is split over the spheres by volume, F_i = w_i F, and the moment those parts would
//! have about the centre of mass is cancelled by per-sphere torques, so LIGGGHTS sees F and no
//! spurious torque. The fluid gets the same per-sphere K_i = w_i K in its implicit term; the
//! difference between F_i and K_i (u_cells_i - v_i) reaches it explicitly, so momentum is exact.

use super::drag_stage::{DragInputs, DragOutput, DragStage};
use super::CouplingError;
use crate::clumps::bookkeeping::{Book, FREE};
use crate::clumps::drag::{ClumpDrag, ClumpFlow, ShapeNeeds, SphereFlow};
use crate::clumps::resultant::{distribute, Periodicity, Wrench};
use crate::clumps::table::ShadingTable;
use crate::clumps::{DirectionalShading, NeighbourTensors};
use nalgebra::Vector3;

pub(super) struct ClumpStage {
    law: ClumpDrag,
    needs: ShapeNeeds,
    /// Per clump kind (empty when the law reads no direction-dependent geometry).
    tables: Vec<ShadingTable>,
    /// Per clump kind, when the law reads the neighbour sums (else empty).
    neighbours: Vec<NeighbourTensors>,
    /// The fluid velocity is reconstructed (linear), not the implicit term's weighted value.
    reconstructs: bool,
    // scratch, reused
    shade: DirectionalShading,
    spheres: Vec<SphereFlow>,
    rows: Vec<usize>,
    k: Vec<f64>,
    x: Vec<[f64; 3]>,
    w: Vec<f64>,
    loads: Vec<Wrench>,
}

impl ClumpStage {
    pub fn new(law: ClumpDrag, book: &Book, resolution: usize, reconstructs: bool) -> ClumpStage {
        let needs = law.needs();
        let tables = if needs.directional || needs.shading {
            book.kinds().iter().map(|k| ShadingTable::new(&k.template, &k.props, resolution)).collect()
        } else {
            vec![]
        };
        let neighbours = if needs.neighbours { book.kinds().iter().map(|k| NeighbourTensors::of(&k.template)).collect() } else { vec![] };
        ClumpStage { law, needs, tables, neighbours, reconstructs, shade: DirectionalShading::default(), spheres: vec![], rows: vec![], k: vec![], x: vec![], w: vec![], loads: vec![] }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// What a clump (or a free sphere) presents to the law: volume-weighted fluid state.
struct Mean {
    u: [f64; 3],
    eps: f64,
    nu: f64,
    volume: f64,
}

impl ClumpStage {
    /// The volume-weighted fluid state of the spheres in `rows`; their volumes are left in `w`.
    fn mean(&mut self, inp: &DragInputs<'_>) -> Option<Mean> {
        let (mut u, mut eps, mut nu, mut vol) = ([0.0; 3], 0.0, 0.0, 0.0);
        self.w.clear();
        for &i in &self.rows {
            let v = inp.spheres.volume(i);
            self.w.push(v);
            let uf = inp.fluid.uf[i];
            for k in 0..3 {
                u[k] += v * uf[k];
            }
            eps += v * inp.sphere_eps[i];
            nu += v * inp.fluid.nu[i];
            vol += v;
        }
        (vol > 0.0).then(|| Mean { u: scale(u, 1.0 / vol), eps: eps / vol, nu: nu / vol, volume: vol })
    }

    fn apply(&mut self, inp: &DragInputs<'_>, book: &Book, c: Option<usize>, out: &mut DragOutput) {
        let Some(m) = self.mean(inp) else { return };
        let (v_body, xcm) = match c {
            Some(c) => (book.vcm[c], book.xcm[c]),
            None => {
                let i = self.rows[0];
                (inp.spheres.v[i], inp.spheres.x[i])
            }
        };
        let ur = sub(m.u, v_body);
        let (d_v, sphericity, free) = match c {
            Some(c) => {
                let p = &book.kinds()[book.kind[c] as usize].props;
                (p.d_v, p.sphericity, Some(&p.free_surface_fraction))
            }
            None => (2.0 * inp.spheres.r[self.rows[0]], 1.0, None),
        };
        let shaded = self.needs.directional || self.needs.shading;
        // The slip direction in the template frame; at zero slip any direction will do: the
        // laws' K is finite there.
        let dir = c.filter(|_| shaded || self.needs.neighbours).map(|c| {
            let n = Vector3::from(ur).norm();
            if n > 0.0 { book.to_template[c] * (Vector3::from(ur) / n) } else { Vector3::x() }
        });
        let (phi_perp, phi_par) = match (c, dir, shaded) {
            (Some(c), Some(dir), true) => {
                let table = &self.tables[book.kind[c] as usize];
                if self.needs.shading {
                    table.lookup([dir.x, dir.y, dir.z], &mut self.shade);
                    (self.shade.phi_perp, self.shade.phi_par)
                } else {
                    // the law reads only the sphericities: the cheaper lookup
                    let s = table.lookup_sphericities([dir.x, dir.y, dir.z]);
                    (s.phi_perp, s.phi_par)
                }
            }
            (None, _, true) => (1.0, 1.0),
            _ => (0.0, 0.0),
        };
        let flow = ClumpFlow { d_v, sphericity, phi_perp, phi_par, eps: m.eps, ur, rho_f: inp.rho, nu: m.nu };
        match &self.law {
            ClumpDrag::PerClump(law) => {
                let k = law.coefficient(&flow);
                // Split by volume (in `w` from `mean`), the parts' moment about the centre of mass
                // cancelled.
                self.x.clear();
                self.x.extend(self.rows.iter().map(|&i| inp.spheres.x[i]));
                self.loads.clear();
                self.loads.resize(self.rows.len(), Wrench::default());
                let wrench = Wrench { force: scale(ur, k), torque: [0.0; 3] };
                if distribute(&wrench, xcm, &Periodicity::NONE, &self.x, &self.w, &mut self.loads).is_err() {
                    return;
                }
                for (n, &i) in self.rows.iter().enumerate() {
                    let ki = k * self.w[n] / m.volume;
                    let fi = self.loads[n].force;
                    out.k[i] = ki;
                    out.force[i] = fi;
                    out.torque[i] = self.loads[n].torque;
                    let implicit = scale(sub(inp.fluid.u_cells[i], inp.spheres.v[i]), ki);
                    out.remainder[i] = sub(fi, implicit);
                }
            }
            ClumpDrag::PerSphere(law) => {
                self.spheres.clear();
                for &i in &self.rows {
                    let j = book.member.get(i).copied().unwrap_or(0) as usize;
                    let (a_sh, a_bs, s) = match (c, self.needs.shading) {
                        (Some(_), true) => (self.shade.a_sh[j], self.shade.a_bs[j], self.shade.s[j]),
                        _ => (0.0, 0.0, 0.0),
                    };
                    let a_f = match (c, free) {
                        (Some(_), Some(af)) => af[j],
                        _ => 1.0,
                    };
                    let (n_perp, n_par) = match (c, dir) {
                        (Some(c), Some(dir)) if self.needs.neighbours => self.neighbours[book.kind[c] as usize].sums(j, &dir),
                        _ => (0.0, 0.0),
                    };
                    let ur_i = sub(inp.fluid.uf[i], inp.spheres.v[i]);
                    self.spheres.push(SphereFlow { d: 2.0 * inp.spheres.r[i], a_sh, a_bs, a_f, s, n_perp, n_par, eps: inp.sphere_eps[i], ur: ur_i });
                }
                self.k.clear();
                self.k.resize(self.spheres.len(), 0.0);
                law.coefficients(&flow, &self.spheres, &mut self.k);
                for (n, &i) in self.rows.iter().enumerate() {
                    let k = self.k[n];
                    out.k[i] = k;
                    out.force[i] = scale(self.spheres[n].ur, k);
                    if self.reconstructs {
                        out.remainder[i] = scale(sub(inp.fluid.uf[i], inp.fluid.u_cells[i]), k);
                    }
                }
            }
        }
    }
}

impl DragStage for ClumpStage {
    fn compute(&mut self, inp: &DragInputs<'_>, out: &mut DragOutput) -> Result<(), CouplingError> {
        let book = inp.clumps.ok_or_else(|| CouplingError::Model("a clump drag law needs the clump bookkeeping, which did not run".into()))?;
        for c in 0..book.n_clumps() {
            self.rows.clear();
            self.rows.extend(book.members(c).iter().map(|&i| i as usize).filter(|&i| inp.cells[i].is_some()));
            self.apply(inp, book, Some(c), out);
        }
        for i in 0..inp.spheres.len() {
            if book.clump[i] == FREE && inp.cells[i].is_some() {
                self.rows.clear();
                self.rows.push(i);
                self.apply(inp, book, None, out);
            }
        }
        Ok(())
    }

    fn has_remainder(&self) -> bool {
        matches!(self.law, ClumpDrag::PerClump(_)) || self.reconstructs
    }

    fn has_torque(&self) -> bool {
        matches!(self.law, ClumpDrag::PerClump(_))
    }
}
