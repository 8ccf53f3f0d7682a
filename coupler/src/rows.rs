// SPDX-License-Identifier: GPL-3.0-or-later
//! This step's rows matched to the last step's by sphere id.
//!
//! A row index does not name a sphere from one coupling step to the next: LIGGGHTS re-sorts its
//! atoms in space (every 1000 steps by default: every 20th coupling step of ErgunTestMPI),
//! and atoms migrate between MPI ranks. What is remembered per row (the cell hints, the
//! void-fraction entries kept for reuse) is looked up through a [`RowMatch`]; a row whose
//! sphere is new, or whose id is unusable, has no previous row.

/// Largest id matched: LIGGGHTS' `atom_modify map array` holds an array of that size too, so a
/// real run stays far below; a larger id (corrupt data) is simply not matched.
const MAX_ID: i32 = 1 << 28;

/// Marks "no row" in the id table.
const NONE: u32 = u32::MAX;

#[derive(Debug, Default, Clone)]
pub struct RowMatch {
    /// The ids of the last update's rows (empty when it had none).
    ids: Vec<i32>,
    /// Rows at the last update.
    len: usize,
    /// Per row of the last update, its previous row; empty when the order did not change.
    from: Vec<u32>,
    /// With the order unchanged, the rows the step before had (row i < this was row i).
    kept: usize,
    /// Id -> row of the step before (scratch, kept to avoid an allocation per reordering).
    row_of_id: Vec<u32>,
}

impl RowMatch {
    /// Matches the rows of this step (`n`, with their sphere `ids`) to the last call's. Without
    /// ids, rows keep their index (row i was row i).
    pub fn update(&mut self, ids: Option<&[i32]>, n: usize) {
        let last_len = std::mem::replace(&mut self.len, n);
        self.from.clear();
        let Some(ids) = ids.filter(|ids| ids.len() == n) else {
            self.kept = last_len;
            self.ids.clear();
            return;
        };
        if ids == self.ids.as_slice() {
            self.kept = last_len;
            return;
        }
        let valid = |id: i32| (0..MAX_ID).contains(&id);
        let max = self.ids.iter().copied().filter(|&id| valid(id)).max();
        self.row_of_id.clear();
        self.row_of_id.resize(max.map_or(0, |m| m as usize + 1), NONE);
        for (row, &id) in self.ids.iter().enumerate() {
            if valid(id) {
                self.row_of_id[id as usize] = row as u32;
            }
        }
        let table = &self.row_of_id;
        self.from.extend(ids.iter().map(|&id| if valid(id) { table.get(id as usize).copied().unwrap_or(NONE) } else { NONE }));
        self.ids.clear();
        self.ids.extend_from_slice(ids);
    }

    /// The last step's row of this step's row `i`, if the sphere was there.
    #[inline]
    pub fn previous(&self, i: usize) -> Option<usize> {
        if self.from.is_empty() {
            return (i < self.kept).then_some(i);
        }
        self.from.get(i).copied().filter(|&j| j != NONE).map(|j| j as usize)
    }

    /// This step's rows' values from `last` (the previous step's, per row); `fill` for a row
    /// with no previous row.
    pub fn carry<T: Copy>(&self, last: &[T], fill: T, out: &mut Vec<T>) {
        out.clear();
        out.extend((0..self.len).map(|i| self.previous(i).and_then(|j| last.get(j).copied()).unwrap_or(fill)));
    }

    /// Whether some row holds another sphere than at the last step.
    pub fn reordered(&self) -> bool {
        !self.from.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_matched_by_id_across_a_reordering() {
        let mut m = RowMatch::default();
        m.update(Some(&[1, 2, 3, 4]), 4);
        // First step: nothing before.
        assert!((0..4).all(|i| m.previous(i).is_none()));
        m.update(Some(&[1, 2, 3, 4]), 4);
        assert!(!m.reordered());
        assert_eq!((0..4).map(|i| m.previous(i)).collect::<Vec<_>>(), [Some(0), Some(1), Some(2), Some(3)]);
        // Re-sorted, one sphere gone (2) and one new (9).
        m.update(Some(&[4, 9, 1, 3]), 4);
        assert!(m.reordered());
        assert_eq!((0..4).map(|i| m.previous(i)).collect::<Vec<_>>(), [Some(3), None, Some(0), Some(2)]);
        let mut out = vec![];
        m.carry(&[10, 20, 30, 40], 0, &mut out);
        assert_eq!(out, [40, 0, 10, 30]);
        // Unusable ids are not matched.
        m.update(Some(&[-1, 4, MAX_ID]), 3);
        assert_eq!((0..3).map(|i| m.previous(i)).collect::<Vec<_>>(), [None, Some(0), None]);
    }

    #[test]
    fn without_ids_a_row_keeps_its_index() {
        let mut m = RowMatch::default();
        m.update(None, 3);
        m.update(None, 5);
        assert_eq!((0..5).map(|i| m.previous(i)).collect::<Vec<_>>(), [Some(0), Some(1), Some(2), None, None]);
        m.update(None, 2);
        assert_eq!((0..2).map(|i| m.previous(i)).collect::<Vec<_>>(), [Some(0), Some(1)]);
    }
}
