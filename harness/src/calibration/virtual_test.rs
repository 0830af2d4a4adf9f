//! A virtual test campaign: what a hammer test of the machine would measure, with the
//! independent twin standing in for the prototype, so that a user can rehearse a campaign
//! (which poses, which sensors, how much noise) before there is metal to strike.
//!
//! The "machine" is the twin at convergence: its modes at N, 2N and 4N segments extrapolated
//! to N -> infinity for the frequencies, its N-segment shapes at the sensors (their lumping
//! error is a few 1e-5 of MAC). Measurement noise is Gaussian: `noise_hz` on every frequency
//! (also written as its standard deviation) and `shape_noise` times each shape's RMS on every
//! sensor reading, from a seeded generator so that a campaign is reproducible.
//!
//! Beside the measurement ([`measure`]): the poses a campaign takes ([`campaign_poses`]), the
//! twin's shapes as a universal file's nodes and modes ([`twin_uff`]) and the summary the
//! command prints ([`summary`]).

use nalgebra::Vector3;
use rand::{SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};

use crate::{
    calibration::measured::{MeasuredMode, MeasuredShape, Measurements, Sensor, SensorBody},
    calibration::sensors,
    calibration::uff::{UffMode, UffNode},
    scenario::{PoseSpec, Scenario, ScenarioError},
    verification::pose::{ValidationError, twin_modes},
};

/// What to measure and how badly.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    /// The poses.
    pub poses: Vec<PoseSpec>,
    /// The lowest modes measured at each.
    pub modes: usize,
    /// Standard deviation of the frequency noise, Hz (> 0; also each mode's `std_hz`).
    pub noise_hz: f64,
    /// Standard deviation of the shape noise, relative to each shape's RMS at the sensors.
    pub shape_noise: f64,
    /// The sensors (empty: frequencies only).
    pub sensors: Vec<Sensor>,
    /// The generator's seed.
    pub seed: u64,
}

/// Run the campaign on the twin of `scenario`.
pub fn measure(scenario: &Scenario, campaign: &Campaign) -> Result<Measurements, ValidationError> {
    let mut rng = StdRng::seed_from_u64(campaign.seed);
    let frequency_noise =
        Normal::new(0.0, campaign.noise_hz).expect("a finite standard deviation > 0");
    let unit = Normal::new(0.0, 1.0).expect("the standard normal");
    let mut out = Measurements {
        sensors: campaign.sensors.clone(),
        ..Measurements::default()
    };
    let mut scenario = scenario.clone();
    scenario.tolerances.modes = campaign.modes;
    for pose in &campaign.poses {
        let (twin, convergence) = twin_modes(&scenario, pose)?;
        let levels = &convergence.levels[0];
        let at_sensors = (!campaign.sensors.is_empty())
            .then(|| sensors::twin_at_sensors(&twin, &levels.shapes, &campaign.sensors));
        for j in 0..campaign.modes.min(levels.len()) {
            let truth =
                convergence.tracks[j].map_or(levels.frequencies_hz[j], |t| t.extrapolated_hz);
            out.modes.push(MeasuredMode {
                pose: *pose,
                mode: j + 1,
                frequency_hz: (truth + frequency_noise.sample(&mut rng)).max(1e-9),
                std_hz: campaign.noise_hz,
            });
            if let Some(s) = &at_sensors {
                let column = s.column(j);
                let rms = (column.norm_squared() / column.len().max(1) as f64).sqrt();
                let values = column
                    .iter()
                    .map(|v| v + campaign.shape_noise * rms * unit.sample(&mut rng))
                    .collect();
                out.shapes.push(MeasuredShape {
                    pose: *pose,
                    mode: j + 1,
                    values,
                });
            }
        }
    }
    Ok(out)
}

/// The poses a campaign measures: every one of `given` (`--pose`), checked against the
/// scenario's machine, or the scenario's own poses when none is given.
pub fn campaign_poses(
    scenario: &Scenario,
    given: &[PoseSpec],
) -> Result<Vec<PoseSpec>, ScenarioError> {
    if given.is_empty() {
        return Ok(scenario.poses.clone());
    }
    given
        .iter()
        .map(|p| crate::scenario::validate_cli_pose(scenario, *p))
        .collect()
}

/// The twin's shapes of a campaign `m` measured by [`measure`] as a universal file's nodes and
/// modes (`covalid measure --uff-out`): each sensor node's translation vector in the base frame
/// (the twin's N-segment shape, without noise: three directions along base x, y, z at the
/// node's point), node positions at the first pose, mm, each mode's pose and measured
/// frequency. A node's point is its first sensor's.
pub fn twin_uff(
    scenario: &Scenario,
    campaign: &Campaign,
    m: &Measurements,
) -> Result<(Vec<UffNode>, Vec<UffMode>), ValidationError> {
    let mut labels: Vec<i64> = campaign.sensors.iter().map(|s| s.node).collect();
    labels.sort_unstable();
    labels.dedup();
    let point_of = |label: i64| {
        campaign
            .sensors
            .iter()
            .find(|s| s.node == label)
            .expect("a label of the sensors")
            .clone()
    };
    let mut nodes = Vec::new();
    let mut modes = Vec::new();
    let mut s = scenario.clone();
    s.tolerances.modes = campaign.modes;
    for (k, pose) in campaign.poses.iter().enumerate() {
        let (twin, convergence) = twin_modes(&s, pose)?;
        let g = &twin.geometry;
        let triads: Vec<Sensor> = labels
            .iter()
            .flat_map(|&l| {
                let base = point_of(l);
                let frame = match base.body {
                    SensorBody::Platform => g.rotation,
                    SensorBody::Limb(limb) => g.limbs[limb].frame,
                };
                // Directions along base x, y, z, written in the body's frame.
                (0..3).map(move |a| Sensor {
                    direction: frame.transpose() * Vector3::ith(a, 1.0),
                    ..base.clone()
                })
            })
            .collect();
        let at = sensors::twin_at_sensors(&twin, &convergence.levels[0].shapes, &triads);
        if k == 0 {
            for &l in &labels {
                let s = point_of(l);
                let position = match s.body {
                    SensorBody::Platform => g.p + g.rotation * s.position_m,
                    SensorBody::Limb(limb) => {
                        let lp = &g.limbs[limb];
                        lp.at(s.position_m.x)
                            + lp.frame.column(0) * s.position_m.y
                            + lp.frame.column(1) * s.position_m.z
                    }
                };
                nodes.push(UffNode {
                    label: l,
                    position_mm: position * 1e3,
                });
            }
        }
        for x in m.modes.iter().filter(|x| x.pose == *pose) {
            let j = x.mode - 1;
            let values = labels
                .iter()
                .enumerate()
                .map(|(i, &l)| {
                    (
                        l,
                        Vector3::new(at[(3 * i, j)], at[(3 * i + 1, j)], at[(3 * i + 2, j)]),
                    )
                })
                .collect();
            modes.push(UffMode {
                pose: Some(*pose),
                mode: x.mode,
                frequency_hz: x.frequency_hz,
                modal_mass: 1.0,
                damping_ratio: 0.0,
                values,
            });
        }
    }
    Ok((nodes, modes))
}

/// What `covalid measure` prints of a campaign `m` of `scenario`: one line for the campaign,
/// one a measured mode.
pub fn summary(scenario: &Scenario, campaign: &Campaign, m: &Measurements) -> String {
    let mut t = format!(
        "{}: virtual test on the twin at {} poses, {} modes each, frequency noise {} Hz{}\n",
        scenario.name,
        campaign.poses.len(),
        campaign.modes,
        campaign.noise_hz,
        if campaign.sensors.is_empty() {
            String::new()
        } else {
            format!(
                ", {} sensors (shape noise {})",
                campaign.sensors.len(),
                campaign.shape_noise
            )
        }
    );
    for x in &m.modes {
        t.push_str(&format!(
            "  ({}, {}, {}) mode {:>2}: {:>10.4} Hz\n",
            x.pose.psi_deg, x.pose.theta_deg, x.pose.z_mm, x.mode, x.frequency_hz
        ));
    }
    t
}
