// SPDX-License-Identifier: GPL-3.0-or-later
//! Hang detection in seconds (issue 8, item 6) on the real codes: each peer of a settling run (and
//! one MPI rank of a decomposed fluid) is
//! frozen with SIGSTOP (it neither answers nor closes its socket) and, with no fixed
//! `coupling.timeout_s`, must be declared hung after max(5 s, 10 x its slowest step so far). The
//! settling steps take milliseconds, so the limit is the 5 s floor; the test allows up to 9 s for
//! a loaded machine (2 cores shared with other jobs) and the kill and report after it.


use std::time::Duration;
use tandem_tests::*;

fn freeze(test: &str, needle: &str, label: &str) {
    freeze_in(test, &[], &[&format!("{label} hung: no reply within 5s; it was killed")], |out| peer_pid(out, needle));
}

/// As [`freeze`] on a settling case with `edits`; `victim` picks the process to freeze and the
/// report must contain each of `expected`.
fn freeze_in(test: &str, edits: &[(&str, &str)], expected: &[&str], victim: impl Fn(&std::path::Path) -> u32) {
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
    assert!(took >= Duration::from_millis(4900) && took < Duration::from_secs(9), "hang not detected in seconds: {took:?}");
    for e in expected {
        assert!(err.contains(e), "'{e}' not in:\n{err}");
    }
    assert!(err.contains("10 x its slowest step so far"), "the limit is explained:\n{err}");
    std::thread::sleep(Duration::from_millis(300));
    assert!(processes_with(out.to_str().unwrap()).is_empty(), "processes left behind");
    assert!(segments_of(coupler).is_empty(), "segments left behind");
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
    let expected = ["OpenFOAM (tandemPisoFoam), MPI rank ", " of 2 hung: no reply within 5s; it was killed"];
    freeze_in("hang-foam-rank", &[("rho = 10.0", "rho = 10.0\nranks = 2")], &expected, |out| {
        // The ranks themselves, not mpirun (whose command line names the solver too).
        let mut pids: Vec<u32> = processes_with(out.to_str().unwrap())
            .into_iter()
            .filter(|p| std::fs::read_to_string(format!("/proc/{p}/comm")).map(|c| c.trim() == "tandemPisoFoam").unwrap_or(false))
            .collect();
        pids.sort();
        assert_eq!(pids.len(), 2, "expected two tandemPisoFoam ranks, found {pids:?}");
        pids[1]
    });
}
