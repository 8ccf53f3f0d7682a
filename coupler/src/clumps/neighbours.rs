// SPDX-License-Identifier: GPL-3.0-or-later
//! How strongly a sphere's clump neighbours crowd it, across and along a flow direction: the
//! input of the multi-sphere W that sees spheres side by side, which the shading fractions
//! cannot (two touching spheres across the flow have a lone sphere's a_sh = a_bs = s = 0 and
//! a_f = 1).
//!
//! For sphere i with neighbours j at centre distance D_ij along the unit vector e_ij, and the
//! unit flow direction u:
//!
//!   n_perp_i = sum_j (d_j / D_ij) (1 - (e_ij . u)^2),   n_par_i = sum_j (d_j / D_ij) (e_ij . u)^2
//!
//! Why this weight: it is the far field of Stokes flow. A sphere of diameter d_j moving at U
//! drags the fluid at distance D along with (3/8)(d_j/D)(I + e e^T) U (Oseen tensor), so a
//! neighbour across the flow shields a sphere in proportion to d_j/D and one in line twice as
//! much; the W form ([`super::drag::NeighbourFactor`]) fits the two weights and how the
//! shielding fades with Re. A touching equal neighbour straight across the flow counts
//! n_perp = 1, one in line n_par = 1; a lone sphere has 0 and 0.
//!
//! Both are quadratic forms of u: n_par_i = u^T M_i u with M_i = sum_j (d_j/D_ij) e_ij e_ij^T,
//! n_perp_i = tr M_i - n_par_i. M_i depends on the template only, so a coupling step gets both
//! exactly for any direction from nine numbers per sphere, without a direction table.
//! Written by hand: a sum of outer products, nothing a library would add.

use nalgebra::{Matrix3, Vector3};

use super::template::ClumpTemplate;

/// Per sphere of a template, M_i = sum_j (d_j / D_ij) e_ij e_ij^T (template frame).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NeighbourTensors {
    pub tensors: Vec<Matrix3<f64>>,
}

impl NeighbourTensors {
    pub fn of(t: &ClumpTemplate) -> NeighbourTensors {
        let centre = |k: usize| Vector3::from(t.spheres[k].x);
        let tensors = (0..t.len())
            .map(|i| {
                let mut m = Matrix3::zeros();
                for j in (0..t.len()).filter(|&j| j != i) {
                    let delta = centre(j) - centre(i);
                    let dist = delta.norm();
                    // Coincident centres (refused by the template's validation as duplicates)
                    // have no direction: such a pair adds nothing rather than a NaN.
                    if dist > 0.0 {
                        let e = delta / dist;
                        m += (2.0 * t.spheres[j].r / dist) * e * e.transpose();
                    }
                }
                m
            })
            .collect();
        NeighbourTensors { tensors }
    }

    /// (n_perp, n_par) of sphere `i` for the unit flow direction `dir` (template frame).
    #[inline]
    pub fn sums(&self, i: usize, dir: &Vector3<f64>) -> (f64, f64) {
        let m = &self.tensors[i];
        let par = dir.dot(&(m * dir));
        // Rounding can leave -1e-17 on one side; the W form raises neither to a power, but a
        // negative crowding has no meaning.
        ((m.trace() - par).max(0.0), par.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clumps::shapes::{generate, Shape};

    fn tensors(shape: Shape) -> NeighbourTensors {
        NeighbourTensors::of(&generate(shape, 0.5, 1.0).unwrap())
    }

    fn close(a: (f64, f64), b: (f64, f64)) -> bool {
        (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12
    }

    #[test]
    fn a_lone_sphere_has_no_neighbours() {
        let n = tensors(Shape::Chain { n: 1 });
        for dir in [Vector3::x(), Vector3::z(), Vector3::new(0.6, 0.0, 0.8)] {
            assert_eq!(n.sums(0, &dir), (0.0, 0.0));
        }
    }

    #[test]
    fn two_touching_spheres_count_one_across_or_along() {
        // chain2 lies along z: d/D = 1 for each sphere's one neighbour.
        let n = tensors(Shape::Chain { n: 2 });
        for i in 0..2 {
            assert!(close(n.sums(i, &Vector3::x()), (1.0, 0.0)), "across {:?}", n.sums(i, &Vector3::x()));
            assert!(close(n.sums(i, &Vector3::z()), (0.0, 1.0)));
            // 45 degrees: (e . u)^2 = 1/2.
            let diag = Vector3::new(1.0, 0.0, 1.0).normalize();
            assert!(close(n.sums(i, &diag), (0.5, 0.5)));
        }
    }

    #[test]
    fn a_square_of_four_counts_its_diagonal_at_one_over_root_two() {
        // 2 x 2 in the xy plane: two touching neighbours at D = d (along x and along y) and the
        // diagonal one at D = sqrt(2) d.
        let n = tensors(Shape::Square);
        let h = 1.0 / 2f64.sqrt();
        for i in 0..4 {
            // Flow normal to the plane: all three across.
            assert!(close(n.sums(i, &Vector3::z()), (2.0 + h, 0.0)), "{:?}", n.sums(i, &Vector3::z()));
            // Flow along x: the x neighbour in line, the y one across, the diagonal half each.
            assert!(close(n.sums(i, &Vector3::x()), (1.0 + 0.5 * h, 1.0 + 0.5 * h)), "{:?}", n.sums(i, &Vector3::x()));
        }
    }

    #[test]
    fn the_sums_add_up_to_the_trace_in_every_direction() {
        let n = tensors(Shape::Hexagon);
        // A ring of six: neighbours at d (two), sqrt(3) d (two), 2 d (one).
        let trace = 2.0 + 2.0 / 3f64.sqrt() + 0.5;
        for dir in [Vector3::x(), Vector3::new(0.3, -0.4, 0.866).normalize()] {
            for i in 0..6 {
                let (p, q) = n.sums(i, &dir);
                assert!((p + q - trace).abs() < 1e-12);
            }
        }
    }
}
