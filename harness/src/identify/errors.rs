//! The kernel's refusals told in the user's terms: which file and record, which flag, which
//! value, and what is allowed ([`explain`]).

use covalid_numerics::identification::{IdentificationError as E, required_lines};

use super::{IdentifySettings, group::PoseFrfs};
use crate::calibration::frf_ids;

/// Why a pose could not be identified.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// Bad input (a record, the band, the order): exit 2.
    #[error("{0}")]
    Input(String),
    /// A decomposition that did not converge: exit 3.
    #[error("{0}")]
    Internal(String),
}

/// The refusal of `e`, met identifying `frfs` with `settings`.
pub fn explain(e: &E, frfs: &PoseFrfs, settings: &IdentifySettings) -> IdentifyError {
    let pose = frf_ids::pose_line(&frfs.pose);
    let f = &frfs.receptance.freqs_hz;
    let lines = |a: usize, b: usize| format!("{} lines {} to {} Hz", b - a + 1, f[a], f[b]);
    let band = settings
        .band_hz
        .map_or("every line (no --band)".to_string(), |(lo, hi)| {
            format!("--band {lo},{hi}")
        });
    let input = IdentifyError::Input;
    let record = |o: usize, i: usize| {
        let r = frfs.record(o, i);
        format!("{}: {}", r.file, r.name())
    };
    match e {
        E::NonFinite {
            line,
            freq_hz,
            output,
            input: i,
            value,
        } => input(format!(
            "{}: record 12, line {} ({freq_hz} Hz) = {value} (as receptance, m/N) is not \
             allowed: finite values at every line of the band ({band}){}",
            record(*output, *i),
            line + 1,
            if *freq_hz == 0.0 {
                "; a mobility or accelerance record is divided by s = i w, which is 0 at 0 Hz: \
                 start the band above 0 Hz"
            } else {
                ""
            }
        )),
        E::ZeroRecord { output, input: i } => input(format!(
            "{}: record 12 = 0 at every line of the band ({band}) is not allowed: a record \
             with a nonzero value (a zero record holds nothing to fit, and scaling it to unit \
             size would divide by zero)",
            record(*output, *i)
        )),
        E::NonUniformSpacing {
            line,
            freq_hz,
            expected_hz,
            spacing_hz,
            ..
        } => input(format!(
            "{}: record 12, abscissa of line {} = {freq_hz} Hz is not allowed: lines evenly \
             spaced over the band ({band}), and the grid through its end lines at {spacing_hz} \
             Hz puts it at {expected_hz} Hz (a missing or extra line, or unsorted lines)",
            record(0, 0),
            line + 1
        )),
        E::EmptyBand { .. } => input(format!(
            "{band} is not allowed at pose {pose}: a band that holds lines of the records \
             ({})",
            lines(0, f.len() - 1)
        )),
        E::ZeroFrequencyLine { line } => input(format!(
            "{band} is not allowed at pose {pose}: it holds the 0 Hz line (line {} of {}), where \
             the lower residual LR / (i w)^2 of LSFD is infinite: start the band above 0 Hz",
            line + 1,
            record(0, 0)
        )),
        E::TooFewLines {
            lines: n,
            required,
            what,
            order,
            outputs,
            inputs,
        } => {
            let highest = (1..=settings.max_order)
                .rev()
                .find(|&p| required_lines(p, *outputs, *inputs) <= *n);
            input(format!(
                "{band} with --max-order {} is not allowed at pose {pose}: the band holds {n} \
                 lines, and {what} at order {order} with {outputs} responses and {inputs} \
                 references needs at least {required} (as many equations as unknowns); widen \
                 the band{}",
                settings.max_order,
                match (what, highest) {
                    (&"pLSCF", Some(p)) => format!(", or lower --max-order to {p} or less"),
                    (&"LSFD", _) => ": LSFD fits more modes than the band's lines hold".into(),
                    _ => String::new(),
                }
            ))
        }
        E::DependentInputs {
            reciprocal_condition,
            min_allowed,
        } => input(format!(
            "the references at pose {pose} ({}) are not allowed as they are: they are not \
             independent (their Gram matrix over the band has a reciprocal condition of \
             {reciprocal_condition:.3e}, at least {min_allowed:.1e} is needed): two references \
             measure the same thing; leave one out",
            frfs.inputs
                .iter()
                .map(|d| d.name())
                .collect::<Vec<_>>()
                .join(", ")
        )),
        E::IllConditioned {
            order,
            reciprocal_condition,
            min_allowed,
        } => input(format!(
            "--max-order {} is not allowed at pose {pose}: order {order}'s normal equations \
             cannot be solved (reciprocal condition {reciprocal_condition:.3e}, at least \
             {min_allowed:.1e} is needed): the data do not determine a model of that order; \
             lower --max-order below {order}",
            settings.max_order
        )),
        E::InvalidParameter {
            name,
            value,
            allowed,
        } => match *name {
            "Band::min_hz" | "Band::max_hz" => input(format!(
                "{band} is not allowed: {name} = {value}: {allowed}"
            )),
            "tau_s" => input(format!(
                "{}: ID line (window) tau_s = {value} is not allowed: {allowed}",
                record(0, 0)
            )),
            _ => IdentifyError::Internal(format!(
                "the identification refused its own parameter {name} = {value} ({allowed}): a \
                 bug, please report it"
            )),
        },
        E::Empty { what } => input(format!(
            "pose {pose} is not allowed: its FRF set has no {what} (record {})",
            record(0, 0)
        )),
        E::LengthMismatch { .. } => IdentifyError::Internal(format!(
            "pose {pose}: the FRF set was built with the wrong size ({e}): a bug, please report it"
        )),
        E::BadFrequency { line, value_hz } => input(format!(
            "{}: record 12, abscissa of line {} = {value_hz} Hz is not allowed: a finite \
             frequency of 0 Hz or more",
            record(0, 0),
            line + 1
        )),
        E::NoConvergence { what, order } => IdentifyError::Internal(format!(
            "pose {pose}: the {what} did not converge (model order {order}); try a lower \
             --max-order or a narrower band, and please report it"
        )),
    }
}
