//! The time-domain gate: the rapier twin, struck once on the platform, must ring at its own
//! linearised eigenfrequencies (FFT and ESPRIT of its modal coordinates, within the scenarios'
//! `fft_vs_eigen_pct` and `esprit_vs_eigen_pct`), and the whole verdict must agree at the home
//! pose and on the edge of the work plane. An error that only the time domain can see (the
//! rapier world built with springs that differ from the linear twin's) must fail it.

use covalid::{
    compare::{Verdict, compare},
    scenario::{self, PoseSpec, Scenario},
    twin::{self, lumped::AxisSpring},
    validation::{resolve_config, twin_modes, validate_pose},
};

fn scenario_file(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name);
    scenario::load_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn describe(v: &Verdict) -> String {
    v.modes
        .iter()
        .map(|m| {
            format!(
                "mode {}: N {:?}, FFT {:?} ({:?} %), ESPRIT {:?} ({:?} %){}",
                m.mode,
                m.twin_eigen_hz,
                m.twin_fft_hz,
                m.fft_gap_pct,
                m.twin_esprit_hz,
                m.esprit_gap_pct,
                if m.pass {
                    String::new()
                } else {
                    format!(" FAIL {:?}", m.failures)
                }
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_whole_verdict_agrees_at_home_and_on_the_edge() {
    let s = scenario_file("a3-prototype.toml");
    let free = scenario_file("a3-prototype-free-r-axis.toml");
    let edge = PoseSpec {
        psi_deg: 60.0,
        theta_deg: 40.0,
        z_mm: 775.0,
    };
    for (s, pose) in [(&s, s.home_pose()), (&free, edge)] {
        let v = validate_pose(s, &pose).unwrap();
        assert!(
            v.verdict.pass,
            "{} at {pose:?}:\n{}",
            s.name,
            describe(&v.verdict)
        );
        for m in &v.verdict.modes {
            assert!(m.twin_fft_hz.is_some() && m.twin_esprit_hz.is_some());
        }
    }
}

/// The rapier world built with every S-joint spring 2 % softer than the linear twin's: the
/// eigen side cannot see it (it never runs rapier), the time domain must: the modes whose
/// strain sits in the S joints ring up to about 0.6 % low.
#[test]
fn an_error_only_the_time_domain_sees_fails() {
    let s = scenario_file("a3-prototype.toml");
    let pose = s.home_pose();
    let fe = covalid::validation::fe_modes(&s, &pose).unwrap();
    let (lumped, convergence) = twin_modes(&s, &pose).unwrap();
    let config = resolve_config(&s, &convergence.levels[0].frequencies_hz, &lumped).unwrap();
    let mut wrong = lumped.clone();
    for spring in &mut wrong.springs {
        if matches!(spring.kind, twin::lumped::SpringKind::SJoint { .. }) {
            for axis in &mut spring.linear {
                if let AxisSpring::Stiffness(k) = axis {
                    *k *= 0.98;
                }
            }
        }
    }
    let mut result = twin::run(wrong, convergence, &config, s.params.geometry.rp_m);
    // The lumped model the verdict reads is the correct one: only rapier saw the error.
    result.twin = lumped;
    let verdict = compare(&s.params, &fe, &result, &s.tolerances);
    assert!(
        !verdict.pass,
        "rapier-only error passed:\n{}",
        describe(&verdict)
    );
    for m in &verdict.modes {
        assert!(
            m.failures
                .iter()
                .all(|f| f.contains("FFT") || f.contains("ESPRIT")),
            "mode {}: {:?}",
            m.mode,
            m.failures
        );
    }
}
