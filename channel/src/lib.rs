// SPDX-License-Identifier: GPL-3.0-or-later
//! The channel between the tandem coupler and one peer process (OpenFOAM or LIGGGHTS).
//!
//! Bulk data lives in one POSIX shared-memory segment per peer ([`Segment`]), whose layout is
//! defined once in [`layout`] and mirrored in `foam-bridge/include/tandem_channel.h`.
//! Turn-taking uses fixed 16-byte [`Message`]s over a stream socket ([`Link`]): a dead peer is
//! EOF, never a hang, and every wait takes a timeout. A peer on another host reaches the coupler
//! over TCP with the same layout and protocol ([`tcp`]).

pub mod layout;
mod link;
mod segment;
pub mod tcp;

pub use layout::{ArrayId, Direction, ElemType, Header, Kind, Message, PeerKind};
pub use link::{rank_name, Link, LinkError, Listener, ENV_CHANNEL_FD, ENV_CHANNEL_SOCKET};
pub use segment::{ArraySpec, Segment, SegmentError, ENV_SHM};
pub use tcp::{TcpRendezvous, ENV_CHANNEL_TCP};
