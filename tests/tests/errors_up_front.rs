// SPDX-License-Identifier: GPL-3.0-or-later
//! Errors before the run, not after it (issue 8, item 5), on the real codes and tools:
//! - an end_time that is not a whole number of coupling steps is refused by `check` and `run`
//!   before anything starts, naming the file, the key and the two times that would work;
//! - a void-fraction model typo names the file and the key like every other case error, and so
//!   does a coupler thread count that is not "auto" or >= 1;
//! - a full disk: the run directory on an 8 MB tmpfs that the run's output fills, and one on a
//!   1 MB tmpfs too small for the copies of the case; both name the file system, its free space
//!   and the run directory. Needs root (mount); the test fails, not skips, without it.

use tandem_tests::*;

use std::path::{Path, PathBuf};
use std::process::Command;

fn one_line_case_error(case: &Path, key: &str) -> String {
    let (o, t) = run(&["check", case.to_str().unwrap()]);
    assert!(!o.status.success(), "accepted:\n{t}");
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(err.lines().count(), 1, "one line:\n{err}");
    assert!(err.contains(case.to_str().unwrap()) && err.contains(&format!("'{key}'")), "file and key named:\n{err}");
    err
}

#[test]
fn an_end_time_between_steps_is_refused_before_anything_starts() {
    let case = settling("end-time", &[("end_time = 0.15", "end_time = 0.1505")], &[]);
    let err = one_line_case_error(&case, "coupling.end_time");
    assert!(err.contains("150.5000 steps") && err.contains("use 0.15 or 0.151"), "{err}");
    let out = root_of(&case).join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && t.contains("coupling.end_time"), "{t}");
    assert!(!out.exists(), "no run directory for a case that cannot end where it says");
}

#[test]
fn a_void_fraction_model_typo_names_file_and_key() {
    let case = settling("vf-typo", &[("model = \"centre\"", "model = \"centr\"")], &[]);
    let err = one_line_case_error(&case, "void_fraction.model");
    assert!(err.contains("'centr'") && err.contains("centre, divided, bigParticle, trilinear"), "{err}");
}

#[test]
fn a_thread_count_below_one_names_file_and_key() {
    for (value, says) in [("0", "got 0"), ("\"all\"", "got \"all\"")] {
        let case = settling(&format!("threads-{}", value.len()), &[("end_time = 0.15", &format!("end_time = 0.15\nthreads = {value}"))], &[]);
        let err = one_line_case_error(&case, "coupling.threads");
        assert!(err.contains("expected \"auto\" or a number of threads >= 1") && err.contains(says), "{err}");
    }
}

/// A tmpfs of `size` mounted for the test, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: PathBuf, size: &str) -> Tmpfs {
        std::fs::create_dir_all(&at).unwrap();
        let o = Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs", at.to_str().unwrap()]).output().unwrap();
        assert!(o.status.success(), "this test mounts a tmpfs and needs root: {}", String::from_utf8_lossy(&o.stderr));
        Tmpfs(at)
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        // The run's peers may still be on their way out (killed with their coupler) and keep
        // the file system busy for a moment: retry, then detach it lazily rather than leave a
        // mount behind on the machine.
        for _ in 0..50 {
            if Command::new("umount").arg(&self.0).stderr(std::process::Stdio::null()).status().is_ok_and(|s| s.success()) {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(100));
        }
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_names_the_file_system_its_free_space_and_the_run_directory() {
    // Every step written (150 time directories of ~100 kB at 17 digits): more than 8 MB.
    let case = settling("full-disk", &[], &[]);
    edit(&case.parent().unwrap().join("CFD/system/controlDict"), &[("writeInterval   0.05;", "writeInterval   0.001;")]);
    let root = root_of(&case);
    let disk = Tmpfs::mount(root.join("small"), "8m");
    let out = disk.0.join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains(&format!("the disk is full: the file system {} holding the run directory {} has", disk.0.display(), out.display())), "{t}");
    assert!(t.contains(" kB free") || t.contains(" MB free"), "{t}");

    let tiny = Tmpfs::mount(root.join("tiny"), "1m");
    let out = tiny.0.join("run");
    let (o, t) = run(&["run", case.to_str().unwrap(), "--out", out.to_str().unwrap(), "--plain"]);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains(&format!("the file system {} holding the run directory {} has", tiny.0.display(), out.display())) && t.contains("to start"), "{t}");
    assert!(!out.exists(), "refused before the copies were made");
}
