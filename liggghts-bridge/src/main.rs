// SPDX-License-Identifier: GPL-3.0-or-later
//! `liggghts-bridge`: runs a LIGGGHTS input script through libliggghts and, when started by the
//! tandem coupler (TANDEM_SHM and TANDEM_CHANNEL_FD or TANDEM_CHANNEL_SOCKET set, or
//! TANDEM_CHANNEL_TCP for a coupler reached over TCP), serves the DEM channel. See README.md.

mod cli;
mod clumps;
mod clumps_gathered;
mod error;
mod ffi;
mod lammps;
mod serve;

use error::BridgeError;
use lammps::{Lammps, Output};
use tandem_channel::{rank_name, Link, Segment, ENV_CHANNEL_SOCKET, ENV_CHANNEL_TCP, ENV_SHM};

/// How long a bridge reaching the coupler over TCP tries to connect and receive its segment.
const CONNECT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

fn main() {
    if let Err(e) = run() {
        flush_c_stdio();
        eprintln!("liggghts-bridge: ERROR: {e}");
        lammps::finalize_mpi();
        std::process::exit(e.code());
    }
}

fn run() -> Result<(), BridgeError> {
    let shm = std::env::var(ENV_SHM).ok();
    let tcp = std::env::var(ENV_CHANNEL_TCP).ok();
    if shm.is_some() || tcp.is_some() {
        die_with_parent();
    }
    let args = cli::parse(std::env::args().skip(1))?;
    // Attach to the coupler before starting LIGGGHTS, so a bad hand-over fails in milliseconds.
    let channel = match (&tcp, &shm, mpi_rank()?) {
        // Over TCP a serial bridge is rank 0; the coupler sends the segment's layout.
        (Some(address), _, rank) => Some(
            Link::connect_tcp(address, rank.unwrap_or(0), CONNECT_TIMEOUT)
                .map(|(link, seg)| (seg, link))
                .map_err(|e| BridgeError::Usage(format!("{ENV_CHANNEL_TCP}={address}: {e}")))?,
        ),
        // Under mpirun every rank serves its own local spheres through a channel of its own.
        (None, Some(name), Some(rank)) => Some((Segment::open(&rank_name(name, rank))?, Link::connect_rank(rank)?)),
        (None, Some(name), None) => Some((Segment::open(name)?, Link::from_env()?)),
        (None, None, _) => None,
    };
    // LIGGGHTS would exit(1) with a terse message on an unreadable script: check it here.
    std::fs::File::open(&args.script)
        .map_err(|source| BridgeError::Script { path: args.script.display().to_string(), source })?;
    std::env::set_current_dir(&args.workdir)
        .map_err(|source| BridgeError::Workdir { path: args.workdir.display().to_string(), source })?;
    let out = Output {
        log: args.log.display().to_string(),
        screen: args.screen.as_ref().map(|s| s.display().to_string()),
    };
    let mut lmp = Lammps::open(&out)?;
    lmp.file(&args.script)?;
    flush_c_stdio();
    match channel {
        None => {
            flush_c_stdio();
            eprintln!(
                "liggghts-bridge: script done: {} spheres, dt {} s, time {} s",
                lmp.nlocal()?,
                lmp.dt()?,
                lmp.time()?
            );
            lmp.close();
        }
        Some((mut seg, mut link)) => {
            serve::Server::new(args.run_style).serve(&mut lmp, &mut seg, &mut link)?;
            // Close first (flushes dumps and the log), then tell the coupler.
            lmp.close();
            link.send_turn(tandem_channel::Message::new(tandem_channel::Kind::Bye, 0), &seg)?;
        }
    }
    Ok(())
}

/// LIGGGHTS writes its screen through C stdio (buffered when stdout is a file): flush it so that
/// our own messages land after it in a shared log.
/// This process's rank when the coupler started it under mpirun (it then names the channel
/// socket in the environment); the launcher's own variable says which rank we are (Open MPI,
/// PMIx, MPICH/Hydra).
fn mpi_rank() -> Result<Option<usize>, BridgeError> {
    let tcp = std::env::var_os(ENV_CHANNEL_TCP).is_some();
    if std::env::var_os(ENV_CHANNEL_SOCKET).is_none() && !tcp {
        return Ok(None);
    }
    for var in ["OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"] {
        if let Ok(v) = std::env::var(var) {
            return v.trim().parse().map(Some).map_err(|_| BridgeError::Usage(format!("{var} = '{v}' is not a rank number")));
        }
    }
    if tcp {
        return Ok(None);
    }
    Err(BridgeError::Usage(format!(
        "{ENV_CHANNEL_SOCKET} is set but no MPI rank variable (OMPI_COMM_WORLD_RANK, PMIX_RANK, PMI_RANK): start the bridge under mpirun"
    )))
}

fn flush_c_stdio() {
    // SAFETY: fflush(NULL) flushes every open C output stream; no Rust state is involved.
    unsafe { libc::fflush(std::ptr::null_mut()) };
}

/// The bridge must never outlive the coupler: ask for SIGKILL when the parent goes away, and exit
/// at once if that already happened before the request.
fn die_with_parent() {
    // SAFETY: prctl(PR_SET_PDEATHSIG) only sets a flag on this process; getppid cannot fail.
    unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL as libc::c_ulong, 0, 0, 0);
        if libc::getppid() == 1 {
            libc::_exit(9);
        }
    }
}
