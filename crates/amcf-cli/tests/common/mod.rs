//! Helpers of the CLI's integration tests: running the binary and checking its exit.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs the `amcf` binary with `args` in the folder `cwd`.
pub fn amcf(args: &[&str], cwd: impl AsRef<Path>) -> Output {
    Command::new(env!("CARGO_BIN_EXE_amcf"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run amcf")
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exactly one `error: ` line on standard error containing every needle, a non-zero exit,
/// nothing on standard output (no box is printed for a run that failed).
#[track_caller]
pub fn assert_clean_failure(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert!(!o.status.success(), "expected failure, got success: {e}");
    assert_ne!(o.status.code(), None, "killed by a signal: {e}");
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 1, "stderr should be one line:\n{e}");
    assert!(lines[0].starts_with("error: "), "{e}");
    assert!(
        !e.contains("panicked") && !e.contains("internal error") && !e.contains("backtrace"),
        "{e}"
    );
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    assert_eq!(stdout(o), "", "boxes printed by a failed run");
}

/// A successful run's standard output (fails with its standard error otherwise).
#[track_caller]
pub fn assert_success(o: &Output) -> String {
    assert!(o.status.success(), "{}", stderr(o));
    stdout(o)
}
