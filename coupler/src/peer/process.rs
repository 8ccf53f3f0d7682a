// SPDX-License-Identifier: GPL-3.0-or-later
use super::error::{log_tail, PeerError};
use super::hang::HangPolicy;
use std::ffi::OsString;
use std::os::fd::{AsRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tandem_channel::{rank_name, Kind, Link, LinkError, Listener, Message, Segment, TcpRendezvous, ENV_CHANNEL_FD, ENV_CHANNEL_SOCKET, ENV_CHANNEL_TCP, ENV_SHM};

const TAIL_LINES: usize = 15;
/// How long a peer that closed its channel gets to finish exiting before it is killed.
const EXIT_GRACE: Duration = Duration::from_secs(3);

/// How to start one peer.
#[derive(Debug, Clone)]
pub struct PeerSpec {
    /// Names the code in every message, e.g. "OpenFOAM (tandemPisoFoam)".
    pub label: String,
    pub program: PathBuf,
    pub args: Vec<OsString>,
    pub cwd: PathBuf,
    pub env: Vec<(String, String)>,
    /// stdout and stderr of the peer go here.
    pub log: PathBuf,
}

/// Where the ranks of a peer find their channels.
pub enum Rendezvous {
    /// Rank r opens the segment `rank_name(shm_base, r)` and connects to the abstract socket
    /// `rank_name(socket, r)`.
    Unix { shm_base: String, socket: String },
    /// Every rank connects to this listener and names its rank; each side keeps a private copy
    /// of the rank's segment (tandem_channel::tcp). `key` is the case key that chose it, for
    /// the messages.
    Tcp { listener: TcpRendezvous, key: &'static str },
}

pub struct Peer {
    pub label: String,
    pub seg: Segment,
    child: Option<Child>,
    link: Link,
    log: PathBuf,
    hang: HangPolicy,
    /// `status` of the last DONE (a fluid peer's [`tandem_channel::layout::done_status`] bits).
    last_status: i32,
    /// When the STEP awaiting its DONE was sent.
    step_started: Option<Instant>,
}

impl Peer {
    /// Starts the peer attached to `seg`. The child gets the segment name and its socket end in
    /// the environment, dies with us (PR_SET_PDEATHSIG) and runs in its own process group so a
    /// terminal Ctrl-C reaches only the coupler, which then stops it in order.
    pub fn spawn(spec: &PeerSpec, seg: Segment, hang: HangPolicy) -> Result<Peer, PeerError> {
        let spawn_err = |source| PeerError::Spawn { label: spec.label.clone(), program: spec.program.clone(), source };
        let (link, child_end): (Link, OwnedFd) = Link::pair().map_err(|e| match e {
            LinkError::Io(io) => spawn_err(io),
            other => spawn_err(std::io::Error::other(other.to_string())),
        })?;
        let child_fd = child_end.as_raw_fd();
        let mut cmd = command(spec, &[(ENV_SHM, seg.name()), (ENV_CHANNEL_FD, &child_fd.to_string())], Some(child_fd)).map_err(spawn_err)?;
        let child = cmd.spawn().map_err(spawn_err)?;
        drop(child_end); // only the child holds it now: its death becomes EOF on our end
        Ok(Peer { label: spec.label.clone(), seg, child: Some(child), link, log: spec.log.clone(), hang, last_status: 0, step_started: None })
    }

    /// Starts a launcher (mpirun, or the peer itself for one rank over TCP) whose rank r
    /// reaches `segs[r]` through `rendezvous`; returns one peer per rank, rank 0 holding the
    /// process. Waits for every rank to connect (a launcher that exits first ends the wait).
    pub fn spawn_ranks(spec: &PeerSpec, segs: Vec<Segment>, rendezvous: Rendezvous, hang: HangPolicy, startup: Duration, interrupt: Option<&AtomicBool>) -> Result<Vec<Peer>, PeerError> {
        let spawn_err = |source| PeerError::Spawn { label: spec.label.clone(), program: spec.program.clone(), source };
        let link_err = |e: LinkError| spawn_err(std::io::Error::other(e.to_string()));
        let n = segs.len();
        let rank_label = |r: usize| if n == 1 { spec.label.clone() } else { format!("{}, MPI rank {r} of {n}", spec.label) };
        let listeners: Vec<Listener> = match &rendezvous {
            Rendezvous::Unix { socket, .. } => (0..n).map(|r| Listener::bind(&rank_name(socket, r))).collect::<Result<_, _>>().map_err(link_err)?,
            Rendezvous::Tcp { .. } => vec![],
        };
        let vars: Vec<(&str, &str)> = match &rendezvous {
            Rendezvous::Unix { shm_base, socket } => vec![(ENV_SHM, shm_base), (ENV_CHANNEL_SOCKET, socket)],
            Rendezvous::Tcp { listener, .. } => vec![(ENV_CHANNEL_TCP, listener.address())],
        };
        let mut cmd = command(spec, &vars, None).map_err(spawn_err)?;
        let mut child = cmd.spawn().map_err(spawn_err)?;
        let mut links: Vec<Option<Link>> = (0..n).map(|_| None).collect();
        let deadline = Instant::now() + startup;
        for r in 0..n {
            let mut alive = || matches!(child.try_wait(), Ok(None));
            let left = deadline.saturating_duration_since(Instant::now());
            let got = match &rendezvous {
                Rendezvous::Unix { .. } => listeners[r].accept_within(startup, interrupt, &mut alive).map(|l| (r, l)),
                Rendezvous::Tcp { listener, .. } => listener.accept_within(left, interrupt, &mut alive).and_then(|(rank, mut link)| match links.get(rank) {
                    Some(None) => link.offer_segment(&segs[rank]).map(|()| (rank, link)),
                    _ => Err(LinkError::Tcp(format!("a peer connected as rank {rank}, which is out of 0..{n} or connected already"))),
                }),
            };
            match got {
                Ok((rank, link)) => links[rank] = Some(link),
                Err(e) => {
                    let via = match &rendezvous {
                        Rendezvous::Unix { .. } => String::new(),
                        Rendezvous::Tcp { listener, key } => format!(" (over TCP to {}, {key})", listener.address()),
                    };
                    let label = rank_label(links.iter().position(Option::is_none).unwrap_or(r));
                    return Err(launch_failed(&mut child, e, label, &via, &spec.log));
                }
            }
        }
        let mut child = Some(child);
        let peers = segs
            .into_iter()
            .zip(links.into_iter().flatten())
            .enumerate()
            .map(|(r, (seg, link))| Peer { label: rank_label(r), seg, child: child.take(), link, log: spec.log.clone(), hang: hang.clone(), last_status: 0, step_started: None })
            .collect();
        Ok(peers)
    }

    /// Cumulative seconds of this peer's turns that were copying, not solving: the peer's own
    /// copies to and from its segment (header.peer_copy_seconds) plus, over TCP, our streaming
    /// of the frames.
    pub fn exchange_seconds(&self) -> f64 {
        self.seg.header().peer_copy_seconds + self.link.frame_seconds()
    }

    /// Whether this peer holds the process (a rank other than 0 of an MPI peer does not).
    pub fn holds_process(&self) -> bool {
        self.child.is_some()
    }

    pub fn log_path(&self) -> &std::path::Path {
        &self.log
    }

    pub fn send(&mut self, msg: Message) -> Result<(), PeerError> {
        match self.link.send_turn(msg, &self.seg) {
            Ok(()) => Ok(()),
            Err(LinkError::PeerClosed) => Err(self.died()),
            Err(e) => Err(PeerError::Protocol { label: self.label.clone(), what: e.to_string() }),
        }
    }

    /// Waits for a message of `kind`; a peer's ERROR, death, silence beyond the hang limit or our
    /// interrupt end the wait.
    pub fn expect(&mut self, kind: Kind, interrupt: Option<&AtomicBool>) -> Result<Message, PeerError> {
        self.expect_within(kind, self.hang.limit(), interrupt)
    }

    /// As [`Peer::expect`] with its own deadline (start-up may take much longer than a step).
    pub fn expect_within(&mut self, kind: Kind, timeout: Duration, interrupt: Option<&AtomicBool>) -> Result<Message, PeerError> {
        match self.link.recv_turn(timeout, interrupt, &mut self.seg) {
            Ok(m) if m.kind() == Some(kind) => Ok(m),
            Ok(m) if m.kind() == Some(Kind::Error) => {
                let message = self.seg.message();
                // Give it a moment to exit so its log is complete.
                self.wait_exit(EXIT_GRACE);
                Err(PeerError::Reported {
                    label: self.label.clone(),
                    message: if message.is_empty() { format!("error code {}", m.status) } else { message },
                    log: self.log.clone(),
                    tail: log_tail(&self.log, TAIL_LINES),
                })
            }
            Ok(m) => Err(PeerError::Protocol {
                label: self.label.clone(),
                what: format!("expected {kind:?}, got message kind {} (value {})", m.kind, m.value),
            }),
            Err(LinkError::PeerClosed) => Err(self.died()),
            Err(LinkError::TimedOut(waited)) => Err(self.hung(waited, waited != self.hang.limit())),
            Err(LinkError::Interrupted) => Err(PeerError::Interrupted),
            Err(e) => Err(PeerError::Protocol { label: self.label.clone(), what: e.to_string() }),
        }
    }

    /// Kills the peer, silent for `waited`, and says so: against the step-based hang limit, or
    /// (`fixed_limit`) against the one for start-up and final output.
    pub(super) fn hung(&mut self, waited: Duration, fixed_limit: bool) -> PeerError {
        self.kill();
        PeerError::Hung {
            label: self.label.clone(),
            waited,
            why: if fixed_limit { "\n  (the limit for start-up and final output, coupling.startup_timeout_s)".into() } else { self.hang.explain() },
            log: self.log.clone(),
            tail: log_tail(&self.log, TAIL_LINES),
        }
    }

    /// Sends STEP and waits for DONE; returns the rows the peer now has. The step's duration
    /// sets the hang limit of the next ones.
    pub fn step(&mut self, index: u64, interrupt: Option<&AtomicBool>) -> Result<u64, PeerError> {
        self.start_step(index)?;
        self.finish_step(interrupt)
    }

    /// The first half of [`Peer::step`]: STEP is sent, the peer works while we do something else.
    pub fn start_step(&mut self, index: u64) -> Result<(), PeerError> {
        self.seg.header_mut().step = index;
        self.step_started = Some(Instant::now());
        self.send(Message::new(Kind::Step, index))
    }

    /// The second half of [`Peer::step`]: waits for DONE; returns the rows the peer now has.
    pub fn finish_step(&mut self, interrupt: Option<&AtomicBool>) -> Result<u64, PeerError> {
        let done = self.expect(Kind::Done, interrupt)?;
        if let Some(t0) = self.step_started.take() {
            self.hang.record_step(t0.elapsed());
        }
        self.last_status = done.status;
        Ok(done.value)
    }

    /// Counts a step's duration into the hang limit (a group that stepped its ranks itself).
    pub(super) fn record_step(&mut self, took: Duration) {
        self.hang.record_step(took);
    }

    /// How long a step may take before the peer counts as hung.
    pub(super) fn hang_limit(&self) -> Duration {
        self.hang.limit()
    }

    pub(super) fn link_fd(&self) -> i32 {
        self.link.raw_fd()
    }

    /// `status` of the last DONE (what the step did besides stepping).
    pub fn last_status(&self) -> i32 {
        self.last_status
    }

    /// Has the DEM peer execute one command (CFDEM liggghtsCommands); returns its rows after it.
    pub fn execute(&mut self, command: &str, interrupt: Option<&AtomicBool>) -> Result<u64, PeerError> {
        self.seg.set_message(command);
        self.send(Message::new(Kind::Execute, 0))?;
        Ok(self.expect(Kind::Done, interrupt)?.value)
    }

    /// Orderly end: STOP, BYE, exit status 0. The peer writes its final output first, so the
    /// wait is the start-up limit, not a step's.
    pub fn stop(&mut self, limit: Duration) -> Result<(), PeerError> {
        self.send(Message::new(Kind::Stop, 0))?;
        self.expect_within(Kind::Bye, limit, None)?;
        self.await_exit(Duration::from_secs(30))
    }

    /// After BYE: the process exits with status 0 within `limit`, or is killed and reported.
    pub(super) fn await_exit(&mut self, limit: Duration) -> Result<(), PeerError> {
        match self.wait_exit(limit) {
            Some(st) if st.success() => Ok(()),
            Some(st) => Err(PeerError::Died {
                label: self.label.clone(),
                status: st.to_string(),
                log: self.log.clone(),
                tail: log_tail(&self.log, TAIL_LINES),
            }),
            None => {
                self.kill();
                Err(PeerError::Hung {
                    label: self.label.clone(),
                    waited: limit,
                    why: "\n  (it said BYE but did not exit)".into(),
                    log: self.log.clone(),
                    tail: log_tail(&self.log, TAIL_LINES),
                })
            }
        }
    }

    fn died(&mut self) -> PeerError {
        let status = match self.wait_exit(EXIT_GRACE) {
            Some(st) => st.to_string(),
            None if self.child.is_none() => "this rank closed its channel (the MPI job is stopped)".into(),
            None => {
                self.kill();
                "closed its channel but did not exit; killed".into()
            }
        };
        PeerError::Died { label: self.label.clone(), status, log: self.log.clone(), tail: log_tail(&self.log, TAIL_LINES) }
    }

    /// Reaps the child if it exits within `grace`.
    pub(super) fn wait_exit(&mut self, grace: Duration) -> Option<std::process::ExitStatus> {
        let child = self.child.as_mut()?;
        let end = Instant::now() + grace;
        loop {
            match child.try_wait() {
                Ok(Some(st)) => {
                    self.child = None;
                    return Some(st);
                }
                Ok(None) if Instant::now() < end => std::thread::sleep(Duration::from_millis(10)),
                _ => return None,
            }
        }
    }

    /// Kills and reaps the child (no zombie, no orphan).
    pub fn kill(&mut self) {
        if let Some(mut child) = self.child.take() {
            // The child leads its own process group (setpgid in spawn): the group takes a
            // launcher's ranks along, should they outlive it a moment.
            // SAFETY: plain kill(2); the child is not reaped yet, so its pid cannot be reused.
            unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
            let _ = child.kill();
            let _ = child.wait();
        }
    }

    pub fn pid(&self) -> Option<u32> {
        self.child.as_ref().map(|c| c.id())
    }
}

/// A launcher whose rank did not connect: reaped (or killed) before saying why, so nothing
/// outlives the error.
fn launch_failed(child: &mut Child, e: LinkError, label: String, via: &str, log: &std::path::Path) -> PeerError {
    let end = Instant::now() + EXIT_GRACE;
    let status = loop {
        match child.try_wait() {
            Ok(Some(st)) => break Some(st),
            Ok(None) if Instant::now() < end && matches!(e, LinkError::PeerClosed) => std::thread::sleep(Duration::from_millis(10)),
            _ => break None,
        }
    };
    if status.is_none() {
        // SAFETY: plain kill(2) on the not yet reaped child's process group.
        unsafe { libc::kill(-(child.id() as i32), libc::SIGKILL) };
        let _ = child.kill();
        let _ = child.wait();
    }
    match (e, status) {
        (LinkError::Interrupted, _) => PeerError::Interrupted,
        (LinkError::PeerClosed, Some(st)) => PeerError::Died { label, status: format!("{st} before its channel was connected{via}"), log: log.into(), tail: log_tail(log, TAIL_LINES) },
        (other, _) => PeerError::Protocol { label, what: format!("did not connect its channel{via}: {other}") },
    }
}

/// The child's command: log as stdout and stderr, `vars` and the spec's environment, dies with
/// us (PR_SET_PDEATHSIG), its own process group, and `keep_fd` surviving exec.
fn command(spec: &PeerSpec, vars: &[(&str, &str)], keep_fd: Option<i32>) -> std::io::Result<Command> {
    let log = std::fs::OpenOptions::new().create(true).append(true).open(&spec.log)?;
    let log2 = log.try_clone()?;
    let mut cmd = Command::new(&spec.program);
    cmd.args(&spec.args).current_dir(&spec.cwd).stdin(Stdio::null()).stdout(Stdio::from(log)).stderr(Stdio::from(log2));
    for (k, v) in vars {
        cmd.env(k, v);
    }
    for (k, v) in &spec.env {
        cmd.env(k, v);
    }
    // SAFETY: only async-signal-safe libc calls between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL, 0, 0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            libc::setpgid(0, 0);
            // The socket end must survive exec: clear close-on-exec on it alone.
            if let Some(fd) = keep_fd {
                if libc::fcntl(fd, libc::F_SETFD, 0) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
            }
            Ok(())
        });
    }
    Ok(cmd)
}

impl Drop for Peer {
    fn drop(&mut self) {
        self.kill();
    }
}
