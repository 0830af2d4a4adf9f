//! The JSON report of an identification ([`crate::report::identify`]), from its results.

use covalid_numerics::identification::{
    Multiplicity, PoleStatus, SelectionParams, StabilityCriteria,
};

use super::{Dof, PoseIdentification, measurement_std_hz, window_sentence};
use crate::{
    calibration::frf_ids::Window,
    report::{
        MachineReport, SCHEMA_VERSION,
        identify::{
            CriteriaReport, DiagramPoleReport, DofReport, FracReport, IdentifyReport, ModeReport,
            MultiplicityReport, PoseIdentifyReport, ShapeEntry, StabilisationReport, WindowRemoved,
        },
    },
    scenario::Scenario,
};

/// Units and conventions, in one sentence for the report.
pub const CONVENTION: &str = "SI: frequencies Hz, poles rad/s, damping ratios as fractions \
    (not percent), FRFs as receptance m/N (mobility and accelerance records divided by s and \
    s^2 at their own s), time dependence e^{i w t}; directions +X +Y +Z of the records' axes \
    (`axes` of each pose); shapes unitless (complex: largest entry of magnitude 1; the \
    frequencies file's std_hz is the order spread and the fit's standard deviation in \
    quadrature, at least 1e-6 of the frequency)";

fn dof(d: &Dof) -> DofReport {
    DofReport {
        node: d.node,
        direction: d.direction(),
    }
}

fn status(s: PoleStatus) -> &'static str {
    match s {
        PoleStatus::Stable => "stable",
        PoleStatus::FrequencyDamping => "frequency_damping",
        PoleStatus::FrequencyVector => "frequency_vector",
        PoleStatus::Frequency => "frequency",
        PoleStatus::New => "new",
    }
}

/// The report of `poses`.
pub fn report(
    files: &[String],
    scenario: Option<&Scenario>,
    max_order: usize,
    poses: &[PoseIdentification],
) -> IdentifyReport {
    let c = StabilityCriteria::default();
    let sel = SelectionParams::default();
    IdentifyReport {
        schema_version: SCHEMA_VERSION,
        covalid_version: env!("CARGO_PKG_VERSION"),
        files: files.to_vec(),
        scenario: scenario.map(|s| s.name.clone()),
        machine: scenario.map(MachineReport::of),
        convention: CONVENTION,
        criteria: CriteriaReport {
            freq_rel: c.freq_rel,
            damping_rel: c.damping_rel,
            mac_min: c.mac_min,
            max_damping: c.max_damping,
            min_order_share: sel.min_order_share,
            coincidence_ratio: sel.coincidence_ratio,
        },
        max_order,
        identified: poses
            .iter()
            .all(|p| p.id.modes.iter().any(super::locatable)),
        poses: poses.iter().map(pose_report).collect(),
    }
}

fn pose_report(p: &PoseIdentification) -> PoseIdentifyReport {
    let f = &p.frfs;
    PoseIdentifyReport {
        pose: f.pose,
        axes: f.axes,
        window: f.window,
        window_removed: WindowRemoved {
            tau_s: f.window.tau_s(),
            shift_per_s: match f.window {
                Window::None => 0.0,
                Window::Exponential { tau_s } => 1.0 / tau_s,
            },
            sentence: window_sentence(f.window),
        },
        outputs: f.outputs.iter().map(dof).collect(),
        inputs: f.inputs.iter().map(dof).collect(),
        band_hz: [p.band_hz.0, p.band_hz.1],
        band_lines: p.band_lines,
        modes: p
            .id
            .modes
            .iter()
            .enumerate()
            .map(|(k, m)| ModeReport {
                mode: k + 1,
                frequency_hz: m.freq_hz,
                std_hz: measurement_std_hz(m),
                written: super::locatable(m),
                order_spread_hz: m.std_hz,
                fit_std_hz: m.fit_std_hz,
                damping_ratio: m.damping_ratio,
                damping_order_spread: m.std_damping,
                fit_std_damping: m.fit_std_damping,
                pole_rad_per_s: [m.s.re, m.s.im],
                mpc: m.shape.mpc,
                mpd_deg: m.shape.mpd_deg,
                multiplicity: match m.multiplicity {
                    Multiplicity::Single {
                        singular_value_ratio,
                    } => MultiplicityReport::Single {
                        singular_value_ratio,
                    },
                    Multiplicity::ProbablyCoincident {
                        singular_value_ratio,
                    } => MultiplicityReport::ProbablyCoincident {
                        singular_value_ratio,
                    },
                    Multiplicity::Undetermined => MultiplicityReport::Undetermined,
                },
                shape: f
                    .outputs
                    .iter()
                    .zip(&m.shape.complex)
                    .map(|(d, v)| ShapeEntry {
                        node: d.node,
                        direction: d.direction(),
                        re: v.re,
                        im: v.im,
                    })
                    .collect(),
                cluster_poles: m.selection.poles,
                order_share: m.selection.order_share,
                orders: [m.selection.orders.0, m.selection.orders.1],
            })
            .collect(),
        stabilisation: StabilisationReport {
            orders: p.id.diagram.orders.clone(),
            poles: p
                .id
                .diagram
                .poles
                .iter()
                .map(|q| DiagramPoleReport {
                    order: q.order,
                    frequency_hz: q.freq_hz,
                    damping_ratio: q.damping_ratio,
                    status: status(q.status),
                    marker: q.status.marker(),
                })
                .collect(),
            dropped: p.id.diagram.dropped,
        },
        frac: (0..f.outputs.len())
            .flat_map(|o| (0..f.inputs.len()).map(move |i| (o, i)))
            .map(|(o, i)| {
                let r = f.record(o, i);
                FracReport {
                    file: r.file.clone(),
                    record: r.index,
                    output: dof(&f.outputs[o]),
                    input: dof(&f.inputs[i]),
                    frac: p.id.frac[(o, i)],
                }
            })
            .collect(),
        lsfd_condition: p.id.model.condition,
        poles_refined: p.id.model.refinement.as_ref().is_some_and(|r| r.accepted),
    }
}
