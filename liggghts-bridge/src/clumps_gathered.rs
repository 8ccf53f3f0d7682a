// SPDX-License-Identifier: GPL-3.0-or-later
//! The clump rows when LIGGGHTS runs on several MPI ranks: every body's state gathered into
//! tag-indexed arrays on every rank, published by one rank (see [`crate::clumps`] for why).

use crate::error::BridgeError;
use crate::lammps::Lammps;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use tandem_channel::{ArrayId, Segment};

/// The gathered state of every clump, indexed by tag - 1 (rows of 3 for vectors).
#[derive(Default)]
pub struct Gathered {
    /// Whether this rank publishes the clumps (the first rank of the processor grid).
    publisher: bool,
    mass: Vec<f64>,
    kind: Vec<i32>,
    xcm: Vec<f64>,
    vcm: Vec<f64>,
    angmom: Vec<f64>,
    inertia: Vec<f64>,
    ex: Vec<f64>,
    ey: Vec<f64>,
    ez: Vec<f64>,
}

impl Gathered {
    /// Collective (every rank calls it at the same point of the script).
    pub fn attach(lmp: &mut Lammps) -> Result<Gathered, BridgeError> {
        if lmp.fix_vec3_mut("dragforce")?.is_none() {
            return Err(BridgeError::ClumpsNeedCoupleFix);
        }
        lmp.prime_body_gather()?;
        Ok(Gathered { publisher: lmp.grid_position()? == [0, 0, 0], ..Default::default() })
    }

    /// Gathers every body's state (collective: the same calls in the same order on every
    /// rank) and, on the publishing rank, writes the clumps that exist into the clump arrays in
    /// tag order; returns the number written (0 on the other ranks).
    pub fn publish(&mut self, lmp: &mut Lammps, seg: &mut Segment) -> Result<usize, BridgeError> {
        lmp.gather_bodies_f64("masstotal", 1, &mut self.mass)?;
        lmp.gather_bodies_i32("clumptype", &mut self.kind)?;
        for (name, buf) in [
            ("xcm", &mut self.xcm),
            ("vcm", &mut self.vcm),
            ("angmom", &mut self.angmom),
            ("inertia", &mut self.inertia),
            ("ex_space", &mut self.ex),
            ("ey_space", &mut self.ey),
            ("ez_space", &mut self.ez),
        ] {
            lmp.gather_bodies_f64(name, 3, buf)?;
        }
        if !self.publisher {
            return Ok(0);
        }
        // A tag no rank holds (a deleted body) gathers as zero mass.
        let present: Vec<usize> = (0..self.mass.len()).filter(|&t| self.mass[t] > 0.0).collect();
        let (n, cap) = (present.len(), seg.capacity());
        if n > cap {
            return Err(BridgeError::ClumpCapacity { n, cap });
        }
        let row = |a: &[f64], t: usize| Vector3::new(a[3 * t], a[3 * t + 1], a[3 * t + 2]);
        let axes = |t: usize| Matrix3::from_columns(&[row(&self.ex, t), row(&self.ey, t), row(&self.ez, t)]);
        if let Some(dst) = seg.i32s_mut(ArrayId::ClumpTag) {
            for (d, &t) in dst.iter_mut().zip(&present) {
                *d = t as i32 + 1;
            }
        }
        if let Some(dst) = seg.i32s_mut(ArrayId::ClumpType) {
            for (d, &t) in dst.iter_mut().zip(&present) {
                *d = self.kind[t];
            }
        }
        if let Some(dst) = seg.f64s_mut(ArrayId::ClumpMass) {
            for (d, &t) in dst.iter_mut().zip(&present) {
                *d = self.mass[t];
            }
        }
        for (id, src) in [(ArrayId::ClumpX, &self.xcm), (ArrayId::ClumpV, &self.vcm), (ArrayId::ClumpInertia, &self.inertia)] {
            if let Some(dst) = seg.f64s_mut(id) {
                for (d, &t) in dst.chunks_exact_mut(3).zip(&present) {
                    d.copy_from_slice(&src[3 * t..3 * t + 3]);
                }
            }
        }
        if let Some(dst) = seg.f64s_mut(ArrayId::ClumpOmega) {
            for (d, &t) in dst.chunks_exact_mut(3).zip(&present) {
                let w = omega_from_angmom(&axes(t), &row(&self.inertia, t), &row(&self.angmom, t));
                d.copy_from_slice(w.as_slice());
            }
        }
        if let Some(dst) = seg.f64s_mut(ArrayId::ClumpOrientation) {
            for (d, &t) in dst.chunks_exact_mut(4).zip(&present) {
                d.copy_from_slice(&quaternion_of_axes(axes(t)));
            }
        }
        Ok(n)
    }
}

/// Angular velocity from angular momentum in the principal frame whose axes are the columns of
/// `axes` (body -> space), as LIGGGHTS' MathExtra::angmom_to_omega: a zero principal moment
/// contributes no rotation about its axis.
pub fn omega_from_angmom(axes: &Matrix3<f64>, inertia: &Vector3<f64>, angmom: &Vector3<f64>) -> Vector3<f64> {
    (0..3).fold(Vector3::zeros(), |w, k| {
        let e = axes.column(k);
        if inertia[k] == 0.0 {
            w
        } else {
            w + e * (e.dot(angmom) / inertia[k])
        }
    })
}

/// The body -> space quaternion (w, x, y, z) of a rotation given by its columns.
pub fn quaternion_of_axes(axes: Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(axes));
    [q.w, q.i, q.j, q.k]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quaternion_of_a_body_frame_rotates_body_vectors_onto_its_axes() {
        let q0 = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.4);
        let axes = *q0.to_rotation_matrix().matrix();
        let q = quaternion_of_axes(axes);
        let back = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
        for k in 0..3 {
            let e = Vector3::ith(k, 1.0);
            assert!((back * e - axes.column(k)).norm() < 1e-14);
        }
    }

    #[test]
    fn angular_velocity_from_momentum_inverts_the_inertia_in_the_body_frame() {
        let axes = *UnitQuaternion::from_euler_angles(0.7, 0.2, -0.5).to_rotation_matrix().matrix();
        let inertia = Vector3::new(2.0, 3.0, 5.0);
        let omega = Vector3::new(0.4, -1.3, 2.2);
        // L = R I R^T w
        let l = axes * Matrix3::from_diagonal(&inertia) * axes.transpose() * omega;
        assert!((omega_from_angmom(&axes, &inertia, &l) - omega).norm() < 1e-13);
        // A zero moment drops that axis' component.
        let flat = Vector3::new(2.0, 3.0, 0.0);
        let w = omega_from_angmom(&axes, &flat, &l);
        assert!(w.dot(&axes.column(2)).abs() < 1e-13);
    }
}
