// SPDX-License-Identifier: GPL-3.0-or-later
//! Failure paths on the real codes: a killed OpenFOAM, a killed LIGGGHTS bridge, a LIGGGHTS script
//! error, Ctrl-C, a time-step mismatch and malformed case files. Each must end tandem promptly
//! with a message naming the code, its exit status and its log tail, and leave no child process
//! and no shared-memory segment behind.

use std::path::Path;
use std::time::Duration;
use tandem_tests::*;

fn start_long_settling(test: &str, extra: &[(&str, &str)]) -> Background {
    let mut edits = vec![("end_time = 0.15", "end_time = 60.0")];
    edits.extend_from_slice(extra);
    let case = tutorial_copy(test, "settling", "case.toml", &edits);
    start(&case, &root_of(&case).join("run"))
}

fn assert_nothing_left(run: &Background, pid: u32) {
    // Children die with their coupler at the latest (PR_SET_PDEATHSIG): give the kernel a moment.
    std::thread::sleep(Duration::from_millis(300));
    let left = processes_with(run.out.to_str().unwrap());
    assert!(left.is_empty(), "processes left behind: {left:?}");
    let segs = segments_of(pid);
    assert!(segs.is_empty(), "shared-memory segments left behind: {segs:?}");
}



/// The message carries the dead code's log tail: a "last lines of LOG:" block (not the "its log is
/// empty" fallback) whose lines are LOG's last lines as the code wrote them, among them a line
/// containing `code_line` (something only that code writes).
fn assert_log_tail(err: &str, code_line: &str) {
    let head = err.find("last lines of ").unwrap_or_else(|| panic!("message has no log tail:\n{err}"));
    let rest = &err[head + "last lines of ".len()..];
    let log = Path::new(rest.split(":\n").next().unwrap_or_else(|| panic!("no log path after 'last lines of':\n{err}")));
    let shown: Vec<&str> = rest.lines().skip(1).take_while(|l| l.starts_with("  | ")).map(|l| &l[4..]).collect();
    assert!(!shown.is_empty(), "the log tail shows no line:\n{err}");
    // Lossy like tandem's own tail: LIGGGHTS's error path can print a freed buffer after its ERROR line
    // (seen in CI: "\u{fffd}@\u{fffd}Z (./src/input.cpp:259)"), so a log need not be UTF-8.
    let bytes = std::fs::read(log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    let written = String::from_utf8_lossy(&bytes);
    let lines: Vec<&str> = written.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(shown.last(), lines.last(), "the tail does not end with the log's last line ({}):\n{err}", log.display());
    for l in shown.iter().filter(|l| **l != "...") {
        assert!(lines.contains(l), "'{l}' is not a line of {}:\n{err}", log.display());
    }
    assert!(shown.iter().any(|l| l.contains(code_line)), "no line with '{code_line}' in the tail of {}:\n{err}", log.display());
}

fn kill_peer_mid_run(test: &str, needle: &str, label: &str, code_line: &str) {
    let mut run = start_long_settling(test, &[]);
    let tandem_pid = run.child.id();
    wait_for_rows(&run.out, 20);
    let victim = peer_pid(&run.out, needle);
    // SAFETY: plain kill(2) of a process this test found by its command line.
    assert_eq!(unsafe { libc::kill(victim as i32, libc::SIGKILL) }, 0);
    let (status, took) = wait_exit(&mut run.child, Duration::from_secs(20));
    let err = std::fs::read_to_string(&run.stderr).unwrap();
    println!("{err}\n(exit after {took:?})");
    assert!(!status.success(), "tandem must fail when {label} dies");
    assert!(took < Duration::from_secs(5), "tandem took {took:?} to notice");
    assert!(err.contains(&format!("{label} died")), "message does not name the dead code:\n{err}");
    assert!(err.contains("signal: 9"), "message does not give the exit status:\n{err}");
    assert_log_tail(&err, code_line);
    assert!(err.contains(run.out.to_str().unwrap()), "message does not say where the results are:\n{err}");
    let r = report(&run.out);
    assert_eq!(r["status"], "failed");
    assert!(r["error"].as_str().unwrap().contains(label));
    assert!(r["coupling_steps"].as_u64().unwrap() >= 20, "steps done before the failure are kept");
    assert_nothing_left(&run, tandem_pid);
}

#[test]
fn killing_openfoam_mid_run_is_reported() {
    // OpenFOAM writes "Time = ..." at every step and "ExecutionTime = ..." after it
    kill_peer_mid_run("kill-foam", "tandemPisoFoam", "OpenFOAM (tandemPisoFoam)", "Time = ");
}

#[test]
fn killing_the_liggghts_bridge_mid_run_is_reported() {
    // LIGGGHTS ends every run of a coupling interval with "Loop time of ..."
    kill_peer_mid_run("kill-dem", "liggghts-bridge", "LIGGGHTS (liggghts-bridge)", "Loop time of");
}

#[test]
fn ctrl_c_stops_everything_and_keeps_the_results() {
    let mut run = start_long_settling("ctrl-c", &[]);
    let tandem_pid = run.child.id();
    wait_for_rows(&run.out, 20);
    // SAFETY: plain kill(2) of our own child.
    assert_eq!(unsafe { libc::kill(tandem_pid as i32, libc::SIGINT) }, 0);
    let (status, took) = wait_exit(&mut run.child, Duration::from_secs(20));
    assert_eq!(status.code(), Some(130), "interrupted runs exit 130");
    assert!(took < Duration::from_secs(5));
    assert_eq!(report(&run.out)["status"], "interrupted");
    assert_nothing_left(&run, tandem_pid);
}

#[test]
fn liggghts_script_error_is_reported() {
    let case = tutorial_copy("dem-error", "settling", "case.toml", &[]);
    let script = case.parent().unwrap().join("DEM/in.liggghts");
    let mut text = std::fs::read_to_string(&script).unwrap();
    text.push_str("\nthis_is_no_command 1 2 3\n");
    std::fs::write(&script, text).unwrap();
    let out = case.parent().unwrap().parent().unwrap().join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let err = text_of(&o);
    println!("{err}");
    assert!(!o.status.success());
    assert!(err.contains("LIGGGHTS (liggghts-bridge) died (exit status: 1)"), "{err}");
    assert!(err.contains("ERROR: Unknown command: this_is_no_command"), "log tail missing:\n{err}");
    assert_log_tail(&err, "ERROR: Unknown command: this_is_no_command");
    assert_eq!(report(&out)["status"], "failed");
    assert!(processes_with(out.to_str().unwrap()).is_empty());
}

#[test]
fn time_step_mismatch_is_refused_with_both_numbers() {
    let case = tutorial_copy("dt-mismatch", "settling", "case.toml", &[("interval = 100", "interval = 50")]);
    let out = case.parent().unwrap().parent().unwrap().join("run");
    let o = tandem(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    let err = text_of(&o);
    assert!(!o.status.success());
    assert!(err.contains("coupling.interval") && err.contains("5e-4") && err.contains("1e-3"), "{err}");
}

fn text_of(o: &std::process::Output) -> String {
    text(o)
}

/// A malformed case gives exactly one error line naming the file and the key.
fn assert_case_error(test: &str, edits: &[(&str, &str)], key: &str) {
    let case = tutorial_copy(test, "settling", "case.toml", edits);
    let o = tandem(&["check", case.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "{test}: accepted");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{test}: expected one line, got:\n{err}");
    assert!(err.contains(case.to_str().unwrap()), "{test}: file not named: {err}");
    assert!(err.contains(&format!("'{key}'")), "{test}: key '{key}' not named: {err}");
    // `run` refuses the same case before starting anything.
    let o = tandem(&["run", case.to_str().unwrap(), "--out", case.parent().unwrap().join("never").to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(!case.parent().unwrap().join("never").exists(), "{test}: a run directory was made for a bad case");
}

#[test]
fn malformed_case_files_name_file_and_key() {
    assert_case_error("unknown-key", &[("interval = 100", "interval = 100\nintervall = 3")], "coupling.intervall");
    assert_case_error("wrong-type", &[("interval = 100", "interval = \"often\"")], "coupling.interval");
    assert_case_error("missing-key", &[("end_time = 0.15", "")], "coupling.end_time");
    assert_case_error("missing-script", &[("script = \"DEM/in.liggghts\"", "script = \"DEM/nope\"")], "dem.script");
    assert_case_error("unknown-model", &[("model = \"DiFeliceDrag\"", "model = \"FastDrag\"")], "forces[0]");
    assert_case_error("bad-param", &[("model = \"DiFeliceDrag\"", "model = \"SchillerNaumannDrag\"\ncapp = true")], "forces[0]");
    assert_case_error("two-drags", &[("model = \"Archimedes\"", "model = \"SchillerNaumannDrag\"")], "forces");
    assert_case_error("no-buoyancy", &[("[[forces]]\nmodel = \"Archimedes\"", "")], "forces");
    assert_case_error("bad-density", &[("rho = 10.0", "rho = -1.0")], "fluid.rho");
}

#[test]
fn a_hung_peer_is_detected_by_the_timeout() {
    let mut run = start_long_settling("hung", &[("model_type = \"B\"", "model_type = \"B\"\ntimeout_s = 2.0")]);
    let tandem_pid = run.child.id();
    wait_for_rows(&run.out, 20);
    let victim = peer_pid(&run.out, "tandemPisoFoam");
    // SAFETY: plain kill(2): freeze the solver so that it neither answers nor closes its socket.
    assert_eq!(unsafe { libc::kill(victim as i32, libc::SIGSTOP) }, 0);
    let (status, took) = wait_exit(&mut run.child, Duration::from_secs(30));
    let err = std::fs::read_to_string(&run.stderr).unwrap();
    assert!(!status.success());
    assert!(took >= Duration::from_millis(1900) && took < Duration::from_secs(7), "timeout not honoured: {took:?}");
    assert!(err.contains("OpenFOAM (tandemPisoFoam) hung: no reply within 2s; it was killed"), "{err}");
    assert_log_tail(&err, "Time = ");
    assert_nothing_left(&run, tandem_pid);
}
