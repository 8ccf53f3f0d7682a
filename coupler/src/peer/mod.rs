// SPDX-License-Identifier: GPL-3.0-or-later
//! The two external codes as supervised child processes. Each peer gets its own shared-memory
//! segment and socket; whatever happens (error, crash, hang, Ctrl-C, our own death) no child
//! process and no segment name outlives the run.

mod error;
mod hang;
mod process;
mod ranks;
mod shm_names;

pub use error::PeerError;
pub use hang::{floor_for as hang_floor_for, HangPolicy};
pub(crate) use error::log_tail as log_tail_of;
pub use process::{Peer, PeerSpec, Rendezvous};
pub use ranks::Ranks;
pub use shm_names::{remove_stale_segments, unique_segment_name};
