// SPDX-License-Identifier: GPL-3.0-or-later
//! Segment names carry the coupler's pid, so segments of a coupler that died before its peers
//! attached (the only window in which a name exists) can be recognised and removed later.

use std::sync::atomic::{AtomicU32, Ordering};

const PREFIX: &str = "tandem-";

pub fn unique_segment_name(peer: &str) -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.subsec_nanos()).unwrap_or(0);
    format!("/{PREFIX}{}-{peer}-{n}-{nanos:x}", std::process::id())
}

/// Removes `/dev/shm/tandem-<pid>-*` segments (and Open MPI scratch directories, see
/// `schedule::mpi_scratch`) whose coupler process no longer exists.
pub fn remove_stale_segments() -> usize {
    let Ok(dir) = std::fs::read_dir("/dev/shm") else { return 0 };
    let mut removed = 0;
    for entry in dir.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(PREFIX) else { continue };
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<i32>().ok()) else { continue };
        if std::path::Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let path = entry.path();
        let gone = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        if gone.is_ok() {
            removed += 1;
        }
    }
    removed
}
