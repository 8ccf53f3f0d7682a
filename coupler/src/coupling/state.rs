// SPDX-License-Identifier: GPL-3.0-or-later
//! What the peers published, as owned rows: the DEM's spheres and the fluid's cell fields.

use tandem_channel::{ArrayId, Segment};

/// The DEM's spheres as last published (owned copies of the channel rows).
#[derive(Debug, Default, Clone)]
pub struct Particles {
    pub id: Vec<i32>,
    pub radius: Vec<f64>,
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// Angular velocity, rad/s; empty unless the DEM channel carries Omega (a torque model).
    pub omega: Vec<[f64; 3]>,
    /// Clump tag of each sphere (-1: free sphere); empty unless the case has clumps.
    pub molecule: Vec<i32>,
    /// Mass as LIGGGHTS stores it, kg (a clump's sphere holds the whole clump's mass); empty
    /// unless the DEM channel carries it.
    pub mass: Vec<f64>,
    /// The DEM's local clumps; empty unless the case has clumps.
    pub clumps: ClumpState,
}

/// Per-clump rows as LIGGGHTS published them (`compute multisphere`).
#[derive(Debug, Default, Clone)]
pub struct ClumpState {
    pub tag: Vec<i32>,
    /// Multisphere template type, from 1.
    pub kind: Vec<i32>,
    pub xcm: Vec<[f64; 3]>,
    pub vcm: Vec<[f64; 3]>,
    pub omega: Vec<[f64; 3]>,
    /// Body -> space, (w, x, y, z); the body frame is LIGGGHTS' principal frame.
    pub quat: Vec<[f64; 4]>,
    pub mass: Vec<f64>,
}

impl ClumpState {
    pub fn len(&self) -> usize {
        self.tag.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }
}

impl Particles {
    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn read_from(&mut self, seg: &Segment, n: usize) {
        self.clear();
        self.append_from(seg, n);
    }

    /// The spheres and clumps of several DEM ranks, back to back in rank order (`rows` = where
    /// each rank's sphere rows land). Clumps are matched to spheres by tag, so which rank
    /// publishes a clump does not matter (a parallel LIGGGHTS publishes them all from one).
    pub fn read_ranks<'a>(&mut self, segs: impl Iterator<Item = (&'a Segment, std::ops::Range<usize>)>) {
        self.clear();
        for (seg, rows) in segs {
            self.append_from(seg, rows.len());
        }
    }

    /// Empties every array, keeping the allocations.
    fn clear(&mut self) {
        for v in [&mut self.id, &mut self.molecule, &mut self.clumps.tag, &mut self.clumps.kind] {
            v.clear();
        }
        for v in [&mut self.radius, &mut self.mass, &mut self.clumps.mass] {
            v.clear();
        }
        for v in [&mut self.x, &mut self.v, &mut self.omega, &mut self.clumps.xcm, &mut self.clumps.vcm, &mut self.clumps.omega] {
            v.clear();
        }
        self.clumps.quat.clear();
    }

    /// Appends a segment's first `n` sphere rows and its clump rows.
    fn append_from(&mut self, seg: &Segment, n: usize) {
        let n = n.min(seg.capacity());
        append_i32(seg, ArrayId::Id, n, &mut self.id);
        append_f64(seg, ArrayId::Radius, n, &mut self.radius);
        append_vec3(seg, ArrayId::X, n, &mut self.x);
        append_vec3(seg, ArrayId::V, n, &mut self.v);
        append_vec3(seg, ArrayId::Omega, n, &mut self.omega);
        append_i32(seg, ArrayId::Molecule, n, &mut self.molecule);
        append_f64(seg, ArrayId::Mass, n, &mut self.mass);
        let nc = (seg.header().clump_count as usize).min(seg.capacity());
        let c = &mut self.clumps;
        append_i32(seg, ArrayId::ClumpTag, nc, &mut c.tag);
        append_i32(seg, ArrayId::ClumpType, nc, &mut c.kind);
        append_vec3(seg, ArrayId::ClumpX, nc, &mut c.xcm);
        append_vec3(seg, ArrayId::ClumpV, nc, &mut c.vcm);
        append_vec3(seg, ArrayId::ClumpOmega, nc, &mut c.omega);
        append_f64(seg, ArrayId::ClumpMass, nc, &mut c.mass);
        if let Some(a) = seg.f64s(ArrayId::ClumpOrientation) {
            let m = (4 * nc).min(a.len()) / 4 * 4;
            c.quat.extend_from_slice(bytemuck::cast_slice::<f64, [f64; 4]>(&a[..m]));
        }
    }
}

/// The fluid fields the forces need (owned copies, one row per cell).
#[derive(Debug, Default, Clone)]
pub struct FluidState {
    pub u: Vec<[f64; 3]>,
    pub nu: Vec<f64>,
    pub p_kinematic: Vec<f64>,
    /// grad(p/rho), m/s^2; empty unless a listed force needs it.
    pub grad_p_kinematic: Vec<[f64; 3]>,
    /// div(tau)/rho (viscous + turbulent), m/s^2; empty unless a listed force needs it.
    pub div_tau_kinematic: Vec<[f64; 3]>,
}

impl FluidState {
    pub fn read_from(&mut self, seg: &Segment, n_cells: usize) {
        copy_vec3(seg, ArrayId::U, n_cells, &mut self.u);
        copy_f64(seg, ArrayId::Nu, n_cells, &mut self.nu);
        copy_f64(seg, ArrayId::PKinematic, n_cells, &mut self.p_kinematic);
        copy_vec3(seg, ArrayId::GradPKinematic, n_cells, &mut self.grad_p_kinematic);
        copy_vec3(seg, ArrayId::DivTauKinematic, n_cells, &mut self.div_tau_kinematic);
    }
}

pub(super) fn copy_f64(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<f64>) {
    out.clear();
    append_f64(seg, id, n, out);
}

pub(super) fn copy_vec3(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<[f64; 3]>) {
    out.clear();
    append_vec3(seg, id, n, out);
}

fn append_f64(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<f64>) {
    if let Some(a) = seg.f64s(id) {
        out.extend_from_slice(&a[..n.min(a.len())]);
    }
}

fn append_vec3(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<[f64; 3]>) {
    if let Some(a) = seg.f64s(id) {
        // One memcpy: the channel's rows are already [f64; 3] back to back.
        let m = (3 * n).min(a.len()) / 3 * 3;
        out.extend_from_slice(bytemuck::cast_slice::<f64, [f64; 3]>(&a[..m]));
    }
}

fn append_i32(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<i32>) {
    if let Some(a) = seg.i32s(id) {
        out.extend_from_slice(&a[..n.min(a.len())]);
    }
}

pub(super) fn write_vec3(seg: &mut Segment, id: ArrayId, src: &[[f64; 3]]) {
    if let Some(a) = seg.f64s_mut(id) {
        let flat: &[f64] = bytemuck::cast_slice(src);
        let m = flat.len().min(a.len() / 3 * 3);
        a[..m].copy_from_slice(&flat[..m]);
    }
}

pub(super) fn write_f64(seg: &mut Segment, id: ArrayId, src: &[f64]) {
    if let Some(a) = seg.f64s_mut(id) {
        let m = src.len().min(a.len());
        a[..m].copy_from_slice(&src[..m]);
    }
}
