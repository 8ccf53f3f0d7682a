// SPDX-License-Identifier: GPL-3.0-or-later
//! Helpers for the integration tests: they run the real `tandem` binary on real OpenFOAM and
//! real LIGGGHTS (built by scripts/setup.sh before `cargo test`).

mod runs;
pub use runs::*;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").canonicalize().expect("repo root")
}

/// A binary of this workspace, from the profile the tests were built with.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test exe");
    let profile_dir = exe.parent().and_then(|d| d.parent()).expect("target/<profile>");
    let p = profile_dir.join(name);
    assert!(p.is_file(), "{} not built: run scripts/setup.sh (cargo build --release) first", p.display());
    p
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tandem-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dst = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dst);
        } else {
            std::fs::copy(e.path(), &dst).unwrap();
        }
    }
}

/// A copy of tutorials/<name> in a scratch dir, with `edits` (from, to) applied to `case_file`.
pub fn tutorial_copy(test: &str, name: &str, case_file: &str, edits: &[(&str, &str)]) -> PathBuf {
    let dir = scratch(test).join(name);
    copy_dir(&repo_root().join("tutorials").join(name), &dir);
    let file = dir.join(case_file);
    let mut text = std::fs::read_to_string(&file).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "edit target '{from}' not in {}", file.display());
        text = text.replacen(from, to, 1);
    }
    std::fs::write(&file, text).unwrap();
    file
}

pub fn tandem(args: &[&str]) -> Output {
    Command::new(bin("tandem")).args(args).output().expect("run tandem")
}

/// Pids of live processes whose command line contains `needle`.
pub fn processes_with(needle: &str) -> Vec<u32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(cmd) = std::fs::read(e.path().join("cmdline")) else { continue };
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        if cmd.contains(needle) && pid != std::process::id() {
            // zombies have an empty cmdline; a live match is a real leftover
            pids.push(pid);
        }
    }
    pids
}

/// Shared-memory segments that a coupler with this pid created.
pub fn segments_of(pid: u32) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(&format!("tandem-{pid}-")))
                .collect()
        })
        .unwrap_or_default()
}

pub fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}
