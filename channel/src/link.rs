// SPDX-License-Identifier: GPL-3.0-or-later
//! Turn-taking over a stream socket. A peer that dies closes its end, so a wait ends in
//! [`LinkError::PeerClosed`] instead of hanging; every wait also has a deadline.
//!
//! Over a Unix socket both sides share the segment; over TCP ([`crate::tcp`]) each keeps a
//! private copy and every message carries the header and the rows the other side reads
//! ([`Link::send_turn`], [`Link::recv_turn`]).

use crate::layout::{Direction, Message};
use crate::segment::Segment;
use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::os::unix::net::UnixStream;
use std::sync::atomic::{fence, AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Environment variable holding the peer's inherited socket descriptor number.
pub const ENV_CHANNEL_FD: &str = "TANDEM_CHANNEL_FD";

/// Environment variable holding the abstract Unix socket name a peer started under mpirun
/// connects to (mpirun does not pass inherited descriptors on to its ranks, but it passes the
/// environment). Rank r connects to `<name>.r<r>`: [`rank_name`].
pub const ENV_CHANNEL_SOCKET: &str = "TANDEM_CHANNEL_SOCKET";

/// Waits are cut into slices this long so that an interrupt (Ctrl-C) is noticed promptly.
const POLL_SLICE: Duration = Duration::from_millis(50);

#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("the peer closed the channel")]
    PeerClosed,
    #[error("no message from the peer within {0:?}")]
    TimedOut(Duration),
    #[error("interrupted")]
    Interrupted,
    #[error("channel I/O failed: {0}")]
    Io(#[from] std::io::Error),
    #[error("environment variable {var}: {what}")]
    Env { var: &'static str, what: String },
    #[error("channel over TCP: {0}")]
    Tcp(String),
}

pub struct Link {
    pub(crate) stream: Stream,
    /// Seconds spent sending and receiving frames (TCP only): the transport's share of a turn.
    frame_seconds: f64,
}

pub(crate) enum Stream {
    Unix(UnixStream),
    /// `writes`: the direction of the arrays this side writes (and so streams with its turns).
    Tcp { stream: TcpStream, writes: Direction },
}

impl Stream {
    fn set_read_timeout(&self, t: Option<Duration>) -> std::io::Result<()> {
        match self {
            Stream::Unix(s) => s.set_read_timeout(t),
            Stream::Tcp { stream, .. } => stream.set_read_timeout(t),
        }
    }

    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Stream::Unix(s) => s.read(buf),
            Stream::Tcp { stream, .. } => stream.read(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        match self {
            Stream::Unix(s) => s.write_all(buf),
            Stream::Tcp { stream, .. } => stream.write_all(buf),
        }
    }

    fn raw_fd(&self) -> RawFd {
        match self {
            Stream::Unix(s) => s.as_raw_fd(),
            Stream::Tcp { stream, .. } => stream.as_raw_fd(),
        }
    }
}

/// The name of rank `rank`'s own channel: its abstract socket (`base` from
/// [`ENV_CHANNEL_SOCKET`]) and its segment (`base` from `TANDEM_SHM`). Abstract socket names
/// live in the kernel only: nothing is left on disk by a crash.
pub fn rank_name(base: &str, rank: usize) -> String {
    format!("{base}.r{rank}")
}

/// The coupler's end of one rank's channel before the rank has connected.
pub struct Listener {
    listener: std::os::unix::net::UnixListener,
    name: String,
}

impl Listener {
    /// Listens on the abstract Unix socket `name` (see [`rank_name`]).
    pub fn bind(name: &str) -> Result<Listener, LinkError> {
        use std::os::linux::net::SocketAddrExt;
        let addr = std::os::unix::net::SocketAddr::from_abstract_name(name.as_bytes())?;
        let listener = std::os::unix::net::UnixListener::bind_addr(&addr)?;
        listener.set_nonblocking(true)?;
        Ok(Listener { listener, name: name.to_string() })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Waits for the rank to connect; `alive` is asked between polls so that a launcher that
    /// died before connecting ends the wait (as EOF would) instead of running into `timeout`.
    pub fn accept_within(&self, timeout: Duration, interrupt: Option<&AtomicBool>, alive: &mut dyn FnMut() -> bool) -> Result<Link, LinkError> {
        let stream = accept_polling(timeout, interrupt, alive, || self.listener.accept().map(|(s, _)| s))?;
        stream.set_nonblocking(false)?;
        Ok(Link::new(Stream::Unix(stream)))
    }
}

/// Polls the non-blocking `accept` until it yields a connection, `interrupt` is set, `alive`
/// says the launcher died, or `timeout` passes.
pub(crate) fn accept_polling<T>(timeout: Duration, interrupt: Option<&AtomicBool>, alive: &mut dyn FnMut() -> bool, mut accept: impl FnMut() -> std::io::Result<T>) -> Result<T, LinkError> {
    let deadline = Instant::now() + timeout;
    loop {
        match accept() {
            Ok(t) => return Ok(t),
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
        if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
            return Err(LinkError::Interrupted);
        }
        if !alive() {
            return Err(LinkError::PeerClosed);
        }
        if Instant::now() >= deadline {
            return Err(LinkError::TimedOut(timeout));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

impl Link {
    pub(crate) fn new(stream: Stream) -> Link {
        Link { stream, frame_seconds: 0.0 }
    }

    /// Cumulative seconds this side spent streaming frames (0 over shared memory), so that the
    /// coupler can book the transport as exchange rather than as the peer's solver time.
    pub fn frame_seconds(&self) -> f64 {
        self.frame_seconds
    }

    /// A connected pair: the coupler keeps one end and hands the other to a child.
    pub fn pair() -> Result<(Link, OwnedFd), LinkError> {
        let (a, b) = UnixStream::pair()?;
        Ok((Link::new(Stream::Unix(a)), OwnedFd::from(b)))
    }

    /// The peer side: the descriptor number is taken from [`ENV_CHANNEL_FD`].
    pub fn from_env() -> Result<Link, LinkError> {
        let raw = std::env::var(ENV_CHANNEL_FD)
            .map_err(|_| LinkError::Env { var: ENV_CHANNEL_FD, what: "not set".into() })?;
        let fd: RawFd = raw
            .trim()
            .parse()
            .map_err(|_| LinkError::Env { var: ENV_CHANNEL_FD, what: format!("'{raw}' is not a descriptor number") })?;
        // SAFETY: fcntl on an arbitrary number is harmless; it tells whether the fd is open.
        if unsafe { libc::fcntl(fd, libc::F_GETFD) } < 0 {
            return Err(LinkError::Env { var: ENV_CHANNEL_FD, what: format!("descriptor {fd} is not open") });
        }
        // SAFETY: the descriptor is open and was handed to this process for the channel alone.
        let stream = unsafe { UnixStream::from_raw_fd(fd) };
        // Keep it out of anything this peer may exec in turn.
        // SAFETY: plain fcntl on our own descriptor.
        unsafe { libc::fcntl(fd, libc::F_SETFD, libc::FD_CLOEXEC) };
        Ok(Link::new(Stream::Unix(stream)))
    }

    /// The peer side under mpirun: connects to the abstract socket of `rank`, named from
    /// [`ENV_CHANNEL_SOCKET`].
    pub fn connect_rank(rank: usize) -> Result<Link, LinkError> {
        use std::os::linux::net::SocketAddrExt;
        let base = std::env::var(ENV_CHANNEL_SOCKET).map_err(|_| LinkError::Env { var: ENV_CHANNEL_SOCKET, what: "not set".into() })?;
        let addr = std::os::unix::net::SocketAddr::from_abstract_name(rank_name(&base, rank).as_bytes())?;
        let stream = UnixStream::connect_addr(&addr)?;
        Ok(Link::new(Stream::Unix(stream)))
    }

    pub fn raw_fd(&self) -> RawFd {
        self.stream.raw_fd()
    }

    /// Whether the link is TCP (each side a private copy of the segment).
    pub fn is_tcp(&self) -> bool {
        matches!(self.stream, Stream::Tcp { .. })
    }

    /// Sends a bare message. On a TCP link that would leave the other side's copy of the
    /// segment stale, so it is refused there: use [`Link::send_turn`].
    pub fn send(&mut self, msg: Message) -> Result<(), LinkError> {
        if self.is_tcp() {
            return Err(LinkError::Tcp("a message without the segment (use send_turn)".into()));
        }
        self.send_message(msg)
    }

    /// Hands the turn over: `msg`, and on TCP the header and the rows in use of the arrays this
    /// side writes, from `seg`.
    pub fn send_turn(&mut self, msg: Message, seg: &Segment) -> Result<(), LinkError> {
        self.send_message(msg)?;
        if let Stream::Tcp { writes, .. } = self.stream {
            let t0 = Instant::now();
            crate::tcp::write_frame(self, seg, writes)?;
            self.frame_seconds += t0.elapsed().as_secs_f64();
        }
        Ok(())
    }

    fn send_message(&mut self, msg: Message) -> Result<(), LinkError> {
        // Everything written to shared memory before this call is visible to the peer after it.
        fence(Ordering::SeqCst);
        self.write_bytes(&msg.to_bytes())
    }

    pub(crate) fn write_bytes(&mut self, b: &[u8]) -> Result<(), LinkError> {
        match self.stream.write_all(b) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == ErrorKind::BrokenPipe || e.kind() == ErrorKind::ConnectionReset => {
                Err(LinkError::PeerClosed)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Blocks until a whole message arrives, the peer closes, `timeout` passes, or `interrupt`
    /// becomes true. Refused on a TCP link (see [`Link::send`]): use [`Link::recv_turn`].
    pub fn recv(&mut self, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<Message, LinkError> {
        if self.is_tcp() {
            return Err(LinkError::Tcp("a message without the segment (use recv_turn)".into()));
        }
        self.recv_message(Instant::now() + timeout, timeout, interrupt)
    }

    /// Takes the turn: as [`Link::recv`], and on TCP the header and the other side's rows that
    /// follow the message, into `seg`, within the same deadline.
    pub fn recv_turn(&mut self, timeout: Duration, interrupt: Option<&AtomicBool>, seg: &mut Segment) -> Result<Message, LinkError> {
        let deadline = Instant::now() + timeout;
        let msg = self.recv_message(deadline, timeout, interrupt)?;
        if let Stream::Tcp { writes, .. } = self.stream {
            let theirs = match writes {
                Direction::ToPeer => Direction::FromPeer,
                Direction::FromPeer => Direction::ToPeer,
            };
            let t0 = Instant::now();
            crate::tcp::read_frame(self, seg, theirs, deadline, timeout, interrupt)?;
            self.frame_seconds += t0.elapsed().as_secs_f64();
        }
        Ok(msg)
    }

    fn recv_message(&mut self, deadline: Instant, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<Message, LinkError> {
        let mut buf = [0u8; 16];
        self.read_exact_by(&mut buf, deadline, timeout, interrupt)?;
        fence(Ordering::SeqCst);
        Ok(Message::from_bytes(&buf))
    }

    /// Fills `buf` unless the peer closes, `deadline` passes or `interrupt` becomes true.
    pub(crate) fn read_exact_by(&mut self, buf: &mut [u8], deadline: Instant, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<(), LinkError> {
        let mut have = 0;
        while have < buf.len() {
            if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return Err(LinkError::Interrupted);
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(LinkError::TimedOut(timeout));
            }
            self.stream.set_read_timeout(Some(POLL_SLICE.min(deadline - now).max(Duration::from_millis(1))))?;
            match self.stream.read(&mut buf[have..]) {
                Ok(0) => return Err(LinkError::PeerClosed),
                Ok(n) => have += n,
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
                Err(e) if e.kind() == ErrorKind::ConnectionReset => return Err(LinkError::PeerClosed),
                Err(e) => return Err(e.into()),
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layout::Kind;

    #[test]
    fn closed_peer_is_eof_not_a_hang() {
        let (mut a, b) = Link::pair().unwrap();
        drop(b);
        let t = Instant::now();
        assert!(matches!(a.recv(Duration::from_secs(10), None), Err(LinkError::PeerClosed)));
        assert!(t.elapsed() < Duration::from_secs(1));
    }

    #[test]
    fn silent_peer_times_out() {
        let (mut a, _b) = Link::pair().unwrap();
        assert!(matches!(a.recv(Duration::from_millis(120), None), Err(LinkError::TimedOut(_))));
    }

    #[test]
    fn a_rank_reaches_its_own_listener() {
        let base = format!("tandem-test-{}", std::process::id());
        let l = Listener::bind(&rank_name(&base, 1)).unwrap();
        // Only this test reads the variable, so setting it cannot race another test.
        std::env::set_var(ENV_CHANNEL_SOCKET, &base);
        let mut peer = Link::connect_rank(1).unwrap();
        let mut ours = l.accept_within(Duration::from_secs(5), None, &mut || true).unwrap();
        peer.send(Message { kind: Kind::Hello as u32, status: 0, value: 7 }).unwrap();
        assert_eq!(ours.recv(Duration::from_secs(1), None).unwrap().value, 7);
        assert!(Link::connect_rank(0).is_err(), "rank 0 has no listener");
    }

    #[test]
    fn a_launcher_that_died_ends_the_accept() {
        let l = Listener::bind(&format!("tandem-test-dead-{}", std::process::id())).unwrap();
        let t = Instant::now();
        assert!(matches!(l.accept_within(Duration::from_secs(10), None, &mut || false), Err(LinkError::PeerClosed)));
        assert!(t.elapsed() < Duration::from_secs(1));
    }

    #[test]
    fn message_roundtrip() {
        let (mut a, b) = Link::pair().unwrap();
        let mut b = Link::new(Stream::Unix(UnixStream::from(b)));
        b.send(Message { kind: Kind::Done as u32, status: -3, value: 1 << 40 }).unwrap();
        let m = a.recv(Duration::from_secs(1), None).unwrap();
        assert_eq!(m.kind(), Some(Kind::Done));
        assert_eq!((m.status, m.value), (-3, 1 << 40));
    }
}
