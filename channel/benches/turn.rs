// SPDX-License-Identifier: GPL-3.0-or-later
//! What one coupling interval's channel traffic costs over TCP loopback against shared memory,
//! with no solver in the way: the coupler sends STEP (with the forces of n spheres), a peer thread
//! answers DONE (with the spheres' positions, velocities, ...: the DEM arrays of a run with
//! implicit drag), timed over many turns. Over shared memory a turn moves only the two 16-byte
//! messages (the rows are where both sides see them); over TCP it also streams the header and
//! the rows in use both ways (tandem_channel::tcp).
//!
//!   nice cargo bench -p tandem-channel --bench turn
//! Wall time, median of the turns (both ends on this 2-core machine, shared with other jobs:
//! noisy; the loopback bandwidth is the host's memory copy through the kernel, not a network's).

use std::time::{Duration, Instant};
use tandem_channel::{ArrayId, ArraySpec, Kind, Link, Message, PeerKind, Segment, TcpRendezvous};

const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];
const ARRAYS: [ArrayId; 12] = [
    ArrayId::Id,
    ArrayId::Type,
    ArrayId::Molecule,
    ArrayId::Radius,
    ArrayId::Mass,
    ArrayId::X,
    ArrayId::V,
    ArrayId::Omega,
    ArrayId::Force,
    ArrayId::Torque,
    ArrayId::DragCoefficient,
    ArrayId::FluidVelocity,
];

fn turns(n: usize) -> usize {
    (2_000_000 / n).clamp(10, 200)
}

fn median(mut t: Vec<Duration>) -> f64 {
    t.sort();
    t[t.len() / 2].as_secs_f64()
}

/// The coupler's side of `k` turns on `link`; the peer answers each STEP with DONE(n).
fn drive(link: &mut Link, seg: &mut Segment, k: usize) -> Vec<Duration> {
    (0..k)
        .map(|i| {
            let t0 = Instant::now();
            link.send_turn(Message::new(Kind::Step, i as u64), seg).expect("step");
            let m = link.recv_turn(Duration::from_secs(60), None, seg).expect("done");
            assert_eq!(m.kind(), Some(Kind::Done));
            t0.elapsed()
        })
        .collect()
}

fn answer(link: &mut Link, seg: &mut Segment, n: usize) {
    while let Ok(m) = link.recv_turn(Duration::from_secs(60), None, seg) {
        if m.kind() != Some(Kind::Step) {
            break;
        }
        seg.header_mut().count = n as u64;
        link.send_turn(Message::new(Kind::Done, n as u64), seg).expect("done");
    }
}

fn main() {
    let specs: Vec<ArraySpec> = ARRAYS.into_iter().map(ArraySpec).collect();
    let from_peer: usize = ARRAYS.iter().filter(|a| a.shape().2 == tandem_channel::Direction::FromPeer).map(|a| a.shape().0 as usize * if a.shape().1 == tandem_channel::ElemType::F64 { 8 } else { 4 }).sum();
    let to_peer: usize = ARRAYS.iter().filter(|a| a.shape().2 == tandem_channel::Direction::ToPeer).map(|a| a.shape().0 as usize * 8).sum();
    println!("DEM arrays of an implicit_particle run: {from_peer} B per sphere from the peer, {to_peer} B to it; wall time per turn, median");
    println!("| spheres | MB per turn (both ways) | shm [ms] | tcp loopback [ms] | tcp extra per sphere [ns] |");
    println!("|---:|---:|---:|---:|---:|");
    for n in SIZES {
        let k = turns(n);
        // Shared memory: a Unix socket pair and one segment both ends map.
        let name = format!("/tandem-bench-turn-{}-{n}", std::process::id());
        let mut ours = Segment::create(&name, PeerKind::Dem, n, &specs).expect("segment");
        ours.header_mut().count = n as u64;
        let theirs = Segment::open(&name).expect("open");
        ours.unlink();
        let (mut link, peer_end) = Link::pair().expect("pair");
        // The peer's end as a child would get it (set before the thread starts: nothing else
        // reads the environment meanwhile).
        std::env::set_var(tandem_channel::ENV_CHANNEL_FD, std::os::fd::IntoRawFd::into_raw_fd(peer_end).to_string());
        let mut l = Link::from_env().expect("peer link");
        let peer = std::thread::spawn(move || {
            let _mapped = theirs;
            while let Ok(m) = l.recv(Duration::from_secs(60), None) {
                if m.kind() != Some(Kind::Step) {
                    break;
                }
                l.send(Message::new(Kind::Done, n as u64)).expect("done");
            }
        });
        let shm = median(drive(&mut link, &mut ours, k));
        link.send(Message::new(Kind::Stop, 0)).expect("stop");
        peer.join().expect("peer");

        // TCP loopback: private copies, frames both ways.
        let mut ours = Segment::create_private("bench", PeerKind::Dem, n, &specs).expect("segment");
        ours.header_mut().count = n as u64;
        let rv = TcpRendezvous::bind("127.0.0.1:0").expect("bind");
        let address = rv.address().to_string();
        let peer = std::thread::spawn(move || {
            let (mut l, mut seg) = Link::connect_tcp(&address, 0, Duration::from_secs(10)).expect("connect");
            answer(&mut l, &mut seg, n);
        });
        let (_, mut link) = rv.accept_within(Duration::from_secs(10), None, &mut || true).expect("accept");
        link.offer_segment(&ours).expect("offer");
        let tcp = median(drive(&mut link, &mut ours, k));
        link.send_turn(Message::new(Kind::Stop, 0), &ours).expect("stop");
        peer.join().expect("peer");
        let mb = (n * (from_peer + to_peer) + 2 * 4096) as f64 / 1e6;
        println!("| {n} | {mb:.1} | {:.3} | {:.2} | {:.0} |", shm * 1e3, tcp * 1e3, (tcp - shm) * 1e9 / n as f64);
    }
}
