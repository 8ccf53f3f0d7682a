// SPDX-License-Identifier: GPL-3.0-or-later
//! Hang detection in seconds (issue 8, item 6) on the real codes: each peer of a settling run (and
//! one MPI rank of a decomposed fluid) is
//! frozen with SIGSTOP (it neither answers nor closes its socket) and, with no fixed
//! `coupling.timeout_s`, must be declared hung after max(5 s, 10 x its slowest step so far), and
//! say so. The settling steps take milliseconds, so the limit is the 5 s floor unless a loaded
//! machine slowed one step past 0.5 s (the message then states the longer limit and the step
//! that set it; the test checks the one against the other). Detection may come up to 4 s after
//! the limit (a loaded machine, the kill and the report).


use std::time::Duration;
use tandem_tests::*;

fn freeze(test: &str, needle: &str, label: &str) {
    freeze_in(test, &[], &[&format!("{label} hung: no reply within ")], |out| peer_pid(out, needle));
}

/// The limit the hang message states ("no reply within 5s; it was killed": a Duration's Debug).
fn stated_limit(err: &str) -> f64 {
    let at = err.find("no reply within ").unwrap_or_else(|| panic!("no stated limit in:\n{err}")) + "no reply within ".len();
    let text = &err[at..at + err[at..].find("; it was killed").unwrap_or_else(|| panic!("no kill reported in:\n{err}"))];
    match text.strip_suffix("ms") {
        Some(ms) => ms.parse::<f64>().unwrap() / 1e3,
        None => text.strip_suffix('s').unwrap_or_else(|| panic!("limit '{text}'")).parse().unwrap(),
    }
}

/// The slowest step and the floor the message gives as the reason for the limit.
fn limit_reason(err: &str) -> (f64, f64) {
    let number_after = |key: &str| -> f64 {
        let at = err.find(key).unwrap_or_else(|| panic!("'{key}' not in:\n{err}")) + key.len();
        err[at..].split(|c: char| !(c.is_ascii_digit() || c == '.')).next().unwrap().parse().unwrap()
    };
    (number_after("slowest step so far ("), number_after("), at least "))
}

/// As [`freeze`] on a settling case with `edits`; `victim` picks the process to freeze and the
/// report must contain each of `expected`.
fn freeze_in(test: &str, edits: &[(&str, &str)], expected: &[&str], victim: impl Fn(&std::path::Path) -> u32) -> String {
    let mut all = vec![("end_time = 0.15", "end_time = 60.0")];
    all.extend_from_slice(edits);
    let case = settling(test, &all, &[]);
    let out = root_of(&case).join("run");
    let mut b = start(&case, &out);
    let coupler = b.child.id();
    wait_for_rows(&out, 20);
    let victim = victim(&out);
    // SAFETY: plain kill(2) of a process this test found by its command line.
    assert_eq!(unsafe { libc::kill(victim as i32, libc::SIGSTOP) }, 0);
    let (status, took) = wait_exit(&mut b.child, Duration::from_secs(60));
    let err = std::fs::read_to_string(&b.stderr).unwrap();
    println!("{err}\n(exit after {took:?})");
    // SAFETY: as above; the process may already be gone (it was killed), then this is a no-op.
    unsafe { libc::kill(victim as i32, libc::SIGKILL) };
    assert!(!status.success());
    for e in expected {
        assert!(err.contains(e), "'{e}' not in:\n{err}");
    }
    assert!(err.contains("10 x its slowest step so far"), "the limit is explained:\n{err}");
    // The limit is max(floor, 10 x slowest step): the 5 s floor while the steps take under 0.5 s,
    // more on a machine loaded enough to slow one step past that. The slowest step is given to
    // the ms, so 10 x it to 5 ms.
    let (limit, (slowest, floor)) = (stated_limit(&err), limit_reason(&err));
    assert_eq!(floor, 5.0, "2 cores or more: the floor is not stretched for 2 busy ranks");
    assert!((limit - floor.max(10.0 * slowest)).abs() <= 0.006, "stated limit {limit} s is not max({floor} s, 10 x {slowest} s)");
    let took_s = took.as_secs_f64();
    assert!(took_s >= limit - 0.1 && took_s < limit + 4.0, "hang not detected at its limit of {limit} s: {took:?}");
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_with(out.to_str().unwrap()).is_empty(), "processes left behind");
    assert!(segments_of(coupler).is_empty(), "segments left behind");
    err
}

#[test]
fn a_frozen_openfoam_is_detected_in_seconds() {
    freeze("hang-foam", "tandemPisoFoam", "OpenFOAM (tandemPisoFoam)");
}

#[test]
fn a_frozen_liggghts_is_detected_in_seconds() {
    freeze("hang-dem", "liggghts-bridge", "LIGGGHTS (liggghts-bridge)");
}

#[test]
fn a_frozen_fluid_rank_is_detected_in_seconds() {
    // OpenFOAM on two MPI ranks: rank 1 frozen, rank 0 then waits for it inside MPI, so neither
    // answers; the coupler waits for both at once and must report the whole wait against the
    // step-based limit (it once said "no reply within 1ms" and blamed the start-up limit).
    let expected = ["OpenFOAM (tandemPisoFoam), MPI rank", " of 2 hung: no reply within "];
    let frozen = std::cell::Cell::new(usize::MAX);
    let err = freeze_in("hang-foam-rank", &[("rho = 10.0", "rho = 10.0\nranks = 2")], &expected, |out| {
        // The ranks themselves, not mpirun (whose command line names the solver too).
        let mut pids: Vec<u32> = processes_with(out.to_str().unwrap())
            .into_iter()
            .filter(|p| std::fs::read_to_string(format!("/proc/{p}/comm")).map(|c| c.trim() == "tandemPisoFoam").unwrap_or(false))
            .collect();
        pids.sort();
        assert_eq!(pids.len(), 2, "expected two tandemPisoFoam ranks, found {pids:?}");
        frozen.set(mpi_rank_of(pids[1]));
        pids[1]
    });
    // The frozen rank is named: alone, or with the rank left waiting for it inside MPI.
    let named = ["MPI ranks 0 and 1 of 2 hung".to_string(), format!("MPI rank {} of 2 hung", frozen.get())];
    assert!(named.iter().any(|n| err.contains(n)), "rank {} was frozen; the report blames another:\n{err}", frozen.get());
}

/// The MPI rank of a process that mpirun started (Open MPI puts it in the environment).
fn mpi_rank_of(pid: u32) -> usize {
    let env = std::fs::read(format!("/proc/{pid}/environ")).unwrap();
    env.split(|&b| b == 0)
        .find_map(|kv| kv.strip_prefix(b"OMPI_COMM_WORLD_RANK=").map(|v| String::from_utf8_lossy(v).parse().unwrap()))
        .unwrap_or_else(|| panic!("process {pid} has no OMPI_COMM_WORLD_RANK"))
}
