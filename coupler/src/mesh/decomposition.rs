// SPDX-License-Identifier: GPL-3.0-or-later
//! How decomposePar split the mesh: each subdomain's `cellProcAddressing`, the global cell of
//! every local cell, read from `processor<r>/constant/polyMesh`.

use std::path::Path;

use super::foamfile::FoamFile;
use super::MeshError;

/// The global cell of each local cell, per subdomain (rank order).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CellDecomposition {
    ranks: Vec<Vec<u32>>,
}

impl CellDecomposition {
    /// Reads the addressing of `ranks` subdomains of the case in `case_dir` and checks that they
    /// cover the `n_cells` cells of the serial mesh exactly once (a decomposition of another
    /// mesh, or a stale one, is refused naming the subdomain).
    pub fn read(case_dir: &Path, ranks: usize, n_cells: usize) -> Result<CellDecomposition, MeshError> {
        let mut all = Vec::with_capacity(ranks);
        for r in 0..ranks {
            let path = case_dir.join(format!("processor{r}/constant/polyMesh/cellProcAddressing"));
            all.push(FoamFile::open(&path)?.read_label_list()?);
        }
        Self::from_lists(all, n_cells).map_err(|msg| MeshError::Inconsistent { dir: case_dir.to_path_buf(), msg })
    }

    /// As [`CellDecomposition::read`] from lists in memory.
    pub fn from_lists(ranks: Vec<Vec<u32>>, n_cells: usize) -> Result<CellDecomposition, String> {
        let mut seen = vec![false; n_cells];
        for (r, cells) in ranks.iter().enumerate() {
            for &g in cells {
                let g = g as usize;
                if g >= n_cells {
                    return Err(format!("processor{r}'s cellProcAddressing names cell {g}, but the mesh has {n_cells} cells: decomposed from another mesh?"));
                }
                if std::mem::replace(&mut seen[g], true) {
                    return Err(format!("cell {g} belongs to more than one subdomain (again in processor{r}'s cellProcAddressing)"));
                }
            }
        }
        if let Some(g) = seen.iter().position(|s| !s) {
            let missing = seen.iter().filter(|s| !**s).count();
            return Err(format!("{missing} of {n_cells} cells (the first: {g}) belong to no subdomain of {}: decomposed from another mesh?", ranks.len()));
        }
        Ok(CellDecomposition { ranks })
    }

    pub fn ranks(&self) -> usize {
        self.ranks.len()
    }

    /// Rank `r`'s local cells, each as its global cell.
    pub fn cells_of(&self, r: usize) -> &[u32] {
        &self.ranks[r]
    }

    pub fn local_counts(&self) -> Vec<usize> {
        self.ranks.iter().map(Vec::len).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::CellDecomposition;

    #[test]
    fn a_cover_of_every_cell_once_is_accepted_and_anything_else_refused() {
        let d = CellDecomposition::from_lists(vec![vec![0, 2], vec![3, 1]], 4).unwrap();
        assert_eq!(d.local_counts(), vec![2, 2]);
        assert_eq!(d.cells_of(1), &[3, 1]);
        let e = CellDecomposition::from_lists(vec![vec![0, 2], vec![2, 1, 3]], 4).unwrap_err();
        assert!(e.contains("cell 2 belongs to more than one"), "{e}");
        let e = CellDecomposition::from_lists(vec![vec![0], vec![1]], 4).unwrap_err();
        assert!(e.contains("2 of 4 cells") && e.contains("first: 2"), "{e}");
        let e = CellDecomposition::from_lists(vec![vec![0, 7]], 4).unwrap_err();
        assert!(e.contains("cell 7") && e.contains("4 cells"), "{e}");
    }
}
