//! The verdict on the response at the tool point: the FE model's receptance (every complex
//! mode superposed: exact, held to the direct solution in `covalid_model::frf`) against the
//! twin's own (its lowest real modes in modal coordinates with their damping and the residual
//! flexibility, `covalid_twin::response::ModalFrf`), at N, 2N and 4N segments a limb and
//! extrapolated to N -> infinity as the frequencies are.
//!
//! Per tool-frame axis d (the platform's u, v, w) and per resonance of the FE model's |H_dd|
//! in the band (0 to 1.25 times the sixth mode, `covalid frf`'s default), the peak's value
//! and its frequency are compared; per axis, FRAC of H_dd over the band's lines between the FE
//! model and the twin at N segments (the lumping bias included: FRAC is what a user compares
//! a test with). Rows of the verification table, other-code.

use covalid_model::{
    Analysis,
    frf::{self, ComplexModes},
};
use nalgebra::{Complex, Matrix3};

use crate::{
    report::verdict::{Check, Rule},
    scenario::{PoseSpec, Scenario},
    twin::{
        self, TwinError, convergence::REFINEMENTS, linear::linearize, lumped, response::ModalFrf,
    },
};

/// What keeps the response from being compared: the FE model or the twin refused.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ResponseError {
    /// The FE model refused.
    #[error(transparent)]
    Model(#[from] covalid_model::ModelError),
    /// The twin refused.
    #[error("the twin: {0}")]
    Twin(#[from] TwinError),
}

/// The real modes the twin keeps for its response: 120. The truncation (the damping's coupling
/// to the modes left out) is what limits the agreement: with 48 the worst peak gap over the
/// suite was 0.035 % in value and 0.04 % in frequency (the stiff-joint variant's 455 Hz mode),
/// with 120 it is 0.029 % and 0.0055 %. The twin's dense eigen-solution gives every mode, so
/// keeping more costs only the m x m solves.
pub const TWIN_KEPT: usize = 120;

/// The band's top over the sixth FE mode.
pub const TOP_OVER_F6: f64 = 1.25;

/// A resonance counts when its peak is at least this share of the axis's largest: smaller
/// ones sit on a neighbour's skirt, where a peak is barely a maximum and its frequency is
/// ill-conditioned.
pub const LEAST_PEAK_SHARE: f64 = 0.05;

/// A resonance stands out of its surroundings a half-power half-width away by this ratio
/// (an isolated mode's by sqrt 2 = 1.41): 1.05 keeps the shoulders out.
pub const PEAK_PROMINENCE: f64 = 1.05;

/// Peak compliance, FE vs the twin extrapolated: 0.05 %. Measured over the suite's nine damped
/// scenarios at every pose (31 poses, 130 peaks; tests/response.rs): the largest gap 0.029 %
/// (the stiff-joint variant, whose limbs' beam modes the twin's truncation reaches least),
/// 0.004 % and under elsewhere. A 10 % error in one joint's dampers moves the peaks it
/// dissipates in by a few tenths of a percent and more (the same test).
pub const PEAK_TOLERANCE_PCT: f64 = 0.05;

/// Peak frequency, FE vs the twin extrapolated: 0.01 %, the eigenfrequencies' tolerance
/// (`[validation] eigen_vs_fe_pct`): a resonance is a damped mode's. Measured: at most
/// 0.0055 % over the suite.
pub const PEAK_FREQUENCY_TOLERANCE_PCT: f64 = 0.01;

/// FRAC of H_dd, FE vs the twin at N segments: at least 0.97. Measured 0.983 (the stiff-joint
/// variant) to 0.99999 over the suite; the twin's lumping bias at N = 10 (+0.06 to +0.23 % in
/// frequency) is what keeps it under 1, and a resonance moved by a half-power bandwidth would
/// bring it to about 0.8.
pub const FRAC_MIN: f64 = 0.97;

/// Lines of the FRAC: 400 over the band, about 20 a half-power bandwidth of the lightest
/// damped mode (zeta 1.25 % at 63 Hz: 1.6 Hz) in a 260 Hz band.
pub const FRAC_LINES: usize = 400;

/// The response checks at one pose.
#[derive(Debug, Clone)]
pub struct ResponseVerdict {
    pub checks: Vec<Check>,
    pub pass: bool,
}

/// Whether the scenario's machine has any damper (else no response is compared): a body's
/// beta, or a damper on any spring set (the joints', a rail's).
pub fn is_damped(scenario: &Scenario) -> bool {
    use covalid_model::machine::{BaseSide, BodyDamping, Dampers};
    scenario.params.machine.limbs.iter().any(|l| {
        let base = covalid_model::params::base_joint(l);
        let mut sets = vec![
            &base.translational,
            &base.rotational,
            &l.platform_joint.translational,
            &l.platform_joint.rotational,
        ];
        if let BaseSide::Rail { rail, .. } = &l.base {
            sets.extend([&rail.translational, &rail.rotational]);
        }
        let body = match l.body.damping {
            BodyDamping::StiffnessProportional { beta_s } => beta_s != 0.0,
            BodyDamping::Ratio { ratio, .. } => ratio != 0.0,
        };
        body || sets.iter().any(|s| {
            s.components.iter().any(|c| match c.damping {
                Dampers::PerAxis(d) => d.iter().any(|&d| d != 0.0),
                Dampers::Ratio { ratio, .. } => {
                    ratio != 0.0 && c.stiffness.iter().any(Option::is_some)
                }
            })
        })
    })
}

const AXES: [&str; 3] = ["xx", "yy", "zz"];

/// Compare the response at `pose`: `fe` the FE model's analysis there (its assembly), `twin`
/// the machine the twin is given (the scenario's, unless a test plants an error in one).
pub fn compare_response(
    scenario: &Scenario,
    fe_params: &covalid_model::Params,
    fe: &Analysis,
    pose: &PoseSpec,
) -> Result<ResponseVerdict, ResponseError> {
    let a = &fe.assembly;
    let lever = frf::tool_lever_base_m(a, &fe_params.machine.platform.tool_point_m);
    let axes = a.geometry.rotation;
    let exact = ComplexModes::solve(a, frf::DEFAULT_KEPT)?.at_point(a, &lever, &axes)?;
    let f6 = fe.modes.frequencies_hz[5.min(fe.modes.len() - 1)];
    let top = TOP_OVER_F6 * f6;
    let lines: Vec<f64> = (1..=FRAC_LINES)
        .map(|k| top * k as f64 / FRAC_LINES as f64)
        .collect();
    let h_fe: Vec<Matrix3<Complex<f64>>> = frf::on_lines(&lines)
        .into_iter()
        .map(|s| exact.at(s))
        .collect();

    // The twin at N, 2N, 4N: its own geometry, lumping and modal response.
    let machine = &scenario.params.machine;
    let theory = scenario.params.mesh.beam_theory;
    let geometry = twin::geometry::solve(machine, &pose.to_pose())?;
    let n = scenario.twin.segments_per_limb;
    let point = geometry.p + geometry.rotation * machine.platform.tool_point_m;
    let mut levels = Vec::with_capacity(3);
    for r in REFINEMENTS {
        let lumped = lumped::build(machine, theory, &geometry, n, r)?;
        let linear = linearize(&lumped);
        levels.push(ModalFrf::new(
            &linear,
            &lumped,
            &point,
            &geometry.rotation,
            TWIN_KEPT,
        )?);
    }

    let mut checks = Vec::new();
    let source = format!(
        "twin's modal response at N, 2N, 4N = {}, {}, {} segments, extrapolated",
        n,
        2 * n,
        4 * n
    );
    for d in 0..3 {
        // The FE model's resonances on this axis: a peak near each damped pole.
        let mut peaks: Vec<(f64, f64, f64)> = Vec::new();
        for (fd, zeta) in exact.damped().into_iter().filter(|p| p.0 < top) {
            let half = 3.0 * zeta.max(1e-4) * fd;
            let (lo, hi) = ((fd - half).max(0.0), (fd + half).min(top));
            let g = |f: f64| exact.at(Complex::new(0.0, std::f64::consts::TAU * f))[(d, d)].norm();
            let f = frf::golden_max(g, lo, hi);
            // A resonance of this axis: a maximum inside its window that stands out of its
            // surroundings a half-power half-width (zeta f) away on both sides, as an isolated
            // mode's does (by sqrt 2); a shoulder on a neighbour's skirt does not.
            let w = zeta.max(1e-4) * fd;
            let around = g((f - w).max(0.0)).max(g(f + w));
            if f > lo + 1e-6 * half && f < hi - 1e-6 * half && g(f) >= PEAK_PROMINENCE * around {
                peaks.push((g(f), f, w));
            }
        }
        peaks.sort_by(|x, y| x.1.total_cmp(&y.1));
        peaks.dedup_by(|x, y| (x.1 / y.1 - 1.0).abs() < 1e-6);
        let largest = peaks.iter().map(|p| p.0).fold(0.0, f64::max);
        for (value, f, half) in peaks
            .into_iter()
            .filter(|p| p.0 >= LEAST_PEAK_SHARE * largest)
        {
            // The twin's peak within a half-power half-width of the FE model's: ten times the
            // twin's largest lumping shift at N (0.25 %) for the lightest-damped mode.
            let at: Vec<(f64, f64)> = levels
                .iter()
                .map(|m| m.peak(d, (f - half).max(0.0), f + half))
                .collect();
            let extrapolate = |k: usize| {
                let v = [0, 1, 2].map(|i| if k == 0 { at[i].0 } else { at[i].1 });
                twin::convergence::richardson(v).0
            };
            let name = AXES[d];
            checks.push(Check::relative(
                format!("peak |H_{name}| near {f:.2} Hz (m/N): FE vs the twin at convergence"),
                &source,
                Some(extrapolate(0)),
                Some(value),
                PEAK_TOLERANCE_PCT,
                "no twin peak",
            ));
            checks.push(Check::relative(
                format!("peak frequency of H_{name} near {f:.2} Hz: FE vs the twin at convergence"),
                &source,
                Some(extrapolate(1)),
                Some(f),
                PEAK_FREQUENCY_TOLERANCE_PCT,
                "no twin peak",
            ));
        }
        let fe_line: Vec<Complex<f64>> = h_fe.iter().map(|h| h[(d, d)]).collect();
        let twin_line: Vec<Complex<f64>> = lines.iter().map(|&f| levels[0].at(f)[(d, d)]).collect();
        checks.push(Check::bound(
            format!(
                "FRAC of H_{} over 0 to {top:.1} Hz: FE vs the twin at N",
                AXES[d]
            ),
            &format!("twin's modal response at N = {n} segments, {FRAC_LINES} lines"),
            Some(covalid_numerics::frf::frac(&fe_line, &twin_line)),
            Rule::AtLeast,
            FRAC_MIN,
            "no FRAC",
        ));
    }
    let pass = checks.iter().all(|c| c.pass);
    Ok(ResponseVerdict { checks, pass })
}
