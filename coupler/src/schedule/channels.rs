// SPDX-License-Identifier: GPL-3.0-or-later
//! Each peer's channel as `coupling.transport` chose it: a shared-memory segment, or the same
//! layout in private memory with the peer connecting over TCP (tandem_channel::tcp).

use super::RunError;
use crate::case::{Case, Transport};
use crate::peer::{self, HangPolicy, Peer, PeerSpec, Rendezvous};
use std::sync::atomic::AtomicBool;
use std::time::Duration;
use tandem_channel::{ArraySpec, PeerKind, Segment, TcpRendezvous};

/// One peer's channel kind and the case key that chose it.
pub struct Channel {
    pub transport: Transport,
    pub key: &'static str,
}

impl Channel {
    pub fn of(case: &Case, peer: PeerKind) -> Result<Channel, RunError> {
        let fluid = peer == PeerKind::Fluid;
        let key = match (&case.spec.coupling.transport, fluid) {
            (crate::case::TransportSpec::Both(_), _) => "coupling.transport",
            (_, true) => "coupling.transport.fluid",
            (_, false) => "coupling.transport.dem",
        };
        let transport = case.spec.coupling.transport.for_peer(fluid).map_err(|what| RunError::Case(case.invalid(key, what)))?;
        Ok(Channel { transport, key })
    }

    pub fn is_tcp(&self) -> bool {
        matches!(self.transport, Transport::Tcp(_))
    }

    /// A segment with `arrays` of `capacity` rows: shared under `name`, or private over TCP.
    pub fn segment(&self, name: &str, peer: PeerKind, capacity: usize, arrays: &[ArraySpec]) -> Result<Segment, RunError> {
        match &self.transport {
            Transport::Shm => Segment::create(name, peer, capacity, arrays),
            Transport::Tcp(addr) => Segment::create_private(&format!("tcp://{addr} ({name})"), peer, capacity, arrays),
        }
        .map_err(|e| RunError::Channel(e.to_string()))
    }

    /// Starts a peer without a launcher (one rank) on this channel.
    pub fn spawn(&self, case: &Case, spec: &PeerSpec, seg: Segment, hang: HangPolicy, startup: Duration, interrupt: Option<&AtomicBool>) -> Result<Peer, RunError> {
        match &self.transport {
            Transport::Shm => Ok(Peer::spawn(spec, seg, hang)?),
            Transport::Tcp(_) => {
                let mut peers = Peer::spawn_ranks(spec, vec![seg], self.rendezvous(case, "")?, hang, startup, interrupt)?;
                peers.pop().ok_or_else(|| RunError::Channel(format!("{}: no channel", spec.label)))
            }
        }
    }

    /// Where the ranks of a launcher find their channels; `base` names the shared segments.
    pub fn rendezvous(&self, case: &Case, base: &str) -> Result<Rendezvous, RunError> {
        match &self.transport {
            Transport::Shm => Ok(Rendezvous::Unix { shm_base: base.into(), socket: peer::unique_segment_name("demsock") }),
            Transport::Tcp(addr) => {
                let listener = TcpRendezvous::bind(addr).map_err(|e| RunError::Case(case.invalid(self.key, format!("cannot listen on {addr}: {e}"))))?;
                Ok(Rendezvous::Tcp { listener, key: self.key })
            }
        }
    }
}
