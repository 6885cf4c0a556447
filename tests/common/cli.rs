//! The hotpress binary, run from a test.

use std::process::{Command, Output};

/// Runs the hotpress binary built for these tests with `args`, to its end.
pub fn hotpress(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hotpress"))
        .args(args)
        .output()
        .expect("run hotpress")
}
