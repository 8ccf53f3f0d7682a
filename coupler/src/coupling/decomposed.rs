// SPDX-License-Identifier: GPL-3.0-or-later
//! The fluid on several ranks: each rank's channel holds its local cells; the coupling step
//! works on the serial (global) mesh, so the fields are gathered into global rows on the way in
//! and scattered into each rank's rows on the way out. This is the only place that knows the
//! fluid is decomposed.

use super::state::FluidState;
use super::Coupling;
use crate::mesh::CellDecomposition;
use tandem_channel::{ArrayId, Segment};

impl FluidState {
    /// The fields of every rank (`segs` in rank order), each local cell into its global row.
    pub fn read_decomposed<'a>(&mut self, segs: impl Iterator<Item = &'a Segment>, cells: &CellDecomposition, n_cells: usize) {
        let segs: Vec<&Segment> = segs.collect();
        gather(&segs, cells, n_cells, ArrayId::U, &mut self.u);
        gather(&segs, cells, n_cells, ArrayId::Nu, &mut self.nu);
        gather(&segs, cells, n_cells, ArrayId::PKinematic, &mut self.p_kinematic);
        gather(&segs, cells, n_cells, ArrayId::GradPKinematic, &mut self.grad_p_kinematic);
        gather(&segs, cells, n_cells, ArrayId::DivTauKinematic, &mut self.div_tau_kinematic);
    }
}

impl Coupling {
    /// As [`Coupling::write_fluid`], each rank (`segs` in rank order) getting its local cells.
    pub fn write_fluid_decomposed<'a>(&self, segs: impl Iterator<Item = &'a mut Segment>, cells: &CellDecomposition) {
        for (r, seg) in segs.enumerate() {
            let local = cells.cells_of(r);
            scatter::<1>(seg, local, ArrayId::VoidFraction, &self.vf.eps);
            scatter::<1>(seg, local, ArrayId::Ksl, &self.exchange.fields.ksl);
            scatter::<3>(seg, local, ArrayId::Us, bytemuck::cast_slice(&self.exchange.fields.us));
            scatter::<3>(seg, local, ArrayId::FExplicit, bytemuck::cast_slice(&self.exchange.fields.f_explicit));
        }
    }
}

/// Array `id` of every rank into the global rows of `out` (a row: f64 or [f64; 3]); left empty
/// when the channel does not carry the array, as the serial read leaves it.
fn gather<T: bytemuck::Pod>(segs: &[&Segment], cells: &CellDecomposition, n_cells: usize, id: ArrayId, out: &mut Vec<T>) {
    out.clear();
    if segs.first().and_then(|s| s.f64s(id)).is_none() {
        return;
    }
    out.resize(n_cells, T::zeroed());
    let n = std::mem::size_of::<T>() / std::mem::size_of::<f64>();
    let flat: &mut [f64] = bytemuck::cast_slice_mut(out.as_mut_slice());
    for (r, seg) in segs.iter().enumerate() {
        let Some(a) = seg.f64s(id) else { continue };
        for (i, &g) in cells.cells_of(r).iter().enumerate() {
            let (g, i) = (n * g as usize, n * i);
            if g + n <= flat.len() && i + n <= a.len() {
                flat[g..g + n].copy_from_slice(&a[i..i + n]);
            }
        }
    }
}

/// Global rows of `src` (flat, `N` per cell) into the rank's local rows; nothing when the case
/// does not fill the array (`src` empty) or the channel does not carry it.
fn scatter<const N: usize>(seg: &mut Segment, local: &[u32], id: ArrayId, src: &[f64]) {
    if src.is_empty() {
        return;
    }
    let Some(a) = seg.f64s_mut(id) else { return };
    for (i, &g) in local.iter().enumerate() {
        let (g, i) = (N * g as usize, N * i);
        if g + N <= src.len() && i + N <= a.len() {
            a[i..i + N].copy_from_slice(&src[g..g + N]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_channel::{ArraySpec, PeerKind};

    fn seg(name: &str, rows: usize) -> Segment {
        let arrays: Vec<ArraySpec> = [ArrayId::U, ArrayId::PKinematic, ArrayId::VoidFraction, ArrayId::Us].into_iter().map(ArraySpec).collect();
        Segment::create(&crate::peer::unique_segment_name(name), PeerKind::Fluid, rows, &arrays).unwrap()
    }

    #[test]
    fn gathered_rows_land_on_their_global_cells_and_scattered_rows_come_back() {
        // Five cells on two ranks, the second rank's cells out of order.
        let cells = CellDecomposition::from_lists(vec![vec![0, 3], vec![4, 1, 2]], 5).unwrap();
        let mut segs = vec![seg("dec0", 2), seg("dec1", 3)];
        for (r, s) in segs.iter_mut().enumerate() {
            let local = cells.cells_of(r).to_vec();
            let p = s.f64s_mut(ArrayId::PKinematic).unwrap();
            for (i, g) in local.iter().enumerate() {
                p[i] = 10.0 * *g as f64;
            }
            let u = s.f64s_mut(ArrayId::U).unwrap();
            for (i, g) in local.iter().enumerate() {
                u[3 * i..3 * i + 3].copy_from_slice(&[*g as f64, 0.5, -(*g as f64)]);
            }
        }
        let mut f = FluidState::default();
        f.read_decomposed(segs.iter(), &cells, 5);
        assert_eq!(f.p_kinematic, vec![0.0, 10.0, 20.0, 30.0, 40.0]);
        assert_eq!(f.u[4], [4.0, 0.5, -4.0]);
        assert_eq!(f.u[1], [1.0, 0.5, -1.0]);
        assert!(f.grad_p_kinematic.is_empty(), "an array the channel does not carry stays empty");

        let mut out = vec![0.0; 3 * 3];
        let us: Vec<[f64; 3]> = (0..5).map(|g| [g as f64, 2.0 * g as f64, 7.0]).collect();
        scatter::<3>(&mut segs[1], cells.cells_of(1), ArrayId::Us, bytemuck::cast_slice(&us));
        out.copy_from_slice(&segs[1].f64s(ArrayId::Us).unwrap()[..9]);
        assert_eq!(out, vec![4.0, 8.0, 7.0, 1.0, 2.0, 7.0, 2.0, 4.0, 7.0]);
        for s in &mut segs {
            s.unlink();
        }
    }
}
