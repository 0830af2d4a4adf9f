//! The time-domain gate: the rapier twin, struck once on the platform, must ring at its own
//! linearised eigenfrequencies (FFT and ESPRIT of its modal coordinates, within the scenarios'
//! `fft_vs_eigen_pct` and `esprit_vs_eigen_pct`), and the whole verdict must agree at the home
//! pose and on the edge of the work plane, for the A3 and for the 3-PRS (carriages on rails in
//! rapier) and the 2UPR-SPR (U and R joints). An error that only the time domain can see (the
//! rapier world built with springs that differ from the linear twin's: the A3's S joints, the
//! 3-PRS's rails) must fail it.

use covalid::{
    scenario::{self, PoseSpec, Scenario},
    twin::{
        self,
        lumped::{AxisSpring, SpringKind},
    },
    verification::{
        compare::{Verdict, compare},
        pose::{fe_modes, resolve_config, twin_modes, validate_pose},
    },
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
                "mode {}: N {:?}, FFT {:?} ({:?} %), ESPRIT {:?} ({:?} %), pLSCF {:?} ({:?} %){}",
                m.mode,
                m.twin_eigen_hz,
                m.twin_fft_hz,
                m.fft_gap_pct,
                m.twin_esprit_hz,
                m.esprit_gap_pct,
                m.twin_plscf_hz,
                m.plscf_gap_pct,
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
    let z3 = scenario_file("z3-3prs.toml");
    let exechon = scenario_file("exechon-2upr-spr.toml");
    let tilted = PoseSpec {
        psi_deg: 90.0,
        theta_deg: 25.0,
        z_mm: 775.0,
    };
    for (s, pose) in [
        (&s, s.home_pose()),
        (&free, edge),
        (&z3, z3.home_pose()),
        (&exechon, tilted),
    ] {
        let v = validate_pose(s, &pose).unwrap();
        assert!(
            v.verdict.pass,
            "{} at {pose:?}:\n{}",
            s.name,
            describe(&v.verdict)
        );
        for m in &v.verdict.modes {
            assert!(
                m.twin_fft_hz.is_some() && m.twin_esprit_hz.is_some() && m.twin_plscf_hz.is_some()
            );
        }
    }
}

/// The rapier world of `s` at its home pose built with the springs `pick` selects 2 % softer
/// than the linear twin's (the verdict reads the correct lumped twin and its modes): the
/// verdict, which the eigen side alone would pass, must fail on FFT or ESPRIT only.
fn rapier_only_error(s: &Scenario, pick: impl Fn(&SpringKind) -> bool) -> Verdict {
    let pose = s.home_pose();
    let fe = fe_modes(s, &pose).unwrap();
    let (lumped, convergence) = twin_modes(s, &pose).unwrap();
    let config = resolve_config(s, &convergence.levels[0].frequencies_hz, &lumped).unwrap();
    let mut wrong = lumped.clone();
    let mut softened = 0;
    for spring in &mut wrong.springs {
        if pick(&spring.kind) {
            for axis in spring.linear.iter_mut().chain(spring.angular.iter_mut()) {
                if let AxisSpring::Stiffness(k) = axis {
                    *k *= 0.98;
                    softened += 1;
                }
            }
        }
    }
    assert!(softened > 0);
    let mut result = twin::run(wrong, convergence, &config);
    // The lumped model the verdict reads is the correct one: only rapier saw the error.
    result.twin = lumped;
    let verdict = compare(
        &s.params,
        &fe,
        &result,
        &s.tolerances,
        config.sim.stiffness_damping_s,
    );
    assert!(
        !verdict.pass,
        "{}: rapier-only error passed:\n{}",
        s.name,
        describe(&verdict)
    );
    for m in &verdict.modes {
        assert!(
            m.failures
                .iter()
                .all(|f| f.contains("FFT") || f.contains("ESPRIT") || f.contains("pLSCF")),
            "{} mode {}: {:?}",
            s.name,
            m.mode,
            m.failures
        );
    }
    // The third estimate, the pLSCF identification of the same test, sees it too.
    assert!(
        verdict
            .modes
            .iter()
            .any(|m| m.failures.iter().any(|f| f.contains("pLSCF"))),
        "{}: the pLSCF rows passed a rapier-only error:\n{}",
        s.name,
        describe(&verdict)
    );
    verdict
}

/// The rapier world built with every platform (S) joint spring 2 % softer than the linear
/// twin's: the eigen side cannot see it (it never runs rapier), the time domain must: the modes
/// whose strain sits in the S joints ring up to about 0.6 % low.
#[test]
fn an_error_only_the_time_domain_sees_fails() {
    rapier_only_error(&scenario_file("a3-prototype.toml"), |k| {
        matches!(k, SpringKind::PlatformJoint { .. })
    });
}

/// The same on the 3-PRS's rails, which only a rail machine has: every rail spring (the
/// guideway and the screw between the ground and each carriage) 2 % softer in rapier alone.
#[test]
fn a_rail_error_only_the_time_domain_sees_fails() {
    let verdict = rapier_only_error(&scenario_file("z3-3prs.toml"), |k| {
        matches!(k, SpringKind::Rail { .. })
    });
    eprintln!("{}", describe(&verdict));
}
