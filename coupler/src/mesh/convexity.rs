// SPDX-License-Identifier: GPL-3.0-or-later
//! Whether the mesh's domain is convex: then a point beyond one of its boundary face planes (by
//! more than what warping and rounding allow) is outside the mesh, and the locator need not
//! search for a cell (the search near walls, where the divided model's satellite points leave
//! the domain, cost more than the rest of the void fraction on ErgunTestMPI's cylinder).
//!
//! Test: the boundary is one connected surface, and around every boundary vertex the faces that
//! meet there lie behind each other's planes (local convexity at every edge and vertex). A
//! closed connected set that is locally convex is convex (Tietze-Nakajima), so no global
//! all-faces-against-all-points test is needed: the cost is linear in the boundary faces.

use super::PolyMesh;

/// True when the domain is convex, its boundary faces' vertices at most `rel_eps` (relative to
/// each face's size, sqrt of its area) beyond the planes of the faces around them.
pub fn is_convex(mesh: &PolyMesh, rel_eps: f64) -> bool {
    let boundary = mesh.n_internal_faces()..mesh.n_faces();
    if boundary.is_empty() {
        return false;
    }
    let points = mesh.points();
    // Boundary faces around each point (CSR).
    let mut count = vec![0u32; points.len() + 1];
    for f in boundary.clone() {
        for &v in mesh.face(f) {
            count[v as usize + 1] += 1;
        }
    }
    for i in 1..count.len() {
        count[i] += count[i - 1];
    }
    let mut fill = count.clone();
    let mut around = vec![0u32; count[points.len()] as usize];
    for f in boundary.clone() {
        for &v in mesh.face(f) {
            around[fill[v as usize] as usize] = f as u32;
            fill[v as usize] += 1;
        }
    }
    let faces_at = |v: u32| &around[count[v as usize] as usize..count[v as usize + 1] as usize];
    let mut parent: Vec<u32> = (0..mesh.n_faces() as u32).collect();
    for f in boundary.clone() {
        let area = mesh.face_areas()[f];
        let mag = area.norm();
        if mag == 0.0 {
            return false;
        }
        // Outward: a boundary face's area vector points out of its owner, out of the domain.
        let n = area / mag;
        let d = n.dot(&mesh.face_centres()[f]);
        let eps = rel_eps * mag.sqrt();
        for &v in mesh.face(f) {
            for &g in faces_at(v) {
                union(&mut parent, f as u32, g);
                if mesh.face(g as usize).iter().any(|&w| n.dot(&points[w as usize]) - d > eps) {
                    return false;
                }
            }
        }
    }
    let root = find(&mut parent, boundary.start as u32);
    boundary.into_iter().all(|f| find(&mut parent, f as u32) == root)
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra as usize] = rb;
    }
}

#[cfg(test)]
mod tests {
    use super::is_convex;
    use crate::mesh::{PolyMesh, Vec3};

    fn fixture(name: &str) -> PolyMesh {
        PolyMesh::read_case(&std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/mesh").join(name)).unwrap()
    }

    #[test]
    fn a_box_is_convex_an_l_shape_is_not() {
        let b = PolyMesh::structured_box(Vec3::zeros(), Vec3::new(0.01, 0.02, 0.01), [4, 8, 4]).unwrap();
        assert!(is_convex(&b, 1e-4));
        assert!(!is_convex(&fixture("lshape_ascii"), 1e-4));
    }
}
