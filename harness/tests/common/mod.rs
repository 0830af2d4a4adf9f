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

/// Whether python3 runs and imports pyuff (see [`peer_present`]).
#[allow(dead_code)] // only the pyuff tests read universal files with pyuff
pub fn pyuff_present(test: &str) -> bool {
    peer_present(test, "pyuff", "pyuff==2.5.8")
}

/// Whether python3 runs and imports `module`, a peer program a test checks covalid against;
/// when not, whether `test` may pass anyway. It may not under `COVALID_REQUIRE_PEERS=1` (or
/// the older `COVALID_REQUIRE_PYUFF=1`), as `.ci/run` sets after installing the peers: then it
/// panics. A test that may pass says on the terminal that it checked nothing: written to the
/// process's stderr directly, past the test harness's capture, so that `cargo test` shows the
/// skip even when the test passes.
#[allow(dead_code)] // only the peer tests run python
pub fn peer_present(test: &str, module: &str, pip: &str) -> bool {
    use std::io::Write as _;
    let why = match Command::new("python3")
        .args(["-c", &format!("import {module}")])
        .output()
    {
        Err(e) => format!("python3 cannot be run: {e}"),
        Ok(o) if !o.status.success() => format!(
            "python3 cannot import {module}: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Ok(_) => return true,
    };
    let required = ["COVALID_REQUIRE_PEERS", "COVALID_REQUIRE_PYUFF"]
        .iter()
        .any(|v| std::env::var(v).as_deref() == Ok("1"));
    if required {
        panic!("{why}; COVALID_REQUIRE_PEERS=1 requires it (pip install {pip})");
    }
    let _ = std::io::stderr().write_all(
        format!(
            "\nSKIPPED {test}: it checked nothing: {why} (pip install {pip} to run it; \
             COVALID_REQUIRE_PEERS=1 makes this a failure)\n"
        )
        .as_bytes(),
    );
    false
}

/// The numbers of a JSON list (`what` names it in a panic).
#[allow(dead_code)] // only the pyuff tests read JSON lists
pub fn floats(v: &serde_json::Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: {v} is no list"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("{what}: {x}")))
        .collect()
}

/// Run a python3 `script` with `path` as its argument and read the JSON it prints; a script
/// that fails panics with `what` (what the script does), its stderr and the file's text.
#[allow(dead_code)] // only the pyuff tests run python
pub fn python_json(script: &str, path: &Path, what: &str) -> serde_json::Value {
    let out = Command::new("python3")
        .args(["-c", script])
        .arg(path)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        std::fs::read_to_string(path).unwrap_or_default()
    );
    serde_json::from_slice(&out.stdout).expect("the script prints JSON")
}
