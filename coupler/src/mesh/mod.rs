// SPDX-License-Identifier: GPL-3.0-or-later
//! The fluid mesh: an OpenFOAM polyMesh read from disk, its geometry computed exactly as
//! OpenFOAM's `primitiveMesh` does (so cell volumes agree with the solver's to round-off), and a
//! fast cell locator.
//!
//! Connectivity is stored CSR-style (offsets + flat labels, `u32`) to keep it compact and
//! allocation-free to traverse.

mod convexity;
mod decomposition;
mod foamfile;
mod geometry;
pub mod gradient;
pub mod locator;
mod polymesh;

use std::path::PathBuf;

pub use decomposition::CellDecomposition;
pub use geometry::Aabb;
pub use gradient::GaussGradient;
pub use locator::{CellLocator, LocatorOptions};

/// 3-vector used for mesh geometry.
pub type Vec3 = nalgebra::Vector3<f64>;

/// Everything that can go wrong reading or assembling a mesh. Each variant names the file or
/// directory concerned.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: parse error near byte {offset}: {msg}")]
    Parse {
        path: PathBuf,
        offset: usize,
        msg: String,
    },
    #[error("{path}: unsupported {what}")]
    Unsupported { path: PathBuf, what: String },
    #[error("inconsistent polyMesh in {dir}: {msg}")]
    Inconsistent { dir: PathBuf, msg: String },
}

/// A boundary patch: a contiguous range of boundary faces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Patch {
    pub name: String,
    /// OpenFOAM patch type word (`wall`, `patch`, `empty`, ...).
    pub kind: String,
    pub start_face: usize,
    pub n_faces: usize,
}

impl Patch {
    pub fn faces(&self) -> std::ops::Range<usize> {
        self.start_face..self.start_face + self.n_faces
    }
}

/// A polyhedral mesh with OpenFOAM addressing and geometry.
#[derive(Debug, Clone)]
pub struct PolyMesh {
    points: Vec<Vec3>,
    face_offsets: Vec<u32>,
    face_labels: Vec<u32>,
    owner: Vec<u32>,
    neighbour: Vec<u32>,
    patches: Vec<Patch>,
    n_cells: usize,
    cell_face_offsets: Vec<u32>,
    cell_face_labels: Vec<u32>,
    face_centres: Vec<Vec3>,
    face_areas: Vec<Vec3>,
    cell_centres: Vec<Vec3>,
    cell_volumes: Vec<f64>,
    bounds: Aabb,
}

impl PolyMesh {
    /// Assembles a mesh from raw OpenFOAM addressing (faces as CSR offsets/labels), checks it and
    /// computes the geometry. `neighbour.len()` is the number of internal faces.
    pub fn from_parts(
        points: Vec<Vec3>,
        face_offsets: Vec<u32>,
        face_labels: Vec<u32>,
        owner: Vec<u32>,
        neighbour: Vec<u32>,
        patches: Vec<Patch>,
    ) -> Result<PolyMesh, MeshError> {
        let bad = |msg: String| MeshError::Inconsistent {
            dir: PathBuf::new(),
            msg,
        };
        let n_faces = face_offsets.len().saturating_sub(1);
        if face_offsets.first() != Some(&0)
            || face_offsets.last().map(|&o| o as usize) != Some(face_labels.len())
        {
            return Err(bad("face offsets do not index the face labels".into()));
        }
        if owner.len() != n_faces {
            return Err(bad(format!(
                "owner has {} entries but there are {n_faces} faces",
                owner.len()
            )));
        }
        if neighbour.len() > n_faces {
            return Err(bad(format!(
                "neighbour has {} entries, more than the {n_faces} faces",
                neighbour.len()
            )));
        }
        if let Some(&l) = face_labels.iter().find(|&&l| l as usize >= points.len()) {
            return Err(bad(format!(
                "face refers to point {l} but there are {} points",
                points.len()
            )));
        }
        if let Some(w) = face_offsets.windows(2).position(|w| w[1] < w[0] + 3) {
            return Err(bad(format!("face {w} has fewer than 3 points")));
        }
        let n_cells = owner
            .iter()
            .chain(neighbour.iter())
            .map(|&c| c as usize + 1)
            .max()
            .unwrap_or(0);
        let n_internal = neighbour.len();
        let mut next = n_internal;
        for p in &patches {
            if p.start_face != next {
                return Err(bad(format!(
                    "patch '{}' starts at face {} but the previous range ends at {next}",
                    p.name, p.start_face
                )));
            }
            next += p.n_faces;
        }
        if next != n_faces {
            return Err(bad(format!(
                "patches cover faces up to {next} but there are {n_faces} faces"
            )));
        }
        if n_cells == 0 {
            return Err(bad("mesh has no cells".into()));
        }
        let (cell_face_offsets, cell_face_labels) =
            geometry::cell_faces(n_cells, &owner, &neighbour);
        let (face_centres, face_areas) =
            geometry::face_centres_and_areas(&points, &face_offsets, &face_labels);
        let (cell_centres, cell_volumes) = geometry::cell_centres_and_volumes(
            n_cells,
            &owner,
            &neighbour,
            &face_centres,
            &face_areas,
        );
        if let Some(c) = cell_volumes.iter().position(|&v| v.is_nan() || v <= 0.0) {
            return Err(bad(format!(
                "cell {c} has non-positive volume {}",
                cell_volumes[c]
            )));
        }
        let bounds = Aabb::of_points(&points);
        Ok(PolyMesh {
            points,
            face_offsets,
            face_labels,
            owner,
            neighbour,
            patches,
            n_cells,
            cell_face_offsets,
            cell_face_labels,
            face_centres,
            face_areas,
            cell_centres,
            cell_volumes,
            bounds,
        })
    }

    pub fn n_cells(&self) -> usize {
        self.n_cells
    }
    pub fn n_faces(&self) -> usize {
        self.owner.len()
    }
    pub fn n_internal_faces(&self) -> usize {
        self.neighbour.len()
    }
    pub fn points(&self) -> &[Vec3] {
        &self.points
    }
    /// Point labels of face `f` (OpenFOAM ordering: normal by the right-hand rule points out of
    /// the owner).
    pub fn face(&self, f: usize) -> &[u32] {
        &self.face_labels[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }
    pub fn owner(&self) -> &[u32] {
        &self.owner
    }
    pub fn neighbour(&self) -> &[u32] {
        &self.neighbour
    }
    pub fn patches(&self) -> &[Patch] {
        &self.patches
    }
    pub fn patch(&self, name: &str) -> Option<&Patch> {
        self.patches.iter().find(|p| p.name == name)
    }
    /// Faces of cell `c`, in increasing face index.
    pub fn cell_faces(&self, c: usize) -> &[u32] {
        &self.cell_face_labels
            [self.cell_face_offsets[c] as usize..self.cell_face_offsets[c + 1] as usize]
    }
    pub fn face_centres(&self) -> &[Vec3] {
        &self.face_centres
    }
    /// Face area vectors (|S_f| = area, direction out of the owner).
    pub fn face_areas(&self) -> &[Vec3] {
        &self.face_areas
    }
    pub fn cell_centres(&self) -> &[Vec3] {
        &self.cell_centres
    }
    pub fn cell_volumes(&self) -> &[f64] {
        &self.cell_volumes
    }
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// A structured box of `n[0] x n[1] x n[2]` hexahedra, cells numbered x fastest like
    /// blockMesh, internal faces upper-triangular ordered, one patch `walls`. For tests and
    /// benchmarks that must not depend on OpenFOAM being installed.
    pub fn structured_box(origin: Vec3, size: Vec3, n: [usize; 3]) -> Result<PolyMesh, MeshError> {
        geometry::structured_box(origin, size, n)
    }

    /// The same connectivity with every point moved by `f` (graded, tapered test meshes).
    pub fn with_points_mapped(&self, f: impl Fn(Vec3) -> Vec3) -> Result<PolyMesh, MeshError> {
        let (mut offsets, mut labels) = (vec![0u32], vec![]);
        for face in 0..self.n_faces() {
            labels.extend_from_slice(self.face(face));
            offsets.push(labels.len() as u32);
        }
        let points = self.points().iter().map(|p| f(*p)).collect();
        PolyMesh::from_parts(points, offsets, labels, self.owner().to_vec(), self.neighbour().to_vec(), self.patches().to_vec())
    }
}

/// Reads the `internalField` of an OpenFOAM volScalarField or volVectorField file (ascii or
/// binary, nonuniform lists). Used to compare against OpenFOAM's own output.
pub mod field {
    use super::foamfile::FoamFile;
    use super::{MeshError, Vec3};
    use std::path::Path;

    fn open_internal(path: &Path) -> Result<FoamFile, MeshError> {
        let mut f = FoamFile::open(path)?;
        f.seek_word("internalField")?;
        f.seek_word("nonuniform")?;
        f.token(); // List<scalar> / List<vector>
        Ok(f)
    }

    pub fn read_internal_scalar(path: &Path) -> Result<Vec<f64>, MeshError> {
        open_internal(path)?.read_scalar_list()
    }

    pub fn read_internal_vector(path: &Path) -> Result<Vec<Vec3>, MeshError> {
        open_internal(path)?.read_vector_list()
    }

    /// The `value` list of patch `patch` in the boundaryField of a vector field.
    pub fn read_patch_vector(path: &Path, patch: &str) -> Result<Vec<Vec3>, MeshError> {
        let mut f = FoamFile::open(path)?;
        f.seek_word("boundaryField")?;
        f.seek_word(patch)?;
        f.seek_word("value")?;
        f.seek_word("nonuniform")?;
        f.token();
        f.read_vector_list()
    }
}

#[cfg(test)]
mod tests;
