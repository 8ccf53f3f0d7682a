// SPDX-License-Identifier: GPL-3.0-or-later
//! A directory of the run's own for Open MPI's shared-memory files.
//!
//! Each rank of an mpirun job maps `vader_segment.<host>.<job>.<rank>` (4 MB) from
//! `btl_vader_backing_directory` (default `/dev/shm`) and unlinks it in `MPI_Finalize`. A rank that
//! is killed (a crash, the OOM killer, SIGKILL) never finalises and mpirun does not remove its
//! file: every such failure left 8 MB in /dev/shm. Pointing the ranks at a directory this run owns
//! and removing that directory when the run ends, however it ends, leaves nothing.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Removes its directory (and what the ranks left in it) when dropped.
#[derive(Debug)]
pub struct MpiScratch {
    dir: PathBuf,
}

impl MpiScratch {
    /// A fresh directory under /dev/shm (the temporary directory where there is none), named by
    /// this process, a counter (runs of a study may share the process) and `label`.
    pub fn create(label: &str) -> std::io::Result<MpiScratch> {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let shm = Path::new("/dev/shm");
        let base = if shm.is_dir() { shm.to_path_buf() } else { std::env::temp_dir() };
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        // Named like the channel's segments, so that a dead coupler's directory is stale to
        // `peer::remove_stale_segments` too.
        let dir = base.join(format!("tandem-{}-mpi-{n}-{label}", std::process::id()));
        // A leftover of a process with this pid (only after a SIGKILL of tandem itself) is stale.
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir(&dir)?;
        Ok(MpiScratch { dir })
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl Drop for MpiScratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::MpiScratch;

    #[test]
    fn the_directory_and_its_files_go_with_the_guard() {
        let s = MpiScratch::create("unit").unwrap();
        let dir = s.path().to_path_buf();
        std::fs::write(dir.join("vader_segment.host.1.0"), b"x").unwrap();
        assert!(dir.is_dir());
        drop(s);
        assert!(!dir.exists(), "{} is still there", dir.display());
    }
}
