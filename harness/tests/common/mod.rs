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

/// The README's 20-channel sensor set.
#[allow(dead_code)] // not every test binary measures
pub const SENSORS: &str = "scenarios/sensors/a3-hammer-20.csv";

/// A virtual hammer test: `covalid measure` at `poses` with [`SENSORS`] and `extra` flags,
/// frequencies to `dir/f.csv` and shapes to `dir/s.csv`, whose paths it returns.
#[allow(dead_code)] // not every test binary measures
pub fn measure_into(dir: &Path, poses: &[&str], extra: &[&str]) -> (String, String) {
    let at = |name: &str| dir.join(name).display().to_string();
    let (freqs, shapes) = (at("f.csv"), at("s.csv"));
    let mut args = vec!["measure"];
    for pose in poses {
        args.extend(["--pose", pose]);
    }
    args.extend([
        "--sensors",
        SENSORS,
        "--out",
        &freqs,
        "--shapes-out",
        &shapes,
    ]);
    args.extend_from_slice(extra);
    let o = covalid_in(&args, dir);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    (freqs, shapes)
}
