// SPDX-License-Identifier: GPL-3.0-or-later
//! The channel over TCP, for a peer rank on another host: the same layout and protocol as over
//! shared memory, with each side holding a private [`Segment`] of that layout.
//!
//! Connection: the peer connects to the address in [`ENV_CHANNEL_TCP`] and sends a 16-byte
//! attach record (magic, layout version, its rank); the coupler answers with a frame of the
//! rank's segment, from which the peer builds its copy. A frame is the 4096-byte header followed
//! by the rows in use (`count`, or `clump_count` for per-clump arrays) of every array the sender
//! writes, in descriptor order. From then on every message (HELLO, STEP, DONE, ...) is followed
//! by a frame of the sender's side; the receiver takes from it the header fields the sender
//! writes ([`layout::header_fields_written`]) and the rows, so its copy holds what a shared
//! segment would show it at that turn. Bytes are the host's (as in shared memory): the attach record's
//! magic refuses a peer of the other endianness.

use crate::layout::{self, Direction, Header, HEADER_BYTES};
use crate::link::{Link, LinkError, Stream};
use crate::segment::Segment;
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::os::fd::AsRawFd;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Environment variable holding `host:port` of the coupler's listener for a peer reaching it
/// over TCP (instead of `TANDEM_SHM` and a socket). Every rank of an MPI peer connects there and
/// names its rank in the attach record.
pub const ENV_CHANNEL_TCP: &str = "TANDEM_CHANNEL_TCP";

const ATTACH_BYTES: usize = 16;

/// The coupler's listener for the ranks of one peer.
pub struct TcpRendezvous {
    listener: TcpListener,
    address: String,
}

impl TcpRendezvous {
    /// Listens on `bind` (`host:port`; port 0 lets the system choose). The address handed to
    /// peers is the bound one, with this host's name in place of an unspecified IP (0.0.0.0).
    pub fn bind(bind: &str) -> std::io::Result<TcpRendezvous> {
        let listener = TcpListener::bind(bind)?;
        listener.set_nonblocking(true)?;
        let local = listener.local_addr()?;
        let address = if local.ip().is_unspecified() { format!("{}:{}", host_name()?, local.port()) } else { local.to_string() };
        Ok(TcpRendezvous { listener, address })
    }

    /// What peers connect to (the value of [`ENV_CHANNEL_TCP`]).
    pub fn address(&self) -> &str {
        &self.address
    }

    /// Waits for one rank to connect and name itself; `alive` is asked between polls so that a
    /// launcher that died before connecting ends the wait.
    pub fn accept_within(&self, timeout: Duration, interrupt: Option<&AtomicBool>, alive: &mut dyn FnMut() -> bool) -> Result<(usize, Link), LinkError> {
        let deadline = Instant::now() + timeout;
        let (stream, from) = crate::link::accept_polling(timeout, interrupt, alive, || self.listener.accept())?;
        stream.set_nonblocking(false)?;
        tune(&stream)?;
        let mut link = Link::new(Stream::Tcp { stream, writes: Direction::ToPeer });
        let mut rec = [0u8; ATTACH_BYTES];
        link.read_exact_by(&mut rec, deadline, timeout, interrupt)?;
        let (magic, version, rank) = parse_attach(&rec);
        if magic != layout::MAGIC || version != layout::VERSION {
            return Err(LinkError::Tcp(format!(
                "{from} sent magic {magic:#x} version {version}, expected {:#x} version {} (not a tandem peer, or another layout or byte order)",
                layout::MAGIC,
                layout::VERSION
            )));
        }
        Ok((rank as usize, link))
    }
}

impl Link {
    /// The coupler's first frame to a rank that has just connected: its segment's layout and
    /// inputs, from which the rank builds its copy.
    pub fn offer_segment(&mut self, seg: &Segment) -> Result<(), LinkError> {
        write_frame(self, seg, Direction::ToPeer)
    }

    /// The peer side: connects to `address` (`host:port`), names `rank`, and receives its copy
    /// of the segment.
    pub fn connect_tcp(address: &str, rank: usize, timeout: Duration) -> Result<(Link, Segment), LinkError> {
        let addrs: Vec<SocketAddr> = address
            .to_socket_addrs()
            .map_err(|e| LinkError::Tcp(format!("cannot resolve '{address}': {e}")))?
            .collect();
        let mut last = None;
        let stream = addrs.iter().find_map(|a| match TcpStream::connect_timeout(a, timeout) {
            Ok(s) => Some(s),
            Err(e) => {
                last = Some(e);
                None
            }
        });
        let stream = stream.ok_or_else(|| {
            LinkError::Tcp(format!("cannot connect to {address}: {}", last.map_or("no address".to_string(), |e| e.to_string())))
        })?;
        tune(&stream)?;
        let mut link = Link::new(Stream::Tcp { stream, writes: Direction::FromPeer });
        let rank = u32::try_from(rank).map_err(|_| LinkError::Tcp(format!("rank {rank} out of range")))?;
        let mut rec = [0u8; ATTACH_BYTES];
        rec[0..8].copy_from_slice(&layout::MAGIC.to_ne_bytes());
        rec[8..12].copy_from_slice(&layout::VERSION.to_ne_bytes());
        rec[12..16].copy_from_slice(&rank.to_ne_bytes());
        link.write_bytes(&rec)?;
        let deadline = Instant::now() + timeout;
        let mut header = [0u8; HEADER_BYTES];
        link.read_exact_by(&mut header, deadline, timeout, None)?;
        let mut seg = Segment::from_header(&format!("tcp://{address}"), &header).map_err(|e| LinkError::Tcp(e.to_string()))?;
        read_rows(&mut link, &mut seg, Direction::ToPeer, deadline, timeout, None)?;
        Ok((link, seg))
    }
}

fn parse_attach(rec: &[u8; ATTACH_BYTES]) -> (u64, u32, u32) {
    let mut m = [0u8; 8];
    m.copy_from_slice(&rec[0..8]);
    let mut v = [0u8; 4];
    v.copy_from_slice(&rec[8..12]);
    let mut r = [0u8; 4];
    r.copy_from_slice(&rec[12..16]);
    (u64::from_ne_bytes(m), u32::from_ne_bytes(v), u32::from_ne_bytes(r))
}

/// Header, then the rows in use of every array `writer` writes.
pub(crate) fn write_frame(link: &mut Link, seg: &Segment, writer: Direction) -> Result<(), LinkError> {
    let ranges = seg.turn_ranges(writer).map_err(LinkError::Tcp)?;
    link.write_bytes(seg.bytes(0, HEADER_BYTES))?;
    for (offset, len) in ranges {
        link.write_bytes(seg.bytes(offset, len))?;
    }
    Ok(())
}

/// Reads a frame written by the `writer` side into `seg`, whose layout it must keep.
pub(crate) fn read_frame(link: &mut Link, seg: &mut Segment, writer: Direction, deadline: Instant, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<(), LinkError> {
    let mut header = [0u8; HEADER_BYTES];
    link.read_exact_by(&mut header, deadline, timeout, interrupt)?;
    // The layout part of the header (everything up to `count`, and the descriptor table) is
    // fixed for the life of the channel: a frame that changes it is not from this channel.
    let fixed = std::mem::offset_of!(Header, count);
    let table = std::mem::offset_of!(Header, arrays)..std::mem::offset_of!(Header, message);
    let ours = seg.bytes(0, HEADER_BYTES);
    if header[..fixed] != ours[..fixed] || header[table.clone()] != ours[table] {
        return Err(LinkError::Tcp("a frame changed the segment's layout".into()));
    }
    for &(offset, len) in layout::header_fields_written(writer) {
        seg.bytes_mut(offset, len).copy_from_slice(&header[offset..offset + len]);
    }
    read_rows(link, seg, writer, deadline, timeout, interrupt)
}

fn read_rows(link: &mut Link, seg: &mut Segment, writer: Direction, deadline: Instant, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<(), LinkError> {
    for (offset, len) in seg.turn_ranges(writer).map_err(LinkError::Tcp)? {
        link.read_exact_by(seg.bytes_mut(offset, len), deadline, timeout, interrupt)?;
    }
    Ok(())
}

/// No Nagle delay (a 16-byte message must leave at once), and keep-alive probes so that a peer
/// host that vanished without a FIN ends a wait within ~30 s even where no timeout applies.
fn tune(stream: &TcpStream) -> Result<(), LinkError> {
    stream.set_nodelay(true)?;
    let fd = stream.as_raw_fd();
    for (level, opt, val) in [
        (libc::SOL_SOCKET, libc::SO_KEEPALIVE, 1),
        (libc::IPPROTO_TCP, libc::TCP_KEEPIDLE, 15),
        (libc::IPPROTO_TCP, libc::TCP_KEEPINTVL, 5),
        (libc::IPPROTO_TCP, libc::TCP_KEEPCNT, 3),
    ] {
        // SAFETY: setsockopt on our own socket with a valid int option value.
        let rc = unsafe { libc::setsockopt(fd, level, opt, &val as *const i32 as *const libc::c_void, std::mem::size_of::<i32>() as libc::socklen_t) };
        if rc != 0 {
            return Err(std::io::Error::last_os_error().into());
        }
    }
    Ok(())
}

fn host_name() -> std::io::Result<String> {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most buf.len() bytes into buf.
    if unsafe { libc::gethostname(buf.as_mut_ptr() as *mut libc::c_char, buf.len()) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    Ok(String::from_utf8_lossy(&buf[..end]).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::{ArrayId, Kind, Message, PeerKind};
    use crate::segment::ArraySpec;

    /// A turn over loopback leaves the receiver's copy equal to the sender's in the rows in
    /// use, header included; rows beyond `count` are not sent.
    #[test]
    fn turns_carry_header_and_rows_in_use() {
        let arrays = [ArraySpec(ArrayId::X), ArraySpec(ArrayId::Id), ArraySpec(ArrayId::Force), ArraySpec(ArrayId::ClumpTag)];
        let mut ours = Segment::create_private("test", PeerKind::Dem, 10, &arrays).unwrap();
        ours.header_mut().substeps = 7;
        ours.f64s_mut(ArrayId::Force).unwrap()[..6].copy_from_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        ours.header_mut().count = 2;
        let rv = TcpRendezvous::bind("127.0.0.1:0").unwrap();
        let address = rv.address().to_string();
        let peer = std::thread::spawn(move || {
            let (mut link, mut seg) = Link::connect_tcp(&address, 3, Duration::from_secs(5)).unwrap();
            assert_eq!(seg.header().substeps, 7);
            assert_eq!(&seg.f64s(ArrayId::Force).unwrap()[..6], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
            assert!(link.send(Message::new(Kind::Hello, 0)).is_err(), "a bare message would desync the copies");
            let x = seg.f64s_mut(ArrayId::X).unwrap();
            x[..9].copy_from_slice(&[0.5; 9]);
            seg.i32s_mut(ArrayId::Id).unwrap()[..3].copy_from_slice(&[11, 12, 13]);
            seg.i32s_mut(ArrayId::ClumpTag).unwrap()[0] = 4;
            seg.header_mut().count = 3;
            seg.header_mut().clump_count = 1;
            seg.set_message("hello");
            link.send_turn(Message::new(Kind::Hello, 3), &seg).unwrap();
            let m = link.recv_turn(Duration::from_secs(5), None, &mut seg).unwrap();
            assert_eq!(m.kind(), Some(Kind::Step));
            assert_eq!(seg.header().step, 42);
            assert_eq!(seg.header().substeps, 8);
            assert_eq!(seg.f64s(ArrayId::Force).unwrap()[8], 9.0);
        });
        let (rank, mut link) = rv.accept_within(Duration::from_secs(5), None, &mut || true).unwrap();
        assert_eq!(rank, 3);
        link.offer_segment(&ours).unwrap();
        // Written after the offer: the peer's HELLO frame holds the old value, which must not win.
        ours.header_mut().substeps = 8;
        let m = link.recv_turn(Duration::from_secs(5), None, &mut ours).unwrap();
        assert_eq!((m.kind(), m.value), (Some(Kind::Hello), 3));
        assert_eq!(ours.header().substeps, 8, "the coupler's own field was overwritten by the peer's copy");
        assert_eq!(ours.header().count, 3);
        assert_eq!(&ours.f64s(ArrayId::X).unwrap()[..9], &[0.5; 9]);
        assert_eq!(ours.f64s(ArrayId::X).unwrap()[9], 0.0, "row 3 is beyond count: not sent");
        assert_eq!(&ours.i32s(ArrayId::Id).unwrap()[..3], &[11, 12, 13]);
        assert_eq!(ours.i32s(ArrayId::ClumpTag).unwrap()[0], 4);
        assert_eq!(ours.message(), "hello");
        ours.header_mut().step = 42;
        ours.f64s_mut(ArrayId::Force).unwrap()[8] = 9.0;
        link.send_turn(Message::new(Kind::Step, 42), &ours).unwrap();
        peer.join().unwrap();
    }

    #[test]
    fn a_peer_that_closes_is_eof() {
        let mut ours = Segment::create_private("test", PeerKind::Fluid, 4, &[ArraySpec(ArrayId::U)]).unwrap();
        let rv = TcpRendezvous::bind("127.0.0.1:0").unwrap();
        let address = rv.address().to_string();
        let peer = std::thread::spawn(move || drop(Link::connect_tcp(&address, 0, Duration::from_secs(5)).unwrap()));
        let (_, mut link) = rv.accept_within(Duration::from_secs(5), None, &mut || true).unwrap();
        link.offer_segment(&ours).unwrap();
        peer.join().unwrap();
        let t = Instant::now();
        assert!(matches!(link.recv_turn(Duration::from_secs(10), None, &mut ours), Err(LinkError::PeerClosed)));
        assert!(t.elapsed() < Duration::from_secs(1));
    }

    #[test]
    fn nobody_listening_is_a_clear_error() {
        // Bind and drop to get a port nobody listens on.
        let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let e = Link::connect_tcp(&format!("127.0.0.1:{port}"), 0, Duration::from_secs(2)).err().unwrap();
        assert!(e.to_string().contains(&format!("cannot connect to 127.0.0.1:{port}")), "{e}");
    }
}
