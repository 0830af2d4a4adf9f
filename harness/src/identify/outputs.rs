//! What `covalid identify` hands on: the identified frequencies in the measured-frequencies CSV
//! (`correlate --measured`, `update --measured`), the real shapes at a sensor set in the shapes
//! CSV (`--shapes`) and as a universal file of datasets 164, 15 and 55 (`--uff`), so that an
//! identification feeds correlation and updating directly.
//!
//! **Numbering.** At each pose the modes are numbered 1, 2, ... in ascending frequency, as the
//! frequencies file numbers a pose's measured modes.
//!
//! **Shapes.** A mode's shape is the kernel's real-normalised LSFD shape (the residue's dominant
//! left singular vector, rotated to its best real line, largest entry +1), one value a response
//! DOF, along +X, +Y, +Z of the records' axes. A sensor reads its node's vector along its own
//! direction: for the shapes CSV, `value = d . v` with d the sensor's direction in the records'
//! axes at the pose (the tool frame is the platform's u, v, w, so a platform sensor's direction
//! is already in it; otherwise the FE model's inverse position of the scenario turns it), and
//! every axis d has a component along must have been measured at the node. For the universal
//! file every node with a sensor needs all three axes (a node vector with an unmeasured axis
//! written as 0 would read wrongly along any direction), turned into the base frame as dataset
//! 55's values are; node positions are the sensors' points at the first pose, mm.
//!
//! [`write_outputs`] writes the files asked for, all computed before the first is written.

use std::path::{Path, PathBuf};

use covalid_model::kinematics::PoseGeometry;
use nalgebra::{Matrix3, Vector3};

use super::PoseIdentification;
use crate::{
    calibration::{
        frf_ids::{self, Axes},
        measured::{self, MeasuredMode, MeasuredShape, Sensor, SensorBody},
        uff::{self, UffMode, UffNode},
    },
    scenario::{PoseSpec, Scenario},
};

/// Every identified mode as a measured mode: pose, its number at the pose, frequency and
/// [`super::measurement_std_hz`], but for the modes [`super::locatable`] says are not located
/// (left out, their numbers not reused, so a mode's number is the same in every output).
pub fn measured_modes(poses: &[PoseIdentification]) -> Vec<MeasuredMode> {
    poses
        .iter()
        .flat_map(|p| {
            p.id.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| super::locatable(m))
                .map(|(k, m)| MeasuredMode {
                    pose: p.frfs.pose,
                    mode: k + 1,
                    frequency_hz: m.freq_hz,
                    std_hz: super::measurement_std_hz(m),
                })
        })
        .collect()
}

/// The FE model's inverse position of `scenario` at `pose`: the frames sensors are mounted in.
pub fn geometry_at(scenario: &Scenario, pose: &PoseSpec) -> Result<PoseGeometry, String> {
    covalid_model::inverse_position(&scenario.params.machine, &pose.to_pose()).map_err(|e| {
        format!(
            "pose {} of the FRF files: {e} (the scenario's machine cannot take it)",
            frf_ids::pose_line(pose)
        )
    })
}

/// A sensor's direction in the base frame at a pose.
fn base_direction(g: &PoseGeometry, s: &Sensor) -> Vector3<f64> {
    match s.body {
        SensorBody::Platform => g.rotation * s.direction,
        SensorBody::Limb(limb) => g.limbs[limb].frame * s.direction,
    }
}

/// The rotation from the records' axes to the base frame.
fn records_to_base(g: &PoseGeometry, axes: Axes) -> Matrix3<f64> {
    match axes {
        Axes::Tool => g.rotation,
        Axes::Base => Matrix3::identity(),
    }
}

/// Check the sensors against the scenario's machine (a limb it has), as `correlate` does.
pub fn check_sensors(scenario: &Scenario, file: &str, sensors: &[Sensor]) -> Result<(), String> {
    let limbs = scenario.params.machine.limbs.len();
    for s in sensors {
        if let SensorBody::Limb(l) = s.body
            && l >= limbs
        {
            return Err(format!(
                "{file}: sensor {}: body = limb{} is not allowed: the machine of {} has limbs 1 \
                 to {limbs}",
                s.name,
                l + 1,
                scenario.name
            ));
        }
    }
    Ok(())
}

/// The identified shapes at `sensors`, pose by pose and mode by mode (module notes).
pub fn sensor_shapes(
    poses: &[PoseIdentification],
    scenario: &Scenario,
    sensors: &[Sensor],
    sensor_file: &str,
) -> Result<Vec<MeasuredShape>, String> {
    let mut out = Vec::new();
    for p in poses {
        let g = geometry_at(scenario, &p.frfs.pose)?;
        let to_base = records_to_base(&g, p.frfs.axes);
        let mut reads: Vec<Vec<(usize, f64)>> = Vec::with_capacity(sensors.len());
        for s in sensors {
            let d = to_base.transpose() * base_direction(&g, s);
            let mut terms = Vec::new();
            for a in 0..3 {
                if d[a].abs() <= 1e-12 {
                    continue;
                }
                let Some(o) = p
                    .frfs
                    .outputs
                    .iter()
                    .position(|x| x.node as i64 == s.node && x.axis == a)
                else {
                    return Err(format!(
                        "{sensor_file}: sensor {}: node = {} is not allowed at pose {}: a node \
                         the FRF files measured along every axis the sensor's direction has a \
                         part in ({} there, in the records' axes); the responses measured are {}",
                        s.name,
                        s.node,
                        frf_ids::pose_line(&p.frfs.pose),
                        ["X", "Y", "Z"][a],
                        responses(p)
                    ));
                };
                terms.push((o, d[a]));
            }
            reads.push(terms);
        }
        for (k, m) in
            p.id.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| super::locatable(m))
        {
            out.push(MeasuredShape {
                pose: p.frfs.pose,
                mode: k + 1,
                values: reads
                    .iter()
                    .map(|terms| terms.iter().map(|&(o, w)| w * m.shape.real[o]).sum())
                    .collect(),
            });
        }
    }
    Ok(out)
}

/// The responses a pose's FRF files measured, for a message: "1+X, 1+Y, ...".
fn responses(p: &PoseIdentification) -> String {
    p.frfs
        .outputs
        .iter()
        .map(|x| x.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The nodes (positions at the first pose, mm) and the modes (node vectors in the base frame)
/// of a universal file of the identified shapes at the sensors' nodes (module notes).
pub fn uff_modes(
    poses: &[PoseIdentification],
    scenario: &Scenario,
    sensors: &[Sensor],
    sensor_file: &str,
) -> Result<(Vec<UffNode>, Vec<UffMode>), String> {
    let mut labels: Vec<i64> = sensors.iter().map(|s| s.node).collect();
    labels.sort_unstable();
    labels.dedup();
    let mut nodes = Vec::new();
    let mut modes = Vec::new();
    for (k, p) in poses.iter().enumerate() {
        let g = geometry_at(scenario, &p.frfs.pose)?;
        let to_base = records_to_base(&g, p.frfs.axes);
        let mut rows: Vec<(i64, [usize; 3])> = Vec::new();
        for &l in &labels {
            let mut idx = [0; 3];
            for (a, slot) in idx.iter_mut().enumerate() {
                *slot = p
                    .frfs
                    .outputs
                    .iter()
                    .position(|x| x.node as i64 == l && x.axis == a)
                    .ok_or_else(|| {
                        format!(
                            "{sensor_file}: node {l} is not allowed for --uff-out at pose {}: \
                             the universal file holds each node's three translations, and the \
                             FRF files have no response {l}{} there (responses: {})",
                            frf_ids::pose_line(&p.frfs.pose),
                            ["+X", "+Y", "+Z"][a],
                            responses(p)
                        )
                    })?;
            }
            rows.push((l, idx));
        }
        if k == 0 {
            for &l in &labels {
                let s = sensors
                    .iter()
                    .find(|s| s.node == l)
                    .expect("a sensor's node");
                let position = match s.body {
                    SensorBody::Platform => g.p + g.rotation * s.position_m,
                    SensorBody::Limb(limb) => {
                        let lp = &g.limbs[limb];
                        lp.a - lp.frame.column(2) * s.position_m.x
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
        for (j, m) in
            p.id.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| super::locatable(m))
        {
            modes.push(UffMode {
                pose: Some(p.frfs.pose),
                mode: j + 1,
                frequency_hz: m.freq_hz,
                modal_mass: 1.0,
                damping_ratio: m.damping_ratio,
                values: rows
                    .iter()
                    .map(|(l, idx)| {
                        let v = Vector3::new(
                            m.shape.real[idx[0]],
                            m.shape.real[idx[1]],
                            m.shape.real[idx[2]],
                        );
                        (*l, to_base * v)
                    })
                    .collect(),
            });
        }
    }
    Ok((nodes, modes))
}

/// The files an identification writes, each optional (`--out`, `--shapes-out`, `--uff-out`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutputFiles {
    /// The frequencies CSV (`correlate --measured`, `update --measured`).
    pub frequencies: Option<PathBuf>,
    /// The shapes CSV at the sensors (`--shapes`); needs a scenario and sensors.
    pub shapes: Option<PathBuf>,
    /// The shapes as a universal file of datasets 164, 15 and 55 (`--uff`); needs a scenario
    /// and sensors.
    pub uff: Option<PathBuf>,
}

impl OutputFiles {
    /// Every file named, with the flag that names it.
    pub fn named(&self) -> Vec<(&'static str, &Path)> {
        [
            ("--out", &self.frequencies),
            ("--shapes-out", &self.shapes),
            ("--uff-out", &self.uff),
        ]
        .into_iter()
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect()
    }
}

/// The sensors the shapes are read at: their file's name (for refusals) and the sensors.
#[derive(Debug, Clone, Copy)]
pub struct SensorSet<'a> {
    /// The file, as given.
    pub file: &'a str,
    /// Its sensors.
    pub sensors: &'a [Sensor],
}

/// Write the identified `poses` to `files` (module notes): everything is computed first, so a
/// refusal (a sensor's node not measured) writes nothing; an existing file is kept unless
/// `force`. `written` hears of each file written, with what it holds ("frequencies", "shapes",
/// "shapes (universal file)"). `inputs`: the FRF files, named in the universal file's header.
/// The shapes need `scenario` (the sensors' frames at each pose) and `sensors`; without them
/// a shapes file asked for is refused.
pub fn write_outputs(
    files: &OutputFiles,
    scenario: Option<&Scenario>,
    sensors: SensorSet<'_>,
    inputs: &[String],
    poses: &[PoseIdentification],
    force: bool,
    written: &mut dyn FnMut(&str, &Path),
) -> anyhow::Result<()> {
    let need = || {
        scenario.ok_or_else(|| {
            anyhow::anyhow!(
                "--shapes-out and --uff-out need SCENARIO after the files: the sensors are \
                 placed on the machine's platform and limbs at each pose by its inverse position"
            )
        })
    };
    let shapes = match &files.shapes {
        Some(_) => Some(
            sensor_shapes(poses, need()?, sensors.sensors, sensors.file)
                .map_err(|e| anyhow::anyhow!(e))?,
        ),
        None => None,
    };
    let node_vectors = match &files.uff {
        Some(_) => Some(
            uff_modes(poses, need()?, sensors.sensors, sensors.file)
                .map_err(|e| anyhow::anyhow!(e))?,
        ),
        None => None,
    };
    if let Some(p) = &files.frequencies {
        measured::write_frequencies_as(p, &measured_modes(poses), force)?;
        written("frequencies", p);
    }
    if let (Some(p), Some(shapes)) = (&files.shapes, shapes) {
        measured::write_shapes_as(p, sensors.sensors, &shapes, force)?;
        written("shapes", p);
    }
    if let (Some(p), Some((nodes, modes))) = (&files.uff, node_vectors) {
        uff::write_as(
            p,
            &nodes,
            &modes,
            &format!("identified (covalid identify {})", inputs.join(" ")),
            force,
        )?;
        written("shapes (universal file)", p);
    }
    Ok(())
}
