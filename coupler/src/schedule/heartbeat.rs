// SPDX-License-Identifier: GPL-3.0-or-later
//! The coupler's heartbeat: a thread rewrites `<run>/heartbeat` with the Unix time every few
//! seconds for as long as the run lives. With the pid in run.json it tells a run that is going
//! from one whose coupler was killed (`tandem verify`, `compare`, `run --resume` read it).

use crate::output::liveness::{now_unix, HEARTBEAT_FILE};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

const PERIOD: Duration = Duration::from_secs(2);

pub struct Heartbeat {
    /// Dropped to stop the thread: its wait ends at once (a sleeping thread held every run's
    /// end up to a sleep slice, 50 ms on average).
    stop: Option<mpsc::Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

fn beat(path: &Path) {
    let tmp = path.with_extension("tmp");
    if std::fs::write(&tmp, format!("{:.3}\n", now_unix())).is_ok() {
        let _ = std::fs::rename(&tmp, path);
    }
}

impl Heartbeat {
    pub fn start(run_dir: &Path) -> Heartbeat {
        let path: PathBuf = run_dir.join(HEARTBEAT_FILE);
        beat(&path);
        let (stop, stopped) = mpsc::channel::<()>();
        let thread = std::thread::Builder::new()
            .name("heartbeat".into())
            .spawn(move || {
                while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(PERIOD) {
                    beat(&path);
                }
            })
            .ok();
        Heartbeat { stop: Some(stop), thread }
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
