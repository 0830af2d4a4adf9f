//! The identification against a second implementation: sdypy-EMA 0.31's LSCF and LSFD
//! (`tests/peer/sdypy_ema.py` at the repository root) on the same synthetic FRFs, both
//! compared with the closed-form truth.
//!
//! sdypy-EMA is single-reference (a common scalar denominator: every FRF is a row) and has no
//! automatic selection: it is given the true natural frequencies and picks the stable pole
//! closest to each, an advantage ours does not have. Its orders are up to 2 x 20 = 40, ours
//! to 40 with the same lines.
//!
//! Measured (relative errors of the worst mode against the closed form; ours vs sdypy-EMA):
//!
//! | case                              | frequency          | damping            | peer FRAC |
//! |-----------------------------------|--------------------|--------------------|-----------|
//! | 5-mass chain, 1 ref, noise-free   | 4.4e-16 vs 4.7e-6  | 4.8e-15 vs 1.8e-4  | 1.0000    |
//! | 5-mass chain, 1 ref, 1 % noise    | 1.1e-4  vs 2.0e-3  | 8.4e-3  vs 7.3e-1  | 0.9431    |
//! | 0.5 % pair, 2 refs, noise-free    | 0       vs 5.0e-3  | 2.2e-15 vs 4.9e-3  | 0.4944    |
//! | 0.5 % pair, 2 refs, 1 % noise     | 1.5e-5  vs 2.5e-3  | 3.0e-3  vs 9.2e-2  | 0.6448    |
//!
//! On the pair sdypy-EMA's nearest stable pole is the same one for both modes (a frequency
//! error of the pair's whole 0.5 % split), and its LSFD with that pole twice fits neither
//! mode; under noise its damping errs by 73 % on the chain's weakest mode, the plain
//! least-squares bias that ours removes by reweighting and the output-error refinement.
//!
//! The test asserts ours at least as accurate as the peer in every case (with a floor of
//! 1e-9 in frequency and 1e-7 in damping, below which both are rounding), and the peer
//! within loose limits of the truth (so that a broken peer run is not a pass).
//!
//! Without python3 or sdypy-EMA the test says SKIPPED on stderr and passes, unless
//! `COVALID_REQUIRE_PEERS=1`, when it fails.

mod common;

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::Command;

use common::*;
use covalid_numerics::identification::*;
use nalgebra::{Complex, DMatrix};

/// The peer's frequencies and damping ratios, in the order of the approximate frequencies.
struct Peer {
    freq_hz: Vec<f64>,
    damping: Vec<f64>,
    frac_min: f64,
}

/// Skip (or fail when peers are required) with a visible reason.
fn skip(reason: &str) {
    if std::env::var("COVALID_REQUIRE_PEERS").as_deref() == Ok("1") {
        panic!("COVALID_REQUIRE_PEERS=1 and the peer cannot run: {reason}");
    }
    let _ = std::io::stderr()
        .write_all(format!("SKIPPED: identification peer test (sdypy-EMA): {reason}\n").as_bytes());
}

/// The repository root: two folders above this crate.
fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The numbers of `"key": [a, b, ...]` or `"key": x` in the peer's one-line JSON (numbers
/// only: that is all it prints).
fn json_numbers(json: &str, key: &str) -> Option<Vec<f64>> {
    let start = json.find(&format!("\"{key}\""))? + key.len() + 2;
    let rest = json[start..].trim_start().strip_prefix(':')?.trim_start();
    let body = if let Some(list) = rest.strip_prefix('[') {
        &list[..list.find(']')?]
    } else {
        &rest[..rest.find([',', '}'])?]
    };
    body.split(',')
        .filter(|t| !t.trim().is_empty())
        .map(|t| t.trim().parse().ok())
        .collect()
}

/// Runs the peer on `frf` (every output and input a record) in lower..upper Hz; None when it
/// cannot run (reported by [`skip`]).
fn run_peer(
    frf: &FrfSet,
    lower_hz: f64,
    upper_hz: f64,
    approx_hz: &[f64],
    name: &str,
) -> Option<Peer> {
    let mut text = format!("{lower_hz} {upper_hz} 20\n");
    let approx: Vec<String> = approx_hz.iter().map(|f| format!("{f:.17e}")).collect();
    text.push_str(&approx.join(" "));
    text.push('\n');
    for k in 0..frf.lines() {
        write!(text, "{:.17e}", frf.freqs_hz[k]).unwrap();
        for o in 0..frf.outputs {
            for i in 0..frf.inputs {
                let h = frf.get(k, o, i).unwrap();
                write!(text, " {:.17e} {:.17e}", h.re, h.im).unwrap();
            }
        }
        text.push('\n');
    }
    let path = std::env::temp_dir().join(format!(
        "covalid-ident-peer-{}-{name}.txt",
        std::process::id()
    ));
    std::fs::write(&path, text).expect("temporary file");
    let script = repo_root().join("tests/peer/sdypy_ema.py");
    let out = Command::new("python3").arg(&script).arg(&path).output();
    let _ = std::fs::remove_file(&path);
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            skip(&format!("python3 cannot be run ({e})"));
            return None;
        }
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() {
        if stderr.contains("ModuleNotFoundError") || stderr.contains("ImportError") {
            skip(&format!(
                "sdypy-EMA is not installed ({})",
                stderr.trim().lines().last().unwrap_or("")
            ));
            return None;
        }
        panic!("the peer failed on {name}: {stderr}");
    }
    let json = String::from_utf8_lossy(&out.stdout);
    let peer = Peer {
        freq_hz: json_numbers(&json, "freq_hz").expect("freq_hz in the peer's JSON"),
        damping: json_numbers(&json, "damping").expect("damping in the peer's JSON"),
        frac_min: json_numbers(&json, "frac_min").expect("frac_min")[0],
    };
    assert_eq!(peer.freq_hz.len(), approx_hz.len(), "{json}");
    Some(peer)
}

/// Worst relative frequency and damping errors of `found` (freq, damping) against `exact`.
fn worst(exact: &[Complex<f64>], found: &[(f64, f64)]) -> (f64, f64) {
    assert_eq!(exact.len(), found.len());
    exact
        .iter()
        .zip(found)
        .fold((0.0, 0.0), |(wf, wz), (&s, &(f, z))| {
            let (fe, ze) = freq_damping(s);
            (wf.max((f / fe - 1.0).abs()), wz.max((z / ze - 1.0).abs()))
        })
}

/// Ours, each exact mode paired with the nearest identified one (counts must agree).
fn ours(frf: &FrfSet, exact: &[Complex<f64>]) -> Vec<(f64, f64)> {
    let id = identify(frf, &IdentificationParams::default()).unwrap();
    assert_eq!(
        id.modes.len(),
        exact.len(),
        "{:?}",
        id.modes.iter().map(|m| m.freq_hz).collect::<Vec<_>>()
    );
    exact
        .iter()
        .map(|&s| {
            let fe = freq_damping(s).0;
            let m = id
                .modes
                .iter()
                .min_by(|a, b| (a.freq_hz - fe).abs().total_cmp(&(b.freq_hz - fe).abs()))
                .unwrap();
            (m.freq_hz, m.damping_ratio)
        })
        .collect()
}

#[test]
fn ours_at_least_as_accurate_as_sdypy_ema() {
    let f = lines(0.25, 0.25, 2000);
    let chain5 = chain(&[1.0; 5], &[3e6, 2e6, 2e6, 1.5e6, 1e6]).rayleigh(2.0, 2e-5);
    let pair = {
        let (k, split) = (4e6, 0.005);
        let kc = 0.5 * k * ((1.0 + split) * (1.0 + split) - 1.0);
        let mut s = chain(&[1.0, 1.0], &[k, 0.0]);
        s.k = DMatrix::from_row_slice(2, 2, &[k + kc, -kc, -kc, k + kc]);
        s.rayleigh(0.0, 3e-6)
    };
    let chain_frf = chain5.frf(&f, &[0, 1, 2, 3, 4], &[0]);
    let pair_frf = pair.frf(&f, &[0, 1], &[0, 1]);
    let cases = [
        ("chain-clean", &chain5, chain_frf.clone()),
        ("chain-noise", &chain5, with_noise(&chain_frf, 0.01, 1)),
        ("pair-clean", &pair, pair_frf.clone()),
        ("pair-noise", &pair, with_noise(&pair_frf, 0.01, 7)),
    ];
    let mut table = String::from("case          ours df   peer df   ours dz   peer dz\n");
    for (name, s, frf) in cases {
        let exact = s.poles();
        let approx: Vec<f64> = exact.iter().map(|&p| freq_damping(p).0).collect();
        let Some(peer) = run_peer(&frf, 1.0, 500.0, &approx, name) else {
            return;
        };
        let theirs: Vec<(f64, f64)> = peer
            .freq_hz
            .iter()
            .copied()
            .zip(peer.damping.iter().copied())
            .collect();
        let (pf, pz) = worst(&exact, &theirs);
        let (of, oz) = worst(&exact, &ours(&frf, &exact));
        let row = format!(
            "{name:12} {of:9.1e} {pf:9.1e} {oz:9.1e} {pz:9.1e}  peer FRAC {:.4}\n",
            peer.frac_min
        );
        let _ = std::io::stderr().write_all(row.as_bytes());
        table.push_str(&row);
        // The peer ran and is a modal fit, not noise: within 1 % in frequency, its damping
        // within a factor of two; on the chain its FRFs synthesised to FRAC 0.9 (on the pair
        // it may take one pole for both modes, and then its LSFD fits neither).
        assert!(pf < 0.01 && pz < 1.0, "{name}: peer {pf} {pz}");
        assert!(
            name.starts_with("pair") || peer.frac_min > 0.9,
            "{name}: {}",
            peer.frac_min
        );
        assert!(
            of <= pf.max(1e-9),
            "{name}: frequency ours {of:e}, peer {pf:e}"
        );
        assert!(
            oz <= pz.max(1e-7),
            "{name}: damping ours {oz:e}, peer {pz:e}"
        );
    }
    let _ = std::io::stderr().write_all(table.as_bytes());
}
