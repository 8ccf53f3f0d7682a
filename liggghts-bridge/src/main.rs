// SPDX-License-Identifier: GPL-3.0-or-later
//! `liggghts-bridge`: runs a LIGGGHTS input script through libliggghts and, when started by the
//! tandem coupler (TANDEM_SHM and TANDEM_CHANNEL_FD set), serves the DEM channel. See README.md.

mod cli;
mod clumps;
mod error;
mod ffi;
mod lammps;
mod serve;

use error::BridgeError;
use lammps::{Lammps, Output};
use tandem_channel::{rank_name, Link, Segment, ENV_CHANNEL_SOCKET, ENV_SHM};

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
    if shm.is_some() {
        die_with_parent();
    }
    let args = cli::parse(std::env::args().skip(1))?;
    // Attach to the coupler before starting LIGGGHTS, so a bad hand-over fails in milliseconds.
    let channel = match (&shm, mpi_rank()?) {
        // Under mpirun every rank serves its own local spheres through a channel of its own.
        (Some(name), Some(rank)) => Some((Segment::open(&rank_name(name, rank))?, Link::connect_rank(rank)?)),
        (Some(name), None) => Some((Segment::open(name)?, Link::from_env()?)),
        (None, _) => None,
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
            link.send(tandem_channel::Message::new(tandem_channel::Kind::Bye, 0))?;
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
    if std::env::var_os(ENV_CHANNEL_SOCKET).is_none() {
        return Ok(None);
    }
    for var in ["OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"] {
        if let Ok(v) = std::env::var(var) {
            return v.trim().parse().map(Some).map_err(|_| BridgeError::Usage(format!("{var} = '{v}' is not a rank number")));
        }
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
