//! The table `covalid identify` prints for people ([`table`]), as text: what a script would
//! print too, and what the command's own output is.

use std::fmt::Write as _;

use covalid_numerics::identification::IdentifiedMode;

use super::PoseIdentification;
use crate::calibration::frf_ids;

/// A mode's multiplicity as the table shows it: `single (ratio)`, `TWO? (ratio)` (sigma_2 /
/// sigma_1 of the residue matrix) or `- (1 ref)`.
pub fn multiplicity(m: &IdentifiedMode) -> String {
    use covalid_numerics::identification::Multiplicity as M;
    match m.multiplicity {
        M::Single {
            singular_value_ratio,
        } => format!("single ({singular_value_ratio:.3})"),
        M::ProbablyCoincident {
            singular_value_ratio,
        } => format!("TWO? ({singular_value_ratio:.3})"),
        M::Undetermined => "- (1 ref)".into(),
    }
}

/// The table `covalid identify` prints: per pose the FRF set, the window, the diagram, the
/// modes (frequency, the written std, damping and its spread, MPC, MPD, the orders the cluster
/// spans, the multiplicity), the modes not located, and FRAC; one line a row.
pub fn table(files: &[String], poses: &[PoseIdentification]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{}: {} pose(s), receptance (m/N) at each record's s, e^(i w t)",
        files.join(", "),
        poses.len()
    );
    for p in poses {
        let f = &p.frfs;
        let s = &f.receptance;
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "== {}: {} responses x {} references ({}), {} lines {:.3} to {:.3} Hz, axes {}",
            frf_ids::pose_line(&f.pose),
            s.outputs,
            s.inputs,
            f.outputs
                .iter()
                .map(|d| d.name())
                .collect::<Vec<_>>()
                .join(" "),
            p.band_lines,
            p.band_hz.0,
            p.band_hz.1,
            match f.axes {
                frf_ids::Axes::Tool => "tool",
                frf_ids::Axes::Base => "base",
            }
        );
        let _ = writeln!(t, "window: {}", super::window_sentence(f.window));
        let d = &p.id.diagram;
        let _ = writeln!(
            t,
            "diagram: orders {} to {}, {} poles kept ({} stable), {} dropped as not physical",
            d.orders.first().copied().unwrap_or(0),
            d.orders.last().copied().unwrap_or(0),
            d.poles.len(),
            d.poles
                .iter()
                .filter(|q| q.status == covalid_numerics::identification::PoleStatus::Stable)
                .count(),
            d.dropped
        );
        if p.id.modes.is_empty() {
            let _ = writeln!(
                t,
                "no mode identified: no pole stabilised over enough orders"
            );
            continue;
        }
        let _ = writeln!(
            t,
            "mode    freq Hz     std Hz  zeta %   +/- %     MPC  MPD deg  orders (share)   multiplicity"
        );
        for (k, m) in p.id.modes.iter().enumerate() {
            let _ = writeln!(
                t,
                "{:>4} {:>10.4} {:>10.2e} {:>7.3} {:>7.3} {:>7.4} {:>8.2}  {:>3}-{:<3} ({:.2})   {}",
                k + 1,
                m.freq_hz,
                super::measurement_std_hz(m),
                100.0 * m.damping_ratio,
                100.0 * m.fit_std_damping.unwrap_or(m.std_damping),
                m.shape.mpc,
                m.shape.mpd_deg,
                m.selection.orders.0,
                m.selection.orders.1,
                m.selection.order_share,
                multiplicity(m)
            );
        }
        let loose: Vec<String> =
            p.id.modes
                .iter()
                .enumerate()
                .filter(|(_, m)| !super::locatable(m))
                .map(|(k, m)| {
                    format!(
                        "{} ({:.3} Hz +/- {:.3})",
                        k + 1,
                        m.freq_hz,
                        super::measurement_std_hz(m)
                    )
                })
                .collect();
        if !loose.is_empty() {
            let _ = writeln!(
                t,
                "not located (std over half the frequency; not written to the files): {}",
                loose.join(", ")
            );
        }
        let fr: Vec<f64> = p.id.frac.iter().copied().collect();
        let (lo, hi) = fr
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let _ = writeln!(
            t,
            "FRAC of the FRFs against the identified model: {lo:.5} to {hi:.5}"
        );
    }
    let _ = writeln!(t);
    let _ = writeln!(
        t,
        "std Hz: the spread over the orders and the fit's standard deviation in quadrature (at \
         least 1e-6 of the frequency), as written to --out; zeta and +/- in percent; TWO?: the \
         residue matrix is not rank one (probably two coincident modes)."
    );
    t
}
