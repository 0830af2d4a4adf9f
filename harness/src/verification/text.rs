//! The verification for people: `run`'s verdict table, the verification rows one block a
//! pose (`run` at its pose, `check` over the suite), and the formatting of a row's values,
//! difference and tolerance that the JUnit file shares. Every function returns the text; the
//! command line prints it.

use std::fmt::Write as _;

use super::pose::PoseValidation;
use crate::{
    report::{
        check::{CheckReport, ReferenceType, Row, Status, Summary},
        verdict::Rule,
    },
    scenario::{PoseSpec, Scenario},
};

/// A row's pose in words, or "work plane" for a row of the whole plane.
pub fn pose_label(p: &Option<PoseSpec>) -> String {
    p.map_or_else(
        || "work plane".to_string(),
        |p| {
            format!(
                "psi {} deg, theta {} deg, z {} mm",
                p.psi_deg, p.theta_deg, p.z_mm
            )
        },
    )
}

/// A row's values for people: one value, a range, or a list by its worst entry.
pub fn values(v: &[Option<f64>], worst: Option<usize>, digits: usize) -> String {
    let f = |x: &Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.digits$}"));
    match v.len() {
        0 => "-".into(),
        1 => f(&v[0]),
        2 => format!("{} to {}", f(&v[0]), f(&v[1])),
        n => match worst {
            Some(k) => format!("f{}: {} ({n})", k + 1, f(&v[k])),
            None => format!("{n} values"),
        },
    }
}

/// The entry with the largest |difference| (for lists).
pub fn worst(row: &Row) -> Option<usize> {
    row.difference_pct
        .iter()
        .enumerate()
        .max_by(|a, b| {
            let s = |x: &Option<f64>| x.map_or(f64::INFINITY, f64::abs);
            s(a.1).total_cmp(&s(b.1))
        })
        .map(|(k, _)| k)
}

/// A row's difference for people: the worst entry's, in %.
pub fn difference(row: &Row) -> String {
    match (row.rule, row.difference_pct.as_slice()) {
        (Rule::RelativePct, []) => "-".into(),
        (Rule::RelativePct, [d]) => d.map_or("-".into(), |d| format!("{d:+.4} %")),
        (Rule::RelativePct, ds) if ds.len() == 2 => {
            let k = worst(row).unwrap_or(0);
            ds[k].map_or("-".into(), |d| format!("{d:+.4} %"))
        }
        (Rule::RelativePct, ds) => {
            let k = worst(row).unwrap_or(0);
            ds[k].map_or("-".into(), |d| format!("{d:+.2e} %"))
        }
        _ => "-".into(),
    }
}

/// A row's tolerance for people, with its rule's direction.
pub fn tolerance(row: &Row) -> String {
    match row.rule {
        Rule::RelativePct if row.tolerance < 1e-3 => format!("<= {:.0e} %", row.tolerance),
        Rule::RelativePct => format!("<= {} %", row.tolerance),
        Rule::AtLeast => format!(">= {}", row.tolerance),
        Rule::AtMost => format!("<= {}", row.tolerance),
    }
}

/// A row in a line: its pose, quantity, values and note.
pub fn describe_row(r: &Row) -> String {
    let pose = r.pose.map_or_else(String::new, |p| {
        format!("(psi {}, theta {}, z {}) ", p.psi_deg, p.theta_deg, p.z_mm)
    });
    format!(
        "{pose}{}: {}",
        r.quantity,
        r.note.as_deref().unwrap_or("fails")
    )
}

/// The verification table, one block a scenario and pose.
pub fn check_table(report: &CheckReport) -> String {
    let mut s = String::new();
    for o in &report.scenarios {
        let Some(name) = &o.scenario else {
            let _ = writeln!(s, "== {}: could not be read (see the error below)", o.file);
            continue;
        };
        s.push_str(&rows_text(name, &o.file, &o.rows));
    }
    s.push('\n');
    s
}

/// `check`'s closing line: the rows by status, the scenarios that could not run, the time.
pub fn check_summary(summary: &Summary, seconds: f64, threads: usize) -> String {
    format!(
        "check: {} rows: {} pass, {} fail, {} known deviations; {} could not run (bad input); \
         {seconds:.1} s on {threads} thread(s)\n",
        summary.rows, summary.pass, summary.fail, summary.known_deviation, summary.errors,
    )
}

/// The rows of one scenario, one block a pose.
pub fn rows_text(name: &str, file: &str, rows: &[Row]) -> String {
    let mut s = String::new();
    let mut last: Option<Option<PoseSpec>> = None;
    for row in rows {
        if last != Some(row.pose) {
            let _ = writeln!(s);
            let _ = writeln!(s, "== {name} ({file}): {}", pose_label(&row.pose));
            let _ = writeln!(
                s,
                "  {:<52} {:<14} {:>20} {:>20} {:>12} {:>11}  status",
                "quantity", "type", "reference", "computed", "difference", "tolerance"
            );
            last = Some(row.pose);
        }
        let digits = if row.reference_type == ReferenceType::NonRegression {
            6
        } else {
            4
        };
        let k = worst(row);
        let _ = writeln!(
            s,
            "  {:<52} {:<14} {:>20} {:>20} {:>12} {:>11}  {}{}",
            row.quantity,
            row.reference_type.label(),
            values(&row.reference, k, digits),
            values(&row.computed, k, digits),
            difference(row),
            tolerance(row),
            row.status.label(),
            row.note
                .as_ref()
                .filter(|_| row.status != Status::Pass)
                .map_or(String::new(), |n| format!(": {n}"))
        );
    }
    s
}

fn opt(x: Option<f64>, width: usize, prec: usize) -> String {
    x.map_or_else(
        || format!("{:>width$}", "-"),
        |v| format!("{v:>width$.prec$}"),
    )
}

fn opt_signed(x: Option<f64>, width: usize, prec: usize) -> String {
    x.map_or_else(
        || format!("{:>width$}", "-"),
        |v| format!("{v:>+width$.prec$}"),
    )
}

/// `run`'s verdict table: the twin's settings, one line a mode (FE, the twin's eigen and
/// extrapolated frequencies, its impulse test by FFT, ESPRIT and pLSCF, the MAC, the verdict), the
/// shapes' orthogonality and the tolerances.
pub fn verdict_table(scenario: &Scenario, v: &PoseValidation) -> String {
    let mut s = String::new();
    let c = &v.twin.convergence;
    let _ = writeln!(
        s,
        "{}: psi {} deg, theta {} deg, z {} mm",
        scenario.name, v.pose.psi_deg, v.pose.theta_deg, v.pose.z_mm
    );
    let _ = match &v.config {
        Some(config) => {
            let sim = &config.sim;
            writeln!(
                s,
                "twin: {} segments per limb (linear twin also at {} and {}, extrapolated), dt \
                 {:.3e} s x {} substeps x {} sweeps, {:.0} Hz sampling, {:.3} s after one impulse",
                config.segments_per_limb,
                c.segments[1],
                c.segments[2],
                sim.dt_s,
                sim.substeps,
                sim.solver_sweeps,
                sim.sample_rate_hz(),
                sim.duration_s,
            )
        }
        None => writeln!(
            s,
            "twin: {} segments per limb (linear twin also at {} and {}, extrapolated); no \
             impulse test ([validation] time_domain = false)",
            c.segments[0], c.segments[1], c.segments[2],
        ),
    };
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>4} {:>10} {:>4} {:>10} {:>10} {:>9} {:>8} {:>8} {:>10} {:>8} {:>10} {:>8} {:>10} {:>8} {:>7}  verdict",
        "mode",
        "FE Hz",
        "twin",
        "N Hz",
        "inf Hz",
        "+/- Hz",
        "inf-FE%",
        "N-FE%",
        "FFT Hz",
        "FFT-N%",
        "ESPRIT Hz",
        "ESP-N%",
        "pLSCF Hz",
        "pLS-N%",
        "MAC"
    );
    for m in &v.verdict.modes {
        let _ = writeln!(
            s,
            "{:>4} {:>10.3} {:>4} {} {} {} {} {} {} {} {} {} {} {} {:>7.4}  {}",
            m.mode,
            m.fe_hz,
            m.twin_mode.map_or("-".to_string(), |t| t.to_string()),
            opt(m.twin_eigen_hz, 10, 3),
            opt(m.twin_extrapolated_hz, 10, 4),
            opt(m.twin_extrapolation_error_hz, 9, 5),
            opt_signed(m.eigen_gap_pct, 8, 4),
            opt_signed(m.discretisation_gap_pct, 8, 3),
            opt(m.twin_fft_hz, 10, 3),
            opt_signed(m.fft_gap_pct, 8, 4),
            opt(m.twin_esprit_hz, 10, 3),
            opt_signed(m.esprit_gap_pct, 8, 4),
            opt(m.twin_plscf_hz, 10, 3),
            opt_signed(m.plscf_gap_pct, 8, 4),
            m.mac,
            if m.pass {
                "pass".to_string()
            } else {
                format!("FAIL: {}", m.failures.join("; "))
            }
        );
    }
    let t = &scenario.tolerances;
    let sh = &v.verdict.shapes;
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "shapes: largest off-diagonal MAC {:.4}; cross-orthogonality: smallest diagonal {:.4}, \
         largest off-diagonal {:.4}",
        sh.largest_off_diagonal_mac,
        sh.cross_orthogonality_min_diagonal,
        sh.cross_orthogonality_max_off_diagonal
    );
    let _ = writeln!(
        s,
        "tolerances: |inf - FE| <= {} %, |FFT - N| <= {} %, |ESPRIT - N| <= {} %, |pLSCF - N| \
         <= {} %, MAC >= {}",
        t.eigen_vs_fe_pct,
        t.fft_vs_eigen_pct,
        t.esprit_vs_eigen_pct,
        t.plscf_vs_eigen_pct,
        t.mac_min
    );
    let _ = writeln!(
        s,
        "verdict: {}",
        if v.verdict.pass {
            "agreement"
        } else {
            "DISAGREEMENT"
        }
    );
    s
}
