// SPDX-License-Identifier: GPL-3.0-or-later
//! Cell gradients of cell-centred fields by the Gauss theorem, as OpenFOAM's `Gauss linear`:
//!
//!   (grad phi)_c = (1/V_c) sum_f S_f phi_f
//!
//! over the faces of cell c, with S_f pointing out of c, and phi_f the linear interpolate
//! w phi_P + (1 - w) phi_N on internal faces, w = |n.(C_N - C_f)| / (|n.(C_f - C_P)| + |n.(C_N - C_f)|)
//! (OpenFOAM's `surfaceInterpolation::makeWeights`). Boundary faces take the owner value (a
//! zero-gradient boundary): the coupler does not know the fluid's boundary conditions, so cells
//! touching a boundary get a first-order gradient there. Interior cells of a mesh whose faces
//! lie midway between cell centres (structured boxes) reproduce a linear field's gradient exactly.
//!
//! Tensor convention as OpenFOAM: `g[i][j] = d u_j / d x_i`, so `curl u = (g[1][2] - g[2][1],
//! g[2][0] - g[0][2], g[0][1] - g[1][0])` (OpenFOAM's `fvc::curl` = `2 * *skew(fvc::grad(u))`).

use super::PolyMesh;

/// Face interpolation weights of a mesh, computed once and reused for every field.
#[derive(Debug, Clone)]
pub struct GaussGradient {
    /// Owner weight of each internal face.
    weights: Vec<f64>,
}

impl GaussGradient {
    pub fn new(mesh: &PolyMesh) -> GaussGradient {
        let (cf, sf, cc) = (mesh.face_centres(), mesh.face_areas(), mesh.cell_centres());
        let (own, nei) = (mesh.owner(), mesh.neighbour());
        let weights = (0..mesh.n_internal_faces())
            .map(|f| {
                let n = sf[f] / sf[f].norm();
                let d_own = n.dot(&(cf[f] - cc[own[f] as usize])).abs();
                let d_nei = n.dot(&(cc[nei[f] as usize] - cf[f])).abs();
                let sum = d_own + d_nei;
                if sum > 0.0 {
                    d_nei / sum
                } else {
                    0.5
                }
            })
            .collect();
        GaussGradient { weights }
    }

    /// Gradient of a cell vector field, `out[c][i][j] = d u_j / d x_i` (1/s for a velocity).
    /// `u` must have one row per cell.
    pub fn vector_gradient(&self, mesh: &PolyMesh, u: &[[f64; 3]], out: &mut Vec<[[f64; 3]; 3]>) {
        let nc = mesh.n_cells();
        assert_eq!(u.len(), nc, "vector_gradient: field has {} rows, mesh has {nc} cells", u.len());
        out.clear();
        out.resize(nc, [[0.0; 3]; 3]);
        let (sf, own, nei) = (mesh.face_areas(), mesh.owner(), mesh.neighbour());
        let add = |g: &mut [[f64; 3]; 3], s: [f64; 3], uf: [f64; 3], sign: f64| {
            for i in 0..3 {
                for j in 0..3 {
                    g[i][j] += sign * s[i] * uf[j];
                }
            }
        };
        for f in 0..mesh.n_faces() {
            let s = [sf[f].x, sf[f].y, sf[f].z];
            let p = own[f] as usize;
            if f < self.weights.len() {
                let n = nei[f] as usize;
                let w = self.weights[f];
                let uf = [0, 1, 2].map(|k| w * u[p][k] + (1.0 - w) * u[n][k]);
                add(&mut out[p], s, uf, 1.0);
                add(&mut out[n], s, uf, -1.0);
            } else {
                add(&mut out[p], s, u[p], 1.0);
            }
        }
        for (g, v) in out.iter_mut().zip(mesh.cell_volumes()) {
            for row in g.iter_mut() {
                for x in row.iter_mut() {
                    *x /= v;
                }
            }
        }
    }

    /// Cell `c`'s entry of [`vector_gradient`](Self::vector_gradient), bit for bit (its faces
    /// are summed in the same order, face index): for the few cells a step needs when spheres
    /// fill only part of the mesh.
    pub fn cell_vector_gradient(&self, mesh: &PolyMesh, u: &[[f64; 3]], c: usize) -> [[f64; 3]; 3] {
        let (sf, own, nei) = (mesh.face_areas(), mesh.owner(), mesh.neighbour());
        let mut g = [[0.0; 3]; 3];
        for &f in mesh.cell_faces(c) {
            let f = f as usize;
            let s = [sf[f].x, sf[f].y, sf[f].z];
            let p = own[f] as usize;
            let (uf, sign) = if f < self.weights.len() {
                let n = nei[f] as usize;
                let w = self.weights[f];
                ([0, 1, 2].map(|k| w * u[p][k] + (1.0 - w) * u[n][k]), if p == c { 1.0 } else { -1.0 })
            } else {
                (u[p], 1.0)
            };
            for i in 0..3 {
                for j in 0..3 {
                    g[i][j] += sign * s[i] * uf[j];
                }
            }
        }
        let v = mesh.cell_volumes()[c];
        for row in g.iter_mut() {
            for x in row.iter_mut() {
                *x /= v;
            }
        }
        g
    }

    /// Curl of a cell vector field (the vorticity for a velocity field), using `scratch` for the
    /// gradient.
    pub fn curl(&self, mesh: &PolyMesh, u: &[[f64; 3]], scratch: &mut Vec<[[f64; 3]; 3]>, out: &mut Vec<[f64; 3]>) {
        self.vector_gradient(mesh, u, scratch);
        out.clear();
        out.extend(scratch.iter().map(curl_of));
    }
}

/// Curl from a gradient tensor `g[i][j] = d u_j / d x_i`.
pub fn curl_of(g: &[[f64; 3]; 3]) -> [f64; 3] {
    [g[1][2] - g[2][1], g[2][0] - g[0][2], g[0][1] - g[1][0]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Vec3;

    fn boxed() -> PolyMesh {
        PolyMesh::structured_box(Vec3::new(-0.1, 0.2, 0.0), Vec3::new(0.6, 0.5, 0.4), [6, 5, 4]).unwrap()
    }

    /// One cell's gradient is the whole field's entry, bit for bit, on a graded mesh too.
    #[test]
    fn one_cell_gradient_is_the_fields_entry() {
        let box_mesh = boxed();
        let graded = box_mesh.with_points_mapped(|p| Vec3::new(p.x + 0.3 * p.y * p.y, p.y * (1.0 + 0.5 * p.z), p.z + 0.1 * p.x)).unwrap();
        for mesh in [&box_mesh, &graded] {
            let u: Vec<[f64; 3]> = mesh.cell_centres().iter().map(|c| [c.x.sin() + c.y * c.z, c.y.cos() * c.x, 2.0 * c.z - c.x * c.y]).collect();
            let g = GaussGradient::new(mesh);
            let mut all = vec![];
            g.vector_gradient(mesh, &u, &mut all);
            for (c, want) in all.iter().enumerate() {
                assert_eq!(&g.cell_vector_gradient(mesh, &u, c), want, "cell {c}");
            }
        }
    }

    /// Cells none of whose faces is a boundary face.
    fn interior(mesh: &PolyMesh) -> Vec<usize> {
        let ni = mesh.n_internal_faces() as u32;
        (0..mesh.n_cells()).filter(|&c| mesh.cell_faces(c).iter().all(|&f| f < ni)).collect()
    }

    #[test]
    fn linear_field_has_exact_gradient_in_interior_cells() {
        let mesh = boxed();
        // u_j = a_j + sum_i A[i][j] x_i, so grad u = A.
        let a = [0.3, -1.0, 2.0];
        let big_a = [[1.5, -2.0, 0.25], [3.0, 0.5, -4.0], [-0.75, 7.0, 1.0]];
        let u: Vec<[f64; 3]> = mesh
            .cell_centres()
            .iter()
            .map(|c| [0, 1, 2].map(|j| a[j] + big_a[0][j] * c.x + big_a[1][j] * c.y + big_a[2][j] * c.z))
            .collect();
        let g = GaussGradient::new(&mesh);
        let mut grad = vec![];
        g.vector_gradient(&mesh, &u, &mut grad);
        let inner = interior(&mesh);
        assert_eq!(inner.len(), 4 * 3 * 2);
        for &c in &inner {
            for i in 0..3 {
                for j in 0..3 {
                    assert!((grad[c][i][j] - big_a[i][j]).abs() < 1e-10, "cell {c} [{i}][{j}]: {} vs {}", grad[c][i][j], big_a[i][j]);
                }
            }
        }
        // A uniform field has zero gradient everywhere, boundary cells included.
        let uniform = vec![[1.0, 2.0, 3.0]; mesh.n_cells()];
        g.vector_gradient(&mesh, &uniform, &mut grad);
        assert!(grad.iter().flatten().flatten().all(|x| x.abs() < 1e-10));
    }

    #[test]
    fn rigid_rotation_has_curl_twice_the_angular_velocity() {
        let mesh = boxed();
        let omega = [0.7, -1.3, 2.1];
        let origin = Vec3::new(0.2, 0.4, 0.1);
        let u: Vec<[f64; 3]> = mesh
            .cell_centres()
            .iter()
            .map(|c| {
                let r = c - origin;
                let w = Vec3::new(omega[0], omega[1], omega[2]);
                let v = w.cross(&r);
                [v.x, v.y, v.z]
            })
            .collect();
        let g = GaussGradient::new(&mesh);
        let (mut scratch, mut curl) = (vec![], vec![]);
        g.curl(&mesh, &u, &mut scratch, &mut curl);
        for &c in &interior(&mesh) {
            for k in 0..3 {
                assert!((curl[c][k] - 2.0 * omega[k]).abs() < 1e-10, "cell {c} component {k}: {}", curl[c][k]);
            }
        }
    }
}
