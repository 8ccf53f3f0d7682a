// SPDX-License-Identifier: GPL-3.0-or-later
//! Ranks on other hosts: `dem.hostfile` / `fluid.hostfile` hand mpirun an Open MPI hostfile, and
//! the variables the ranks need (the channel's TCP address, the codes' settings) are forwarded to
//! them with `-x` (Open MPI passes a remote rank nothing of mpirun's environment otherwise).
//!
//! What the hosts must share is the user's: the same paths for the binaries and the run directory
//! (a shared file system: the ranks read the case and write their logs there). tandem checks what
//! it can before anything starts: the file, that the code runs on mpirun at all, and that ranks on
//! another host can reach the coupler (a TCP channel on an address other than loopback).

use crate::case::{Case, CaseError, Transport};
use std::path::PathBuf;

/// The two codes that can run on several ranks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Code {
    Dem,
    Fluid,
}

impl Code {
    fn key(self) -> &'static str {
        match self {
            Code::Dem => "dem.hostfile",
            Code::Fluid => "fluid.hostfile",
        }
    }
}

/// The code's hostfile (absolute), if the case gives one.
pub fn hostfile(case: &Case, code: Code) -> Option<PathBuf> {
    let h = match code {
        Code::Dem => case.spec.dem.hostfile.as_ref(),
        Code::Fluid => case.spec.fluid.hostfile.as_ref(),
    }?;
    Some(if h.is_absolute() { h.clone() } else { case.dir.join(h) })
}

/// The checks that need no process, for both codes.
pub fn check(case: &Case) -> Result<(), CaseError> {
    for code in [Code::Dem, Code::Fluid] {
        check_one(case, code)?;
    }
    Ok(())
}

fn check_one(case: &Case, code: Code) -> Result<(), CaseError> {
    let Some(file) = hostfile(case, code) else { return Ok(()) };
    let invalid = |what: String| CaseError::Invalid { file: case.file.clone(), key: code.key().into(), what };
    let (ranks, ranks_key) = match code {
        Code::Dem => (case.spec.dem.ranks, "dem.ranks"),
        Code::Fluid => (case.spec.fluid.ranks, "fluid.ranks"),
    };
    if ranks < 2 {
        return Err(invalid(format!("given, but {ranks_key} = {ranks}: a serial code is started directly, not by mpirun; set {ranks_key} > 1 or remove the key")));
    }
    let text = std::fs::read_to_string(&file).map_err(|e| invalid(format!("{}: {e}", file.display())))?;
    let hosts = hosts_of(&text);
    if hosts.is_empty() {
        return Err(invalid(format!("{} names no host: expected lines like 'node1 slots=2'", file.display())));
    }
    let remote: Vec<&str> = hosts.iter().map(String::as_str).filter(|h| !is_this_host(h)).collect();
    if remote.is_empty() {
        return Ok(());
    }
    match case.spec.coupling.transport.for_peer(code == Code::Fluid) {
        Ok(Transport::Shm) => Err(invalid(format!(
            "{} names {}, but its ranks' channel is shared memory, which only this host has: set coupling.transport to \"tcp://<an address of this host the others reach>:<port>\" (\"tcp://0.0.0.0:0\": every interface, any port)",
            file.display(),
            remote.join(", ")
        ))),
        Ok(Transport::Tcp(addr)) if is_loopback(&addr) => Err(invalid(format!(
            "{} names {}, but coupling.transport listens on {addr}, which other hosts cannot reach: use \"tcp://<an address of this host they reach>:<port>\" or \"tcp://0.0.0.0:0\"",
            file.display(),
            remote.join(", ")
        ))),
        // A malformed transport is coupling.transport's error, reported by its own check.
        _ => Ok(()),
    }
}

/// The host names of an Open MPI hostfile (first word of each line, comments and blanks skipped).
fn hosts_of(text: &str) -> Vec<String> {
    text.lines().map(|l| l.split('#').next().unwrap_or("").trim()).filter_map(|l| l.split_whitespace().next()).map(str::to_string).collect()
}

fn is_this_host(h: &str) -> bool {
    matches!(h, "localhost" | "127.0.0.1" | "::1") || this_host_name().is_some_and(|n| n == h || n.split('.').next() == Some(h))
}

fn this_host_name() -> Option<String> {
    std::fs::read_to_string("/proc/sys/kernel/hostname").ok().map(|s| s.trim().to_string())
}

fn is_loopback(addr: &str) -> bool {
    let host = addr.rsplit_once(':').map_or(addr, |(h, _)| h).trim_matches(['[', ']']);
    host == "localhost" || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

/// mpirun options for `code`: its hostfile, and `-x NAME` for every variable in `forward`.
pub fn mpirun_options(case: &Case, code: Code, forward: &[&str]) -> Vec<std::ffi::OsString> {
    let mut a: Vec<std::ffi::OsString> = vec![];
    if let Some(h) = hostfile(case, code) {
        a.extend(["--hostfile".into(), h.into_os_string()]);
    }
    for v in forward {
        a.extend(["-x".into(), (*v).into()]);
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(dir: &std::path::Path, extra_dem: &str, transport: &str, hosts: &str) -> Result<(), CaseError> {
        std::fs::write(dir.join("hosts"), hosts).unwrap();
        std::fs::create_dir_all(dir.join("CFD/system")).unwrap();
        std::fs::write(dir.join("CFD/system/controlDict"), "").unwrap();
        std::fs::write(dir.join("in.x"), "").unwrap();
        let text = format!(
            "[case]\nname = \"h\"\n[fluid]\ncase_dir = \"CFD\"\nrho = 1.0\n[dem]\nscript = \"in.x\"\n{extra_dem}\n[coupling]\ninterval = 1\nend_time = 1.0\ntransport = {transport}\n"
        );
        let c = Case::from_str(&text, &dir.join("case.toml"))?;
        check(&c)
    }

    #[test]
    fn hostfiles_are_checked_before_anything_starts() {
        let dir = std::env::temp_dir().join(format!("tandem-hostfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let key_error = |r: Result<(), CaseError>, needle: &str| {
            let e = r.expect_err("must be refused").to_string();
            assert!(e.contains("dem.hostfile") && e.contains(needle), "{e}");
        };
        // Fine: this host only (any transport), or another host over a reachable TCP address.
        case(&dir, "ranks = 2\nhostfile = \"hosts\"", "\"shm\"", "localhost slots=2\n").unwrap();
        case(&dir, "ranks = 2\nhostfile = \"hosts\"", "\"tcp://0.0.0.0:0\"", "# cluster\nnode7 slots=2\n").unwrap();
        key_error(case(&dir, "hostfile = \"hosts\"", "\"shm\"", "localhost\n"), "dem.ranks = 1");
        key_error(case(&dir, "ranks = 2\nhostfile = \"nowhere\"", "\"shm\"", ""), "nowhere");
        key_error(case(&dir, "ranks = 2\nhostfile = \"hosts\"", "\"shm\"", "# nothing\n\n"), "names no host");
        key_error(case(&dir, "ranks = 2\nhostfile = \"hosts\"", "\"shm\"", "node7 slots=2\n"), "shared memory");
        key_error(case(&dir, "ranks = 2\nhostfile = \"hosts\"", "\"tcp\"", "node7 slots=2\n"), "127.0.0.1:0");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn loopback_addresses() {
        assert!(is_loopback("127.0.0.1:0") && is_loopback("localhost:5000") && is_loopback("[::1]:7"));
        assert!(!is_loopback("0.0.0.0:0") && !is_loopback("10.1.2.3:5000") && !is_loopback("node1:5000"));
    }
}
