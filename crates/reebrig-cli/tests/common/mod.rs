//! Helpers shared by the CLI's integration tests (each test file is its own
//! crate and uses a part of them).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `reebrig` binary built for the tests.
pub fn reebrig() -> Command {
    Command::new(env!("CARGO_BIN_EXE_reebrig"))
}

/// A fresh, empty directory for one test: the process id and `name` make it
/// unique, so parallel tests and test binaries never share one.
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("reebrig-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a temporary directory");
    d
}

/// Asserts that a run exited with `code` and that its stderr mentions
/// `mentions` (pass "" to check the code alone); the message shows stderr.
pub fn assert_exit(out: &Output, code: i32, mentions: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(err.contains(mentions), "no {mentions:?} in: {err}");
}

/// Runs `reebrig ARGS` in `dir` and returns its output, whatever the exit.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    reebrig()
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the command runs")
}

/// Runs `reebrig ARGS` in `dir`, which must succeed (see [`RunOk`]).
pub fn ok_in(dir: &Path, args: &[&str]) -> Output {
    reebrig().current_dir(dir).args(args).run_ok()
}

/// The JSON in the file at `path`.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).expect("the file is there")).expect("valid JSON")
}

/// Runs a command that must succeed.
pub trait RunOk {
    /// Runs it and returns its output; panics with its stderr unless it
    /// exited with 0.
    fn run_ok(&mut self) -> Output;
}

impl RunOk for Command {
    fn run_ok(&mut self) -> Output {
        let out = self.output().expect("the command runs");
        assert!(
            out.status.success(),
            "exit {:?}: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        );
        out
    }
}
