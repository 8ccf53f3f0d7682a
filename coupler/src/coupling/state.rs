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
        let n = n.min(seg.capacity());
        copy_i32(seg, ArrayId::Id, n, &mut self.id);
        copy_f64(seg, ArrayId::Radius, n, &mut self.radius);
        copy_vec3(seg, ArrayId::X, n, &mut self.x);
        copy_vec3(seg, ArrayId::V, n, &mut self.v);
        copy_vec3(seg, ArrayId::Omega, n, &mut self.omega);
        copy_i32(seg, ArrayId::Molecule, n, &mut self.molecule);
        copy_f64(seg, ArrayId::Mass, n, &mut self.mass);
        let nc = (seg.header().clump_count as usize).min(seg.capacity());
        let c = &mut self.clumps;
        copy_i32(seg, ArrayId::ClumpTag, nc, &mut c.tag);
        copy_i32(seg, ArrayId::ClumpType, nc, &mut c.kind);
        copy_vec3(seg, ArrayId::ClumpX, nc, &mut c.xcm);
        copy_vec3(seg, ArrayId::ClumpV, nc, &mut c.vcm);
        copy_vec3(seg, ArrayId::ClumpOmega, nc, &mut c.omega);
        copy_f64(seg, ArrayId::ClumpMass, nc, &mut c.mass);
        c.quat.clear();
        if let Some(a) = seg.f64s(ArrayId::ClumpOrientation) {
            c.quat.extend(a[..(4 * nc).min(a.len())].chunks_exact(4).map(|q| [q[0], q[1], q[2], q[3]]));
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
    if let Some(a) = seg.f64s(id) {
        out.extend_from_slice(&a[..n.min(a.len())]);
    }
}

pub(super) fn copy_vec3(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<[f64; 3]>) {
    out.clear();
    if let Some(a) = seg.f64s(id) {
        out.extend(a[..(3 * n).min(a.len())].chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    }
}

pub(super) fn copy_i32(seg: &Segment, id: ArrayId, n: usize, out: &mut Vec<i32>) {
    out.clear();
    if let Some(a) = seg.i32s(id) {
        out.extend_from_slice(&a[..n.min(a.len())]);
    }
}

pub(super) fn write_vec3(seg: &mut Segment, id: ArrayId, src: &[[f64; 3]]) {
    if let Some(a) = seg.f64s_mut(id) {
        for (dst, s) in a.chunks_exact_mut(3).zip(src) {
            dst.copy_from_slice(s);
        }
    }
}

pub(super) fn write_f64(seg: &mut Segment, id: ArrayId, src: &[f64]) {
    if let Some(a) = seg.f64s_mut(id) {
        let m = src.len().min(a.len());
        a[..m].copy_from_slice(&src[..m]);
    }
}
