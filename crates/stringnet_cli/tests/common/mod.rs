//! Helpers shared by the end-to-end tests of the `stringnet` binary.

// Each test crate uses its own subset of these helpers.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the built `stringnet` binary with `args`.
pub fn stringnet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stringnet")).args(args).output().expect("the binary runs")
}

/// A fresh empty directory under the target dir (no tempfile dependency).
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Asserts a failed run: exit status 2, exactly one stderr line, containing `needle`, no panic.
pub fn assert_input_error(args: &[&str], needle: &str) {
    let out = stringnet(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.contains(needle), "{args:?}: {err} does not name {needle}");
    assert!(!err.contains("panicked"), "{err}");
}
