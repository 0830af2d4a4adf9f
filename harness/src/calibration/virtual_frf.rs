//! A virtual hammer test of the tool point's FRFs (`covalid measure --frf`): the rapier twin,
//! standing in for the prototype, struck at the tool point along the tool frame's x, y, z in
//! turn, its H1 at the tool point with seeded noise, as UFF dataset 58 receptances.
//!
//! **What the records hold: the windowed H1, not an FRF on the frequency axis.** The test
//! multiplies the response by exp(-t / tau) (so that a record of ten first-mode periods ends
//! near zero), which makes its spectrum H at s = 1 / tau + i w exactly. Undoing that would mean
//! continuing H from that line to the axis, which the lines alone do not determine (near a
//! lightly damped pole the continuation amplifies the noise by the ratio of the window's
//! decay to the pole's); writing the twin's linear receptance at s = i w instead would not be
//! the rapier test at all. So the record is the measurement, and its ID lines say where it
//! was taken (`window exponential tau_s T`, [`frf_ids`]): `covalid correlate --frf` evaluates
//! the FE model at that very s.
//!
//! **Node numbering.** The tool point is node [`TOOL_POINT_NODE`] (1) at every pose: one point of
//! the platform, both the response and the reference node of its nine records (driving point
//! and transfer FRFs at one point, as a universal file writes a driving point), as a real test
//! keeps an accelerometer's label from run to run and tells the runs apart by their pose (the
//! pose ID line). So a sensor file with the tool point's three directions at node 1
//! (`scenarios/sensors/tool-point.csv` for a tool point at A) names the same node at every pose,
//! and `identify --sensors` writes the shapes `correlate --sensors` reads. The directions +X,
//! +Y, +Z are the tool frame's x, y, z (the platform's u, v, w at the pose; `axes tool` on an ID
//! line). Records are written pose by pose, input x, y, z, and output x, y, z within each input.
//!
//! **Noise.** Each value gets complex circular Gaussian noise of standard deviation
//! `noise_pct` percent of the peak magnitude of the strongest record of its hit (real and
//! imaginary parts each `noise_pct / 100 * peak / sqrt(2)`), as an analyser's floor is set by
//! the input range its strongest channel needs: a record that vanishes by symmetry is then
//! noise at a real test's level, not 1e-7 of it. Drawn from one seeded generator in the records' order,
//! so a campaign is reproducible.

use nalgebra::{Matrix3, Vector3};
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

use crate::{
    calibration::{
        frf_ids::{self, Axes, Window},
        uff58::{FrfForm, FrfRecord, UffDirection},
    },
    scenario::{PoseSpec, Scenario},
    twin::{
        linear::linearize,
        lumped::LumpedTwin,
        response::{self, C64, Hammer},
    },
    verification::pose::{ValidationError, resolve_config, twin_modes},
};

/// The twin's tool point in base coordinates and its tool frame (the platform's u, v, w as
/// columns), in the twin's own geometry.
pub fn tool_point(scenario: &Scenario, twin: &LumpedTwin) -> (Vector3<f64>, Matrix3<f64>) {
    let g = &twin.geometry;
    let tool = scenario.params.machine.platform.tool_point_m;
    (g.p + g.rotation * tool, g.rotation)
}

/// The twin's lowest `scenario.tolerances.modes` frequencies at N segments, Hz, ascending.
pub fn twin_frequencies_hz(twin: &LumpedTwin, count: usize) -> Result<Vec<f64>, ValidationError> {
    Ok(linearize(twin).modes(count)?.frequencies_hz)
}

/// The rapier hammer test at the twin's tool point on `lines_hz` (ascending): the twin's
/// settings resolved as for its modal test, its dampers on, a record of 10 periods of its first
/// mode (the window then decays it, whatever the damping), sampled 20 times a period of the top
/// line (the trapezoid's error below 1 % of a mode's part there; verified against the closed
/// form in `covalid_twin::response`), and a blow that moves the tool point by about as much as
/// the modal test's impulse. `twin_hz`: the twin's lowest frequencies at N segments.
pub fn tool_point_hammer(
    scenario: &Scenario,
    twin: &LumpedTwin,
    twin_hz: &[f64],
    lines_hz: &[f64],
) -> Result<Hammer, ValidationError> {
    let mut config = resolve_config(scenario, twin_hz, twin)?;
    config.sim.dampers = true;
    config.sim.duration_s = 10.0 / twin_hz[0];
    let top = lines_hz.last().copied().unwrap_or(twin_hz[0]);
    config.sim.sample_every = ((1.0 / (20.0 * top * config.sim.dt_s)).floor() as usize).max(1);
    let impulse = config.impulse_speed_m_per_s * twin.bodies[twin.platform].mass_kg;
    let (point, axes) = tool_point(scenario, twin);
    Ok(response::hammer(
        twin,
        &config.sim,
        &point,
        &axes,
        impulse,
        lines_hz,
    ))
}

/// The tool point's node label in the records, at every pose (module notes): 1.
pub const TOOL_POINT_NODE: i32 = 1;

/// What to measure and how badly.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfCampaign {
    /// The poses, in order.
    pub poses: Vec<PoseSpec>,
    /// The band, Hz (None: half the twin's first mode to 1.25 times its
    /// `scenario.tolerances.modes`-th, at each pose).
    pub band_hz: Option<(f64, f64)>,
    /// Lines, evenly spaced over the band including both ends (>= 2).
    pub lines: usize,
    /// Noise standard deviation, percent of each record's peak magnitude (>= 0).
    pub noise_pct: f64,
    /// The generator's seed.
    pub seed: u64,
}

/// One pose of a campaign: the test as measured (noise added).
#[derive(Debug, Clone)]
pub struct MeasuredFrfPose {
    pub pose: PoseSpec,
    /// The tool point's node label ([`TOOL_POINT_NODE`] at every pose).
    pub node: i32,
    /// The lines, Hz.
    pub lines_hz: Vec<f64>,
    /// The test's record and window, and its H with the noise added, m/N.
    pub hammer: Hammer,
    /// The twin's lowest frequencies at N segments, Hz.
    pub twin_hz: Vec<f64>,
}

/// Run the campaign on the twin of `scenario`.
pub fn measure_frf(
    scenario: &Scenario,
    campaign: &FrfCampaign,
) -> Result<Vec<MeasuredFrfPose>, ValidationError> {
    let mut rng = StdRng::seed_from_u64(campaign.seed);
    let unit = Normal::new(0.0, 1.0).expect("the standard normal");
    let mut out = Vec::new();
    for pose in &campaign.poses {
        let (twin, _) = twin_modes(scenario, pose)?;
        let twin_hz = twin_frequencies_hz(&twin, scenario.tolerances.modes)?;
        let top = twin_hz[scenario.tolerances.modes.min(twin_hz.len()) - 1];
        let (lo, hi) = campaign.band_hz.unwrap_or((0.5 * twin_hz[0], 1.25 * top));
        let n = campaign.lines;
        let lines_hz: Vec<f64> = (0..n)
            .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
            .collect();
        let mut hammer = tool_point_hammer(scenario, &twin, &twin_hz, &lines_hz)?;
        for input in 0..3 {
            // The noise floor of a hit is the analyser's: set by its strongest channel (the
            // input range is chosen for it), the same for every response of the hit.
            let peak = hammer
                .h
                .iter()
                .flat_map(|m| (0..3).map(move |o| m[(o, input)].norm()))
                .fold(0.0, f64::max);
            for output in 0..3 {
                let sigma = campaign.noise_pct / 100.0 * peak / std::f64::consts::SQRT_2;
                for m in &mut hammer.h {
                    m[(output, input)] +=
                        C64::new(sigma * unit.sample(&mut rng), sigma * unit.sample(&mut rng));
                }
            }
        }
        out.push(MeasuredFrfPose {
            pose: *pose,
            node: TOOL_POINT_NODE,
            lines_hz,
            hammer,
            twin_hz,
        });
    }
    Ok(out)
}

/// The direction of the tool frame's axis `a` (0, 1, 2).
fn direction(a: usize) -> UffDirection {
    [
        UffDirection::PlusX,
        UffDirection::PlusY,
        UffDirection::PlusZ,
    ][a]
}

/// The records of a campaign, nine a pose (see the module's doc for the order and numbering).
pub fn records(poses: &[MeasuredFrfPose], campaign: &FrfCampaign) -> Vec<FrfRecord> {
    let name = ["x", "y", "z"];
    let mut out = Vec::with_capacity(9 * poses.len());
    for p in poses {
        for input in 0..3 {
            for output in 0..3 {
                out.push(FrfRecord {
                    response_node: p.node,
                    response_direction: direction(output),
                    reference_node: p.node,
                    reference_direction: direction(input),
                    form: FrfForm::Receptance,
                    frequencies_hz: p.lines_hz.clone(),
                    values: p.hammer.h.iter().map(|m| m[(output, input)]).collect(),
                    id: format!(
                        "H {}{} tool point: twin hammer H1, noise {} % of the hit's top peak, seed {}",
                        name[output], name[input], campaign.noise_pct, campaign.seed
                    ),
                    notes: vec![
                        frf_ids::pose_line(&p.pose),
                        frf_ids::window_line(Window::Exponential {
                            tau_s: p.hammer.tau_s,
                        }),
                        frf_ids::axes_line(Axes::Tool),
                    ],
                });
            }
        }
    }
    out
}

/// What `covalid measure --frf` prints of a campaign of `scenario`: one line for the test, one
/// a pose.
pub fn summary(scenario: &Scenario, poses: &[MeasuredFrfPose], campaign: &FrfCampaign) -> String {
    let mut t = format!(
        "{}: virtual hammer test of the tool point on the twin at {} poses: 9 receptances (m/N) \
         a pose, struck and read along the tool frame's x, y, z (the platform's u, v, w), the \
         windowed H1 at s = 1 / tau + i w, noise {} % of each record's peak (seed {}); the tool \
         point is node {TOOL_POINT_NODE} at every pose\n",
        scenario.name,
        poses.len(),
        campaign.noise_pct,
        campaign.seed
    );
    for (k, p) in poses.iter().enumerate() {
        t.push_str(&format!(
            "  pose {:>2}: ({}, {}, {}), {} lines {:.3} to {:.3} Hz, window tau {:.5} s, \
             record {:.4} s\n",
            k + 1,
            p.pose.psi_deg,
            p.pose.theta_deg,
            p.pose.z_mm,
            p.lines_hz.len(),
            p.lines_hz[0],
            p.lines_hz[p.lines_hz.len() - 1],
            p.hammer.tau_s,
            p.hammer.record_s
        ));
    }
    t
}
