// SPDX-License-Identifier: GPL-3.0-or-later
//! "trilinear" void fraction (CFDEM `trilinearVoidFraction`, CFDEMcoupling-PUBLIC 3.8.1
//! cfdemParticle/subModels/voidFractionModel/trilinearVoidFraction/): a sphere's volume is shared
//! among the (up to) eight cells whose centres bound its centre, with the weights of trilinear
//! interpolation ("cloud in cell"): along each axis the cell holding the centre keeps 1 - t and
//! its neighbour on the side of the centre gets t, t = |offset from the cell centre| / the distance
//! between the two centres; the eight weights are the products. As a sphere crosses a face its
//! volume moves continuously from one cell to the next.
//!
//! Neighbours are found on the mesh as CFDEM does on its (axis-aligned, structured) meshes: the
//! face neighbour whose centre lies along +x, -x, ... from the cell's centre. Unlike CFDEM, whose
//! weights for a missing neighbour (a wall, the end of the mesh) are lost and which skips a cell
//! that would drop below alphaMin, the weight of a missing cell stays in the sphere's own cell, so
//! the solid volume is conserved everywhere; eps below the minimum is clamped and counted like
//! every other model's. A sphere whose centre is outside the mesh is lost.

use super::{SphereCellMap, Spheres, VoidFractionError, VoidFractionModel};
use crate::mesh::{CellLocator, PolyMesh};
use std::sync::OnceLock;

/// A face neighbour counts as lying along an axis when the direction to its centre is within
/// ~25 degrees of it.
const ALIGNED: f64 = 0.9;

pub struct Trilinear {
    eps_min: f64,
    /// Per cell, the face neighbour along +x, -x, +y, -y, +z, -z (built from the first mesh seen:
    /// the coupling has one mesh).
    neighbours: OnceLock<Vec<[Option<u32>; 6]>>,
}

impl Trilinear {
    pub fn new(eps_min: f64) -> Result<Trilinear, VoidFractionError> {
        if !(eps_min > 0.0 && eps_min <= 1.0) {
            return Err(VoidFractionError::BadParam { model: "trilinear", param: "eps_min", value: eps_min, why: "must be in (0, 1]" });
        }
        Ok(Trilinear { eps_min, neighbours: OnceLock::new() })
    }

    fn neighbours<'a>(&'a self, mesh: &PolyMesh) -> &'a [[Option<u32>; 6]] {
        self.neighbours.get_or_init(|| axis_neighbours(mesh))
    }
}

/// For each cell, its face neighbours along the six axis directions (None: a boundary there).
pub fn axis_neighbours(mesh: &PolyMesh) -> Vec<[Option<u32>; 6]> {
    let (own, nei, centres) = (mesh.owner(), mesh.neighbour(), mesh.cell_centres());
    let mut out = vec![[None; 6]; mesh.n_cells()];
    for (f, &n) in nei.iter().enumerate() {
        let (a, b) = (own[f] as usize, n as usize);
        let d = centres[b] - centres[a];
        let len = d.norm();
        if len <= 0.0 {
            continue;
        }
        for axis in 0..3 {
            let c = d[axis] / len;
            if c >= ALIGNED {
                out[a][2 * axis] = Some(b as u32);
                out[b][2 * axis + 1] = Some(a as u32);
            } else if c <= -ALIGNED {
                out[a][2 * axis + 1] = Some(b as u32);
                out[b][2 * axis] = Some(a as u32);
            }
        }
    }
    out
}

/// The cell reached from `start` by one step along each axis in `axes` (directions `side`), in
/// any order that exists on the mesh.
fn corner(nb: &[[Option<u32>; 6]], start: usize, axes: &[usize], side: [usize; 3]) -> Option<usize> {
    const ORDERS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    'order: for order in ORDERS {
        let mut c = start;
        for &axis in order.iter().filter(|a| axes.contains(a)) {
            match nb[c][2 * axis + side[axis]] {
                Some(n) => c = n as usize,
                None => continue 'order,
            }
        }
        return Some(c);
    }
    None
}

impl VoidFractionModel for Trilinear {
    fn name(&self) -> &'static str {
        "trilinear"
    }

    fn eps_min(&self) -> f64 {
        self.eps_min
    }

    fn distribute(&self, mesh: &PolyMesh, _locator: &CellLocator, spheres: &Spheres<'_>, centre_cells: &[Option<usize>], map: &mut SphereCellMap) {
        let nb = self.neighbours(mesh);
        let centres = mesh.cell_centres();
        map.clear();
        for (i, cell) in centre_cells.iter().enumerate().take(spheres.len()) {
            let Some(c) = *cell else {
                map.end_sphere();
                continue;
            };
            let x = spheres.x[i];
            let mut t = [0.0; 3];
            // side 0: the + neighbour, 1: the - neighbour.
            let mut side = [0usize; 3];
            for axis in 0..3 {
                let d = x[axis] - centres[c][axis];
                side[axis] = usize::from(d < 0.0);
                if let Some(n) = nb[c][2 * axis + side[axis]] {
                    let h = (centres[n as usize][axis] - centres[c][axis]).abs();
                    if h > 0.0 {
                        t[axis] = (d.abs() / h).min(1.0);
                    }
                }
            }
            let mut own = 0.0;
            for mask in 0u32..8 {
                let axes: Vec<usize> = (0..3).filter(|a| mask & (1 << a) != 0).collect();
                let w: f64 = (0..3).map(|a| if mask & (1 << a) != 0 { t[a] } else { 1.0 - t[a] }).product();
                if w <= 0.0 {
                    continue;
                }
                match (mask, corner(nb, c, &axes, side)) {
                    (0, _) | (_, None) => own += w,
                    (_, Some(cell)) if cell == c => own += w,
                    (_, Some(cell)) => map.push(cell, w),
                }
            }
            map.push(c, own);
            map.end_sphere();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;
    use crate::voidfraction::{SphereCellMap, VoidFractionFields};

    fn mesh() -> PolyMesh {
        PolyMesh::structured_box(Vec3::zeros(), Vec3::new(0.04, 0.03, 0.05), [4, 3, 5]).unwrap()
    }

    /// Cell index of the structured box (x fastest, like blockMesh).
    fn idx(i: usize, j: usize, k: usize) -> usize {
        i + 4 * (j + 3 * k)
    }

    fn weights(m: &PolyMesh, x: [f64; 3]) -> Vec<(usize, f64)> {
        let loc = CellLocator::new(m);
        let cells = vec![loc.locate(x)];
        let s = Spheres { x: &[x], v: &[[0.0; 3]], r: &[1e-4], volume_scale: None, id: None };
        let mut map = SphereCellMap::default();
        Trilinear::new(0.1).unwrap().distribute(m, &loc, &s, &cells, &mut map);
        let (c, w) = map.sphere(0);
        let mut v: Vec<(usize, f64)> = c.iter().map(|&c| c as usize).zip(w.iter().copied()).collect();
        v.sort_by_key(|p| p.0);
        v
    }

    #[test]
    fn interior_weights_are_the_trilinear_products() {
        let m = mesh();
        // Cell (1, 1, 2) has its centre at (0.015, 0.015, 0.025); cells are 0.01 wide.
        let x = [0.015 + 0.0025, 0.015 - 0.001, 0.025 + 0.004];
        let (tx, ty, tz) = (0.25, 0.1, 0.4);
        let mut expect = vec![];
        for (di, wx) in [(0usize, 1.0 - tx), (1, tx)] {
            for (dj, wy) in [(0usize, 1.0 - ty), (1, ty)] {
                for (dk, wz) in [(0usize, 1.0 - tz), (1, tz)] {
                    // y goes to the lower neighbour (offset < 0).
                    expect.push((idx(1 + di, 1 - dj, 2 + dk), wx * wy * wz));
                }
            }
        }
        expect.sort_by_key(|p| p.0);
        let got = weights(&m, x);
        assert_eq!(got.len(), 8);
        for ((c, w), (ce, we)) in got.iter().zip(&expect) {
            assert_eq!(c, ce);
            assert!((w - we).abs() < 1e-12, "cell {c}: {w} vs {we}");
        }
    }

    #[test]
    fn at_a_cell_centre_the_cell_takes_all_and_at_a_face_half() {
        let m = mesh();
        let c = m.cell_centres()[idx(1, 1, 2)];
        assert_eq!(weights(&m, [c.x, c.y, c.z]), vec![(idx(1, 1, 2), 1.0)]);
        let w = weights(&m, [0.02 - 1e-12, c.y, c.z]);
        assert_eq!(w.len(), 2);
        assert!((w[0].1 - 0.5).abs() < 1e-9 && (w[1].1 - 0.5).abs() < 1e-9, "{w:?}");
    }

    #[test]
    fn solid_volume_is_conserved_up_to_the_walls() {
        let m = mesh();
        let loc = CellLocator::new(&m);
        let mut s = 7u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // Many near walls and corners, where CFDEM's own model loses volume.
        let x: Vec<[f64; 3]> = (0..400).map(|_| [0.04 * rnd(), 0.03 * rnd().powi(3), 0.05 * rnd()]).collect();
        let r: Vec<f64> = (0..400).map(|_| 2e-4 * (0.5 + rnd())).collect();
        let v = vec![[0.0; 3]; 400];
        let mut cells = vec![None; 400];
        loc.locate_many(&x, &mut cells);
        let model = Trilinear::new(1e-3).unwrap();
        let mut map = SphereCellMap::default();
        let mut out = VoidFractionFields::default();
        let rep = model.compute(&m, &loc, &Spheres { x: &x, v: &v, r: &r, volume_scale: None, id: None }, &cells, &mut map, &mut out).unwrap();
        let solid: f64 = r.iter().map(|r| crate::voidfraction::sphere_volume(*r)).sum();
        let deposited: f64 = out.eps.iter().zip(m.cell_volumes()).map(|(e, v)| (1.0 - e) * v).sum();
        assert_eq!(rep.clamped_cells, 0);
        assert!((deposited - solid).abs() < 1e-12 * solid, "deposited {deposited} vs {solid}");
        assert!(rep.lost_volume.abs() < 1e-15 * solid);
    }
}
