// SPDX-License-Identifier: GPL-3.0-or-later
//! The channel over TCP (`coupling.transport`) on the real codes, over loopback: the same bytes
//! cross as through shared memory, so a run gives the same series, digit for digit (the packed
//! bed with both peers over TCP; two LIGGGHTS ranks over TCP with OpenFOAM on shared memory); a
//! peer killed mid-run ends the run naming it, with no process left; an address tandem cannot
//! listen on, a malformed value, and a bridge that cannot reach its address are clear errors.

use std::path::{Path, PathBuf};
use std::time::Duration;
use tandem_tests::*;

fn run_ok(case: &Path, out: &Path) {
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(o.status.success(), "tandem run failed:\n{t}");
}

/// `case` with `transport = <value>` added to its [coupling] table.
fn with_transport(case: &Path, value: &str) {
    edit(case, &[("[coupling]\n", &format!("[coupling]\ntransport = {value}\n"))]);
}

/// The CI packed bed (4000 spheres, divided void fraction, implicit drag: every DEM and fluid
/// array crosses) for 20 CFD steps, without its check (which is for the whole ramp).
fn short_packed_bed(test: &str) -> PathBuf {
    let case = tutorial_copy(test, "packedBed", "ci.toml", &[("end_time = 0.1", "end_time = 0.01")]);
    let text = std::fs::read_to_string(&case).unwrap();
    std::fs::write(&case, &text[..text.find("\n[check]").unwrap() + 1]).unwrap();
    case
}

#[test]
fn the_packed_bed_over_tcp_gives_the_shared_memory_series_exactly() {
    let shm = short_packed_bed("tcp-bed-shm");
    let tcp = short_packed_bed("tcp-bed-tcp");
    with_transport(&tcp, "\"tcp\"");
    let (out_shm, out_tcp) = (root_of(&shm).join("run"), root_of(&tcp).join("run"));
    run_ok(&shm, &out_shm);
    run_ok(&tcp, &out_tcp);
    // Exact: both runs hand the codes the same bytes in the same order (the test asserts the
    // transport changes nothing, so no tolerance); the series is printed with 11 digits.
    let a = std::fs::read_to_string(out_shm.join("series.csv")).unwrap();
    let b = std::fs::read_to_string(out_tcp.join("series.csv")).unwrap();
    assert_eq!(a.lines().count(), 21, "one row per CFD step plus the header");
    assert_eq!(a, b, "series over TCP differ from shared memory");
    let log = std::fs::read_to_string(out_tcp.join("log.tandemPisoFoam")).unwrap();
    assert!(log.contains("channel tcp://127.0.0.1:"), "OpenFOAM did not run over TCP:\n{}", &log[..log.len().min(3000)]);
}

/// Four isolated spheres of the settling tutorial, split over two LIGGGHTS ranks (as in
/// parallel_dem.rs, where the rank split is explained).
fn two_ranks(test: &str, end_time: &str) -> PathBuf {
    let spheres = "create_atoms    1 single 0.0465 0.0262 0.0465 units box
create_atoms    1 single 0.0535 0.0270 0.0465 units box
create_atoms    1 single 0.0465 0.0285 0.0535 units box
create_atoms    1 single 0.0535 0.0240 0.0535 units box";
    settling(
        test,
        &[("end_time = 0.15", &format!("end_time = {end_time}")), ("script = \"DEM/in.liggghts\"", "script = \"DEM/in.liggghts\"\nranks = 2")],
        &[
            ("create_atoms    1 single 0.05 0.025  0.05 units box", spheres),
            ("variable    vx equal vx[1]\nvariable    vy equal vy[1]\nvariable    vz equal vz[1]", "variable    vx equal 0\nvariable    vy equal 0\nvariable    vz equal 0"),
            ("atom_style      granular", "processors      1 2 1\natom_style      granular"),
        ],
    )
}

#[test]
fn two_dem_ranks_over_tcp_give_the_shared_memory_series_exactly() {
    let shm = two_ranks("tcp-ranks-shm", "0.05");
    let tcp = two_ranks("tcp-ranks-tcp", "0.05");
    with_transport(&tcp, "{ fluid = \"shm\", dem = \"tcp://127.0.0.1:0\" }");
    assert_two_ranks_give_the_same_series(&shm, &tcp);
}

/// Runs both cases (LIGGGHTS on 2 ranks) and asserts the second ran on 2 ranks and gave the
/// first's series byte for byte (exact, as above: the ranks' rows arrive in the same order over
/// either transport).
fn assert_two_ranks_give_the_same_series(shm: &Path, tcp: &Path) {
    let (out_shm, out_tcp) = (root_of(shm).join("run"), root_of(tcp).join("run"));
    run_ok(shm, &out_shm);
    run_ok(tcp, &out_tcp);
    let screen = std::fs::read_to_string(out_tcp.join("log.liggghts-screen")).unwrap();
    assert!(screen.contains("1 by 2 by 1 MPI processor grid"), "LIGGGHTS did not run on 2 ranks:\n{screen}");
    let a = std::fs::read_to_string(out_shm.join("series.csv")).unwrap();
    let b = std::fs::read_to_string(out_tcp.join("series.csv")).unwrap();
    assert_eq!(a.lines().count(), 51);
    assert_eq!(a, b, "series of {} differ from shared memory's", tcp.display());
}

/// As a cluster run would start them: mpirun reads the ranks' hosts from `dem.hostfile` (here
/// this host, by name, so that the test needs no other machine), the coupler listens on every
/// interface and the ranks get its address forwarded by `-x`. Same series as shared memory.
#[test]
fn dem_ranks_from_a_hostfile_reach_a_coupler_listening_on_every_interface() {
    let shm = two_ranks("tcp-hosts-shm", "0.05");
    let tcp = two_ranks("tcp-hosts-tcp", "0.05");
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap().trim().to_string();
    std::fs::write(tcp.parent().unwrap().join("hosts"), format!("# the ranks' hosts\n{host} slots=2\n")).unwrap();
    edit(&tcp, &[("ranks = 2", "ranks = 2\nhostfile = \"hosts\"")]);
    with_transport(&tcp, "{ fluid = \"shm\", dem = \"tcp://0.0.0.0:0\" }");
    assert_two_ranks_give_the_same_series(&shm, &tcp);
}

#[test]
fn a_peer_killed_over_tcp_ends_the_run_naming_it_and_leaves_nothing() {
    let case = settling("tcp-kill", &[("end_time = 0.15", "end_time = 60.0")], &[]);
    with_transport(&case, "\"tcp\"");
    let out = root_of(&case).join("run");
    let mut run = start(&case, &out);
    let tandem_pid = run.child.id();
    wait_for_rows(&out, 10);
    let victim = peer_pid(&out, "tandemPisoFoam");
    // Seconds: EOF on its TCP connection is immediate; the rest is the exit grace and the stop
    // of LIGGGHTS (the shared-memory fault tests allow the same 8 s).
    let err = kill_and_expect_failure(&mut run, victim, Duration::from_secs(8), "OpenFOAM");
    assert!(err.contains("OpenFOAM (tandemPisoFoam) died") && err.contains("signal: 9"), "message does not name the peer and its death:\n{err}");
    assert_failed_and_nothing_left(&out, tandem_pid);
}

#[test]
fn an_address_tandem_cannot_listen_on_names_the_key() {
    // 192.0.2.1 (TEST-NET-1, RFC 5737) is no address of this host: bind fails at once.
    let case = settling("tcp-bind", &[("end_time = 0.15", "end_time = 0.01")], &[]);
    with_transport(&case, "\"tcp://192.0.2.1:5000\"");
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success());
    assert!(t.contains("coupling.transport") && t.contains("cannot listen on 192.0.2.1:5000"), "{t}");
    let left = processes_with(out.to_str().unwrap());
    assert!(left.is_empty(), "processes left behind: {left:?}");
}

#[test]
fn a_malformed_transport_is_refused_naming_the_key() {
    for (value, key) in [("\"tcp://nohost\"", "coupling.transport"), ("{ dem = \"udp\" }", "coupling.transport.dem")] {
        let case = settling("tcp-malformed", &[], &[]);
        with_transport(&case, value);
        let (o, t) = run(&["check", case.to_str().unwrap()]);
        assert!(!o.status.success(), "{value} accepted");
        assert!(t.contains(key) && t.contains("tcp://HOST:PORT"), "{value}: {t}");
    }
}

#[test]
fn a_bridge_that_cannot_reach_its_address_says_so() {
    // A port nobody listens on: bind one, note it, let it go.
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let case = settling("tcp-unreachable", &[], &[]);
    let dem = case.parent().unwrap().join("DEM");
    let o = std::process::Command::new(bin("liggghts-bridge"))
        .args(["--in", dem.join("in.liggghts").to_str().unwrap(), "--log", dem.join("log.liggghts").to_str().unwrap()])
        .current_dir(&dem)
        .env("TANDEM_CHANNEL_TCP", format!("127.0.0.1:{port}"))
        .output()
        .unwrap();
    let t = text(&o);
    assert!(!o.status.success());
    assert!(t.contains(&format!("TANDEM_CHANNEL_TCP=127.0.0.1:{port}")) && t.contains("cannot connect"), "{t}");
}
