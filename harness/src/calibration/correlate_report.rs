//! What `covalid correlate` tells people: the JSON report of a correlation (pairs, MAC,
//! COMAC, the sensors' autoMAC) and its tables. The correlation itself is
//! [`super::correlate`]'s.

use std::fmt::Write as _;

use crate::{
    calibration::correlate::{PairingSettings, PoseCorrelation},
    calibration::measured::Measurements,
    report::{
        SCHEMA_VERSION,
        correlate::{CorrelateReport, PairReport, PoseCorrelationReport, SensorComac},
    },
};

fn matrix(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// A MAC matrix whose rows of modes measured without a shape are NaN: those cells as null.
fn matrix_with_gaps(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<Option<f64>>> {
    m.row_iter()
        .map(|r| r.iter().map(|v| (!v.is_nan()).then_some(*v)).collect())
        .collect()
}

/// The JSON report of a correlation.
pub fn report(
    scenario: &crate::scenario::Scenario,
    measured: &str,
    m: &Measurements,
    poses: &[PoseCorrelation],
    settings: &PairingSettings,
) -> CorrelateReport {
    CorrelateReport {
        window: settings.window,
        min_mac: settings.min_mac,
        unpaired: poses
            .iter()
            .flat_map(|p| &p.pairs)
            .filter(|x| x.fe_mode.is_none())
            .count(),
        schema_version: SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        machine: crate::report::MachineReport::of(scenario),
        measured: measured.to_string(),
        sensors: m.sensors.iter().map(|s| s.name.clone()).collect(),
        poses: poses
            .iter()
            .map(|p| PoseCorrelationReport {
                pose: p.pose,
                paired_by: if p.by_shape {
                    "shape"
                } else if p.pairs.iter().any(|x| x.by_shape) {
                    "mixed"
                } else {
                    "frequency"
                }
                .into(),
                fe_hz: p.fe_hz.clone(),
                pairs: p
                    .pairs
                    .iter()
                    .map(|x| PairReport {
                        measured_mode: x.measured.mode,
                        measured_hz: x.measured.frequency_hz,
                        std_hz: x.measured.std_hz,
                        fe_mode: x.fe_mode.map(|j| j + 1),
                        fe_hz: x.fe_hz,
                        difference_pct: x.difference_pct,
                        normalised: x
                            .fe_hz
                            .map(|f| (f - x.measured.frequency_hz) / x.measured.std_hz),
                        mac: x.mac,
                        paired_by: if x.by_shape { "shape" } else { "frequency" }.into(),
                        ambiguous_with: x.ambiguous_with.iter().map(|j| j + 1).collect(),
                        fe_cluster: x.fe_cluster.iter().map(|j| j + 1).collect(),
                        unpaired: x.unpaired.map(|u| u.to_string()),
                    })
                    .collect(),
                mac_matrix: p.mac.as_ref().map(matrix_with_gaps),
                comac: p.comac.as_ref().map(|c| {
                    m.sensors
                        .iter()
                        .zip(c)
                        .map(|(s, v)| SensorComac {
                            sensor: s.name.clone(),
                            comac: *v,
                        })
                        .collect()
                }),
                automac: p.automac.as_ref().map(matrix),
                worst_automac: p.worst_automac().map(|(v, i, j)| (v, i + 1, j + 1)),
            })
            .collect(),
    }
}

/// The tables for people (also the recording's summary).
pub fn tables(r: &CorrelateReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: correlation with {} ({} poses; {})",
        r.scenario,
        r.measured,
        r.poses.len(),
        if r.sensors.is_empty() {
            "frequencies only".to_string()
        } else {
            format!("{} sensors", r.sensors.len())
        }
    );
    for p in &r.poses {
        let _ = writeln!(
            s,
            "\n== psi {} deg, theta {} deg, z {} mm: paired by {}",
            p.pose.psi_deg, p.pose.theta_deg, p.pose.z_mm, p.paired_by
        );
        let _ = writeln!(
            s,
            "{:>5} {:>11} {:>8} {:>4} {:>11} {:>9} {:>9} {:>7}  note",
            "meas", "f meas Hz", "std Hz", "FE", "f FE Hz", "diff %", "diff/std", "MAC"
        );
        for x in &p.pairs {
            let opt = |v: Option<f64>, w: usize, d: usize| {
                v.map_or(format!("{:>w$}", "-"), |v| format!("{v:>w$.d$}"))
            };
            let note = if let Some(why) = &x.unpaired {
                format!("UNPAIRED: {why}")
            } else if x.fe_mode.is_none() {
                "UNPAIRED".to_string()
            } else if !x.fe_cluster.is_empty() {
                format!(
                    "degenerate FE cluster {:?}: MAC with its span",
                    x.fe_cluster
                )
            } else if !x.ambiguous_with.is_empty() {
                format!(
                    "frequency alone cannot tell FE mode {} from {:?}",
                    x.fe_mode.unwrap_or(0),
                    x.ambiguous_with
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                s,
                "{:>5} {:>11.4} {:>8.4} {:>4} {} {} {} {}  {note}",
                x.measured_mode,
                x.measured_hz,
                x.std_hz,
                x.fe_mode.map_or("-".into(), |j| j.to_string()),
                opt(x.fe_hz, 11, 4),
                opt(x.difference_pct, 9, 3),
                opt(x.normalised, 9, 2),
                opt(x.mac, 7, 4),
            );
        }
        if let Some(mac) = &p.mac_matrix {
            let _ = writeln!(
                s,
                "MAC (measured modes as rows, FE modes 1 to {}):",
                p.fe_hz.len()
            );
            for (i, row) in mac.iter().enumerate() {
                let cells: Vec<String> = row
                    .iter()
                    .map(|v| v.map_or_else(|| "   -".to_string(), |v| format!("{v:.2}")))
                    .collect();
                let _ = writeln!(s, "  {:>3}: {}", i + 1, cells.join(" "));
            }
        }
        if let Some(c) = &p.comac {
            let cells: Vec<String> = c
                .iter()
                .map(|x| format!("{} {:.3}", x.sensor, x.comac))
                .collect();
            let _ = writeln!(s, "COMAC: {}", cells.join(", "));
        }
        if let Some((v, i, j)) = p.worst_automac {
            let _ = writeln!(
                s,
                "autoMAC of the paired FE modes at these sensors: largest {v:.3} (modes {i} and \
                 {j}){}",
                if v > crate::calibration::correlate::AUTOMAC_DISTINCT {
                    ": these sensors hardly tell them apart"
                } else {
                    ": the sensors tell them apart"
                }
            );
        }
    }
    if r.unpaired > 0 {
        let _ = writeln!(
            s,
            "\n{} measured mode(s) UNPAIRED (see the notes): no FE mode within the window {:.0} %{} \
             explains them; `covalid update` leaves them out of the fit and says so",
            r.unpaired,
            100.0 * r.window,
            if r.sensors.is_empty() {
                String::new()
            } else {
                format!(" with MAC >= {}", r.min_mac)
            }
        );
    }
    s
}
