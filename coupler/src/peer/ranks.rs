// SPDX-License-Identifier: GPL-3.0-or-later
//! A peer as one or more MPI ranks, each with a channel of its own (segment + socket): the DEM
//! (`dem.ranks`, rows = the rank's spheres) and the fluid (`fluid.ranks`, rows = the rank's
//! cells of the decomposed mesh).
//!
//! Why a channel per rank rather than one segment with per-rank row ranges: a rank's row count
//! changes every interval (spheres migrate), so a shared segment needs the ranks to agree on
//! offsets after each run (an MPI_Exscan in the bridge, binding it to one MPI's ABI) and a
//! barrier before the coupler may read; with a channel each, a rank publishes its local rows
//! and says DONE on its own socket, the coupler reads the segments back to back in rank order,
//! and idle ranks block in a socket read (no MPI busy-polling on the core OpenFOAM needs). A
//! rank that dies is EOF on its own socket, which names it. The serial run is the case of one
//! rank, with the descriptor-passing launch it always had.
//!
//! Spheres migrate between ranks only inside a `run`; forces are written back into the rows of
//! the rank and order they were published in, so the coupler never needs to know a sphere's
//! rank: it matches by the global atom id wherever it keeps state across steps.

use super::{Peer, PeerError};
use std::ops::Range;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tandem_channel::{Kind, Message, Segment};

/// How long the launcher gets to report which rank died (mpirun prints it) before it is killed.
const LAUNCHER_GRACE: Duration = Duration::from_secs(3);

pub struct Ranks {
    /// Rank order; the first holds the process (the bridge, or mpirun).
    peers: Vec<Peer>,
    /// Rows each rank published last.
    counts: Vec<usize>,
    pub label: String,
    /// When the STEP awaiting its DONEs was sent.
    started: Option<Instant>,
    /// The `status` bits of the last DONEs, OR-ed over the ranks.
    last_status: i32,
}

/// "OpenFOAM (tandemPisoFoam), MPI ranks 0 and 1 of 2" for the ranks `silent` of `n`.
fn silent_ranks_label(code: &str, silent: &[usize], n: usize) -> String {
    let list: Vec<String> = silent.iter().map(|r| r.to_string()).collect();
    let ranks = match list.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => list.concat(),
    };
    format!("{code}, MPI rank{} {ranks} of {n}", if silent.len() > 1 { "s" } else { "" })
}

impl Ranks {
    pub fn new(label: String, peers: Vec<Peer>) -> Ranks {
        let counts = vec![0; peers.len()];
        Ranks { peers, counts, label, started: None, last_status: 0 }
    }

    pub fn ranks(&self) -> usize {
        self.peers.len()
    }

    /// Each rank's segment with the range of the gathered rows that are its own.
    pub fn segments(&self) -> impl Iterator<Item = (&Segment, Range<usize>)> {
        let mut start = 0;
        self.peers.iter().zip(&self.counts).map(move |(p, &n)| {
            start += n;
            (&p.seg, start - n..start)
        })
    }

    /// As [`Ranks::segments`], writable.
    pub fn segments_mut(&mut self) -> impl Iterator<Item = (&mut Segment, Range<usize>)> {
        let mut start = 0;
        self.peers.iter_mut().zip(&self.counts).map(move |(p, &n)| {
            start += n;
            (&mut p.seg, start - n..start)
        })
    }

    /// Rank 0's segment: the header values every rank agrees on (time, dt).
    pub fn first(&self) -> &Segment {
        &self.peers[0].seg
    }

    pub fn set_substeps(&mut self, n: u64) {
        for p in &mut self.peers {
            p.seg.header_mut().substeps = n;
        }
    }

    /// The bridges' cumulative copy time (and over TCP the streaming, [`Peer::exchange_seconds`]):
    /// the ranks copy at the same time, so the slowest.
    pub fn peer_copy_seconds(&self) -> f64 {
        self.peers.iter().map(Peer::exchange_seconds).fold(0.0, f64::max)
    }

    /// Drops the segment names (after HELLO: from then on a crash cannot leave one behind).
    pub fn unlink(&mut self) {
        for p in &mut self.peers {
            p.seg.unlink();
        }
    }

    /// Waits for every rank's HELLO; returns the total rows.
    pub fn hello(&mut self, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        self.gather(Kind::Hello, Some(timeout), interrupt)
    }

    /// STEP to every rank (they run the interval together), DONE from every rank; the total rows.
    pub fn step(&mut self, index: u64, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        self.start_step(index)?;
        self.finish_step(interrupt)
    }

    /// `status` of the last DONEs (a fluid peer's [`tandem_channel::layout::done_status`] bits;
    /// the ranks write their time directories together, so any rank's bit is every rank's).
    pub fn last_status(&self) -> i32 {
        match self.peers.len() {
            1 => self.peers[0].last_status(),
            _ => self.last_status,
        }
    }

    /// STEP to every rank; they work while the coupler does something else.
    pub fn start_step(&mut self, index: u64) -> Result<(), PeerError> {
        self.started = Some(Instant::now());
        self.last_status = 0;
        for r in 0..self.peers.len() {
            let sent = self.peers[r].start_step(index);
            sent.map_err(|e| self.fail(e))?;
        }
        Ok(())
    }

    /// DONE from every rank; the total rows.
    pub fn finish_step(&mut self, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        if self.peers.len() == 1 {
            self.counts[0] = self.peers[0].finish_step(interrupt)? as usize;
            return Ok(self.counts[0]);
        }
        let n = self.gather(Kind::Done, None, interrupt)?;
        if let Some(t0) = self.started.take() {
            for p in &mut self.peers {
                p.record_step(t0.elapsed());
            }
        }
        Ok(n)
    }

    /// A LIGGGHTS command on every rank (commands are collective); the total rows after it.
    pub fn execute(&mut self, command: &str, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        if self.peers.len() == 1 {
            self.counts[0] = self.peers[0].execute(command, interrupt)? as usize;
            return Ok(self.counts[0]);
        }
        for r in 0..self.peers.len() {
            self.peers[r].seg.set_message(command);
            let sent = self.peers[r].send(Message::new(Kind::Execute, 0));
            sent.map_err(|e| self.fail(e))?;
        }
        self.gather(Kind::Done, None, interrupt)
    }

    /// STOP to every rank, BYE from every rank, then the process's exit.
    pub fn stop(&mut self, limit: Duration) -> Result<(), PeerError> {
        if self.peers.len() == 1 {
            return self.peers[0].stop(limit);
        }
        for r in 0..self.peers.len() {
            let sent = self.peers[r].send(Message::new(Kind::Stop, 0));
            sent.map_err(|e| self.fail(e))?;
        }
        self.gather(Kind::Bye, Some(limit), None)?;
        self.peers[0].await_exit(Duration::from_secs(30))
    }

    /// Waits for `kind` from every rank, in whatever order they answer (a dead rank is seen as
    /// soon as its socket closes, not after the ranks before it); sets the row counts.
    fn gather(&mut self, kind: Kind, timeout: Option<Duration>, interrupt: Option<&AtomicBool>) -> Result<usize, PeerError> {
        if self.peers.len() == 1 {
            let p = &mut self.peers[0];
            let m = match timeout {
                Some(t) => p.expect_within(kind, t, interrupt)?,
                None => p.expect(kind, interrupt)?,
            };
            self.counts[0] = m.value as usize;
            return Ok(self.counts[0]);
        }
        let limit = timeout.unwrap_or_else(|| self.peers[0].hang_limit());
        let deadline = Instant::now() + limit;
        let mut pending: Vec<usize> = (0..self.peers.len()).collect();
        while !pending.is_empty() {
            let left = deadline.saturating_duration_since(Instant::now());
            let ready = wait_readable(&self.peers, &pending, left.min(Duration::from_millis(50)));
            if ready.is_empty() {
                if interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
                    return Err(self.fail(PeerError::Interrupted));
                }
                if left.is_zero() {
                    // The first rank still silent takes the hang report, with the whole wait
                    // (it was reported as a 1 ms wait against the start-up limit before). When
                    // several are silent, all are named: one may be waiting for another inside
                    // MPI, and which one froze first cannot be told from here.
                    let r = pending[0];
                    let mut e = self.peers[r].hung(limit, timeout.is_some());
                    if let (PeerError::Hung { label, .. }, true) = (&mut e, pending.len() > 1) {
                        let code = self.peers[r].label.split(", MPI rank ").next().unwrap_or(&self.label).to_string();
                        *label = silent_ranks_label(&code, &pending, self.peers.len());
                    }
                    return Err(self.fail(e));
                }
                continue;
            }
            for r in ready {
                let got = self.peers[r].expect_within(kind, left.max(Duration::from_millis(1)), interrupt);
                match got {
                    Ok(m) => {
                        self.counts[r] = m.value as usize;
                        self.last_status |= m.status;
                    }
                    Err(e) => return Err(self.fail(e)),
                }
                pending.retain(|&p| p != r);
            }
        }
        Ok(self.counts.iter().sum())
    }

    /// Any rank's failure ends the whole MPI job: the launcher gets a moment to say which rank
    /// died (its note goes to the log), then it is killed; the error names the rank.
    fn fail(&mut self, e: PeerError) -> PeerError {
        if self.peers.len() == 1 {
            return e;
        }
        let launcher = &mut self.peers[0];
        if launcher.wait_exit(LAUNCHER_GRACE).is_none() {
            launcher.kill();
        }
        match e {
            PeerError::Died { label, status, log, .. } => {
                let tail = super::error::log_tail(&log, 15);
                PeerError::Died { label, status, log, tail }
            }
            other => other,
        }
    }
}

/// The pending ranks whose socket has something to read (a message or EOF) within `wait`.
fn wait_readable(peers: &[Peer], pending: &[usize], wait: Duration) -> Vec<usize> {
    let mut fds: Vec<libc::pollfd> = pending.iter().map(|&r| libc::pollfd { fd: peers[r].link_fd(), events: libc::POLLIN, revents: 0 }).collect();
    // SAFETY: fds is a valid array of fds.len() pollfd structs for the duration of the call.
    let rc = unsafe { libc::poll(fds.as_mut_ptr(), fds.len() as libc::nfds_t, wait.as_millis() as i32) };
    if rc <= 0 {
        return vec![];
    }
    pending.iter().zip(&fds).filter(|(_, f)| f.revents != 0).map(|(&r, _)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::silent_ranks_label;

    #[test]
    fn every_silent_rank_is_named() {
        assert_eq!(silent_ranks_label("OpenFOAM", &[0, 1], 2), "OpenFOAM, MPI ranks 0 and 1 of 2");
        assert_eq!(silent_ranks_label("LIGGGHTS", &[0, 2, 3], 4), "LIGGGHTS, MPI ranks 0, 2 and 3 of 4");
        assert_eq!(silent_ranks_label("LIGGGHTS", &[3], 4), "LIGGGHTS, MPI rank 3 of 4");
    }
}
