// SPDX-License-Identifier: GPL-3.0-or-later
//! Shared machinery of the point-sampling void fraction models ("divided", "bigParticle"): a
//! sphere is represented by a fixed set of sample points, each standing for the same share of
//! its volume; every point is located (walking from the centre cell) and each cell receives the
//! share of the points that fall in it.
//!
//! Rules, common to both models:
//! - a sphere whose centre is outside the mesh gets no cells (lost, as for "centre");
//! - a sample point outside the mesh gives its share to the centre cell (CFDEM
//!   dividedVoidFraction behaviour: the volume is conserved, never dropped at walls);
//! - fast path: when the ball of the outermost point lies inside every face plane of the centre
//!   cell, all points are in that cell (the locator's containment test uses the same planes), so
//!   the sphere goes there whole without locating anything; otherwise each point is tested only
//!   against the few planes that ball reaches (`CellLocator::ball_planes`), walking on only when
//!   it is outside one. The result is identical to the per-point path.
//! - reuse: a sphere that has moved less than its *slack* since its points were last located
//!   (its radius and centre cell unchanged) keeps its cells and weights: every point is then
//!   still deep enough inside the cell it was found in that no other cell's planes contain it
//!   (`CellLocator::slack`), or, on a convex domain, still far enough beyond the boundary face it
//!   was beyond to be outside. Its slack is the smallest of its points', taken when they were
//!   located; the reference position stays that one, so small moves do not add up unseen. On
//!   meshes with warped faces or concave cells nothing is reused. In a packed or slowly moving
//!   bed most spheres are reused and the step is then a copy. The result is identical to
//!   locating every point. A sphere is followed by its id (`Spheres::id`, [`RowMatch`]) when
//!   the DEM reorders its rows (LIGGGHTS' spatial sort, MPI migration); the geometric test
//!   alone decides whether remembered entries hold, so a wrong match only costs a locate.

use super::{SphereCellMap, Spheres, VoidFractionError, VoidFractionModel};
use crate::mesh::{CellLocator, PolyMesh};
use crate::rows::RowMatch;
use std::sync::Mutex;

/// Adds `count` (a number of sample points) to `cell` for the sphere being built in `map`,
/// merging with an entry already made for that cell.
#[inline]
fn add_count(map: &mut SphereCellMap, cell: usize, count: f64) {
    let start = *map.offsets.last().unwrap_or(&0) as usize;
    let cell = cell as u32;
    // The most recent entry is the most likely match (consecutive points are neighbours).
    for k in (start..map.cells.len()).rev() {
        if map.cells[k] == cell {
            map.weights[k] += count;
            return;
        }
    }
    map.push(cell as usize, count);
}

/// Where each row's cells and weights were last computed, for reuse at the next step.
#[derive(Debug, Default)]
pub(super) struct LastStep {
    /// The previous step's map (swapped with the caller's at each step: no copy, no allocation).
    map: SphereCellMap,
    /// Per row of the previous step: the centre, radius and slack at which its entries were
    /// computed, and its centre cell then (points outside the mesh went there).
    rows: RowState,
    /// The same for this step's rows, being written (swapped with `rows` after each step).
    next: RowState,
    /// This step's rows -> the previous step's, by sphere id.
    order: RowMatch,
    /// Rows reused in the last step.
    reused: usize,
    /// The locator the rows were located with ([`CellLocator::id`]).
    locator: Option<u64>,
    /// One per worker when the rows are split between threads (kept: no allocation per step).
    parts: Vec<Part>,
}

/// Per row: slack NEG_INFINITY: not reusable (new row, centre outside the mesh, a point
/// outside the mesh).
#[derive(Debug, Default)]
struct RowState {
    x: Vec<[f64; 3]>,
    r: Vec<f64>,
    slack: Vec<f64>,
    cell: Vec<u32>,
}

/// A contiguous range of `RowState`'s rows, owned by one worker.
struct RowsMut<'a> {
    x: &'a mut [[f64; 3]],
    r: &'a mut [f64],
    slack: &'a mut [f64],
    cell: &'a mut [u32],
}

impl RowState {
    fn resize(&mut self, n: usize) {
        self.x.resize(n, [0.0; 3]);
        self.r.resize(n, 0.0);
        self.slack.resize(n, f64::NEG_INFINITY);
        self.cell.resize(n, u32::MAX);
    }

    fn view(&mut self) -> RowsMut<'_> {
        RowsMut { x: &mut self.x, r: &mut self.r, slack: &mut self.slack, cell: &mut self.cell }
    }
}

/// What the previous step left: its map and row states, and which of its rows each of this
/// step's rows was.
struct Previous<'a> {
    map: &'a SphereCellMap,
    rows: &'a RowState,
    order: &'a RowMatch,
}

impl Previous<'_> {
    /// The previous row of row `i` and its entries, if the sphere (`p`, `r`) may reuse them.
    #[inline]
    fn reusable(&self, i: usize, p: [f64; 3], r: f64, centre_cell: Option<usize>) -> Option<(usize, &[u32], &[f64])> {
        let j = self.order.previous(i)?;
        let rows = self.rows;
        if j >= self.map.n_spheres() || j >= rows.r.len() || rows.r[j] != r || centre_cell != Some(rows.cell[j] as usize) {
            return None;
        }
        let x = rows.x[j];
        let d = [p[0] - x[0], p[1] - x[1], p[2] - x[2]];
        // False for a negative or NaN slack.
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < rows.slack[j] {
            let (cells, weights) = self.map.sphere(j);
            Some((j, cells, weights))
        } else {
            None
        }
    }
}

impl<'a> RowsMut<'a> {
    fn split_at(self, k: usize) -> (RowsMut<'a>, RowsMut<'a>) {
        let (xa, xb) = self.x.split_at_mut(k);
        let (ra, rb) = self.r.split_at_mut(k);
        let (sa, sb) = self.slack.split_at_mut(k);
        let (ca, cb) = self.cell.split_at_mut(k);
        (RowsMut { x: xa, r: ra, slack: sa, cell: ca }, RowsMut { x: xb, r: rb, slack: sb, cell: cb })
    }

    #[inline]
    fn record(&mut self, j: usize, p: [f64; 3], r: f64, centre_cell: Option<usize>, slack: f64) {
        self.cell[j] = centre_cell.map_or(u32::MAX, |c| c as u32);
        self.x[j] = p;
        self.r[j] = r;
        self.slack[j] = slack;
    }

    /// Row `j` (local) keeps what `prev`'s row `from` recorded.
    #[inline]
    fn keep(&mut self, j: usize, prev: &RowState, from: usize) {
        self.cell[j] = prev.cell[from];
        self.x[j] = prev.x[from];
        self.r[j] = prev.r[from];
        self.slack[j] = prev.slack[from];
    }
}

/// One worker's output: its rows' entries and its plane buffer.
#[derive(Debug, Default)]
struct Part {
    map: SphereCellMap,
    planes: Vec<u32>,
}

/// Rows per part below which splitting costs more than it saves (a reused row is ~50 ns, a
/// located one ~1 us; handing out a part ~1 us, waking a worker ~10-50 us).
const MIN_ROWS_PER_PART: usize = 1024;

/// Parts per thread: a moving region of the bed (a spout, the top of a bed) makes some rows
/// 20x dearer than others, so equal halves leave one thread waiting for the other; smaller
/// parts are taken by whichever thread is free (ErgunTestMPI on 2 threads: 948 against 609
/// profile samples in the two halves).
const PARTS_PER_THREAD: usize = 4;

/// What every row's computation reads.
struct Inputs<'a> {
    locator: &'a CellLocator,
    spheres: &'a Spheres<'a>,
    centre_cells: &'a [Option<usize>],
    offsets: &'a [[f64; 3]],
    max_offset: f64,
    fast_path: bool,
}

/// Fills `map` for all spheres from unit-ball sample `offsets` (all of equal volume share);
/// `max_offset` is the largest |offset|. `fast_path` = false forces per-point location (tests).
/// With `last`, rows that have not moved out of their slack keep their entries (fast path
/// only), and the rows are split between rayon's threads when there are enough (each sphere's
/// entries are its own: the same map whatever the split).
#[allow(clippy::too_many_arguments)]
pub(super) fn distribute_points(
    locator: &CellLocator,
    spheres: &Spheres<'_>,
    centre_cells: &[Option<usize>],
    offsets: &[[f64; 3]],
    max_offset: f64,
    fast_path: bool,
    last: Option<&mut LastStep>,
    map: &mut SphereCellMap,
) {
    let ns = centre_cells.len().min(spheres.len());
    let inputs = Inputs { locator, spheres, centre_cells, offsets, max_offset, fast_path };
    let Some(l) = last else {
        let mut planes = Vec::with_capacity(32);
        map.clear();
        distribute_rows(&inputs, 0..ns, None, &mut planes, map);
        return;
    };
    if l.locator != Some(locator.id()) {
        // Another mesh (or locator): nothing located with the last one holds here.
        *l = LastStep { locator: Some(locator.id()), ..LastStep::default() };
    }
    // The previous map and row states are read while the new ones are written into the other
    // buffers.
    std::mem::swap(map, &mut l.map);
    l.order.update(spheres.id, ns);
    l.next.resize(ns);
    let workers = match rayon::current_num_threads() {
        1 => 1,
        t => (t * PARTS_PER_THREAD).min(ns / MIN_ROWS_PER_PART).max(1),
    };
    l.parts.resize_with(workers, Part::default);
    let prev = Previous { map: &l.map, rows: &l.rows, order: &l.order };
    let rows = l.next.view();
    if workers == 1 {
        map.clear();
        l.reused = distribute_rows(&inputs, 0..ns, Some((&prev, rows)), &mut l.parts[0].planes, map);
    } else {
        l.reused = split_rows(&inputs, 0..ns, &prev, rows, &mut l.parts);
        map.clear();
        for part in &l.parts {
            map.append(&part.map);
        }
    }
    std::mem::swap(&mut l.rows, &mut l.next);
}

/// Rows `range` split evenly over `parts` (one rayon task each); returns the rows reused.
fn split_rows(inputs: &Inputs<'_>, range: std::ops::Range<usize>, prev: &Previous<'_>, rows: RowsMut<'_>, parts: &mut [Part]) -> usize {
    if let [part] = parts {
        part.map.clear();
        return distribute_rows(inputs, range, Some((prev, rows)), &mut part.planes, &mut part.map);
    }
    let half = parts.len() / 2;
    let mid = range.start + range.len() * half / parts.len();
    let (ra, rb) = rows.split_at(mid - range.start);
    let (pa, pb) = parts.split_at_mut(half);
    let (a, b) = rayon::join(|| split_rows(inputs, range.start..mid, prev, ra, pa), || split_rows(inputs, mid..range.end, prev, rb, pb));
    a + b
}

/// Appends rows `range`'s entries to `map`; with `last` (the previous step, and these rows'
/// new state, indexed from `range.start`), reuses what it can. Returns the rows reused.
fn distribute_rows(inputs: &Inputs<'_>, range: std::ops::Range<usize>, mut last: Option<(&Previous<'_>, RowsMut<'_>)>, planes: &mut Vec<u32>, map: &mut SphereCellMap) -> usize {
    let Inputs { locator, spheres, centre_cells, offsets, max_offset, fast_path } = *inputs;
    let n = offsets.len() as f64;
    let mut reused = 0;
    let first = range.start;
    for i in range {
        let (p, r, cc) = (spheres.x[i], spheres.r[i], centre_cells[i]);
        if let Some((prev, rows)) = last.as_mut().filter(|_| fast_path) {
            if let Some((j, cells, weights)) = prev.reusable(i, p, r, cc) {
                for (&c, &w) in cells.iter().zip(weights) {
                    map.push(c as usize, w);
                }
                map.end_sphere();
                rows.keep(i - first, prev.rows, j);
                reused += 1;
                continue;
            }
        }
        let slack = match cc {
            None => f64::NEG_INFINITY,
            Some(c) if fast_path => sphere_fast(locator, p, r, r * max_offset, c, offsets, planes, map),
            Some(c) => {
                let start = map.cells.len();
                for o in offsets {
                    let q = [p[0] + r * o[0], p[1] + r * o[1], p[2] + r * o[2]];
                    add_count(map, locator.locate_with_hint(q, Some(c)).unwrap_or(c), 1.0);
                }
                to_shares(map, start, n);
                f64::NEG_INFINITY
            }
        };
        map.end_sphere();
        if let Some((_, rows)) = last.as_mut() {
            rows.record(i - first, p, r, cc, slack);
        }
    }
    reused
}

/// One sphere's entries by the fast path (centre cell `c`, outermost point at `ball` from the
/// centre); returns the sphere's slack (the smallest of its points').
#[allow(clippy::too_many_arguments)]
#[inline]
fn sphere_fast(locator: &CellLocator, p: [f64; 3], r: f64, ball: f64, c: usize, offsets: &[[f64; 3]], planes: &mut Vec<u32>, map: &mut SphereCellMap) -> f64 {
    let left_out = locator.ball_planes(p, ball, c, planes) + ball;
    if planes.is_empty() {
        map.push(c, 1.0);
        // Every point is at most left_out beyond each plane (a cell of degenerate faces only
        // has none: no slack).
        return if left_out.is_finite() { -locator.depth_alone(c) - left_out } else { f64::NEG_INFINITY };
    }
    let start = map.cells.len();
    let mut slack = f64::INFINITY;
    for o in offsets {
        let q = [p[0] + r * o[0], p[1] + r * o[1], p[2] + r * o[2]];
        let (cell, s) = locator.locate_in_ball(q, c, planes, left_out);
        slack = slack.min(s);
        add_count(map, cell.unwrap_or(c), 1.0);
    }
    to_shares(map, start, offsets.len() as f64);
    slack
}

/// Counts of sample points from entry `start` on -> volume shares.
#[inline]
fn to_shares(map: &mut SphereCellMap, start: usize, n: f64) {
    for w in &mut map.weights[start..] {
        *w /= n;
    }
}

/// A void-fraction model that splits every sphere into equal-volume sample points (CFDEM's 29
/// satellites for "divided", a sampling of the ball for "bigParticle"): the two differ only in
/// their points, so one type serves both. It remembers the last step (`LastStep`) to reuse what
/// has not changed; the trait takes `&self`, hence the lock (taken once per step, uncontended).
#[derive(Debug)]
pub struct PointSampled {
    name: &'static str,
    eps_min: f64,
    offsets: Vec<[f64; 3]>,
    max_offset: f64,
    last: Mutex<LastStep>,
}

impl Clone for PointSampled {
    /// The same model, with nothing to reuse yet.
    fn clone(&self) -> Self {
        PointSampled { name: self.name, eps_min: self.eps_min, offsets: self.offsets.clone(), max_offset: self.max_offset, last: Mutex::default() }
    }
}

impl PointSampled {
    /// `offsets` in units of the sphere radius; `eps_min` in (0, 1].
    pub(super) fn new(name: &'static str, eps_min: f64, offsets: Vec<[f64; 3]>) -> Result<PointSampled, VoidFractionError> {
        if !(eps_min > 0.0 && eps_min <= 1.0) {
            return Err(VoidFractionError::BadParam { model: name, param: "eps_min", value: eps_min, why: "must be in (0, 1]" });
        }
        let max_offset = offsets.iter().map(|o| (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt()).fold(0.0, f64::max);
        Ok(PointSampled { name, eps_min, offsets, max_offset, last: Mutex::default() })
    }

    pub fn points(&self) -> usize {
        self.offsets.len()
    }

    /// Sample offsets in units of the sphere radius.
    pub fn offsets(&self) -> &[[f64; 3]] {
        &self.offsets
    }

    /// Per-point location without the whole-sphere-in-one-cell shortcut (for tests).
    #[cfg(test)]
    pub(super) fn distribute_slow(&self, locator: &CellLocator, spheres: &Spheres<'_>, centre_cells: &[Option<usize>], map: &mut SphereCellMap) {
        distribute_points(locator, spheres, centre_cells, &self.offsets, self.max_offset, false, None, map);
    }

    /// Spheres whose entries the last `distribute` reused.
    pub fn reused_last_step(&self) -> usize {
        self.last.lock().map_or(0, |l| l.reused)
    }

    /// The fast path, every sphere located afresh (for tests of the reuse).
    #[cfg(test)]
    pub(super) fn distribute_afresh(&self, locator: &CellLocator, spheres: &Spheres<'_>, centre_cells: &[Option<usize>], map: &mut SphereCellMap) {
        distribute_points(locator, spheres, centre_cells, &self.offsets, self.max_offset, true, None, map);
    }
}

impl VoidFractionModel for PointSampled {
    fn name(&self) -> &'static str {
        self.name
    }

    fn eps_min(&self) -> f64 {
        self.eps_min
    }

    fn distribute(&self, _mesh: &PolyMesh, locator: &CellLocator, spheres: &Spheres<'_>, centre_cells: &[Option<usize>], map: &mut SphereCellMap) {
        // A poisoned lock only means a panic elsewhere mid-step: the state is then discarded.
        let mut last = self.last.lock().unwrap_or_else(|e| {
            let mut g = e.into_inner();
            *g = LastStep::default();
            g
        });
        distribute_points(locator, spheres, centre_cells, &self.offsets, self.max_offset, true, Some(&mut last), map);
    }
}
