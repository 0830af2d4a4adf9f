//! Helpers shared by the harness's integration tests: the `covalid` binary as a user runs it.

use std::{
    path::{Path, PathBuf},
    process::{Command, Output},
};

/// The workspace root, so that `scenarios/...` paths resolve as in the README.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Run `covalid` from the workspace root with its recordings going to `logs`.
pub fn covalid_in(args: &[&str], logs: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_covalid"))
        .args(args)
        .current_dir(root())
        .env("COVALID_LOGS_DIR", logs)
        .output()
        .expect("covalid runs")
}
