// SPDX-License-Identifier: GPL-3.0-or-later
//! The fluid peer as the loop sees it: one rank (serial) or several (`fluid.ranks`), whose
//! channels the loop reads and writes as the serial mesh's rows; the decomposition, when there
//! is one, maps each rank's local cells to global ones (coupling/decomposed.rs).

use super::finite::{self, Writer};
use super::RunError;
use crate::coupling::{Coupling, FluidState};
use crate::mesh::CellDecomposition;
use crate::peer::{PeerError, Ranks};
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use tandem_channel::{layout::done_status, Segment};

pub struct FluidPeer {
    pub ranks: Ranks,
    /// Present when the fluid runs decomposed.
    cells: Option<CellDecomposition>,
    n_cells: usize,
}

impl FluidPeer {
    pub fn new(ranks: Ranks, cells: Option<CellDecomposition>, n_cells: usize) -> FluidPeer {
        FluidPeer { ranks, cells, n_cells }
    }

    /// Rank 0's segment: the header values every rank agrees on (time, dt).
    pub fn first(&self) -> &Segment {
        self.ranks.first()
    }

    /// Waits for every rank's HELLO; the cells they hold together.
    pub fn hello(&mut self, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        self.ranks.hello(timeout, interrupt)
    }

    pub fn read(&self, state: &mut FluidState) {
        match &self.cells {
            Some(cells) => state.read_decomposed(self.ranks.segments().map(|(s, _)| s), cells, self.n_cells),
            None => state.read_from(self.first(), self.n_cells),
        }
    }

    pub fn write(&mut self, coupling: &Coupling) {
        let mut segs = self.ranks.segments_mut().map(|(s, _)| s);
        match &self.cells {
            Some(cells) => coupling.write_fluid_decomposed(segs, cells),
            None => {
                if let Some(seg) = segs.next() {
                    coupling.write_fluid(seg);
                }
            }
        }
    }

    /// The non-finite check of every rank's rows; `cell_name` takes the global cell.
    pub fn check(&self, writer: Writer, label: &str, time: f64, cell_name: &dyn Fn(usize) -> String) -> Result<(), RunError> {
        for (r, (seg, _)) in self.ranks.segments().enumerate() {
            match &self.cells {
                Some(cells) => {
                    let local = cells.cells_of(r);
                    finite::check(seg, writer, local.len(), label, time, &|i| cell_name(local[i] as usize))?;
                }
                None => finite::check(seg, writer, self.n_cells, label, time, cell_name)?,
            }
        }
        Ok(())
    }

    pub fn step(&mut self, index: u64, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        self.ranks.step(index, interrupt)
    }

    /// Whether the last step wrote a time directory.
    pub fn wrote_time(&self) -> bool {
        self.ranks.last_status() & done_status::WROTE_TIME != 0
    }

    pub fn peer_copy_seconds(&self) -> f64 {
        self.ranks.peer_copy_seconds()
    }

    pub fn stop(&mut self, limit: Duration) -> Result<(), PeerError> {
        self.ranks.stop(limit)
    }

    pub fn unlink(&mut self) {
        self.ranks.unlink();
    }

    pub fn is_decomposed(&self) -> bool {
        self.cells.is_some()
    }
}
