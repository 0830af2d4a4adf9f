//! `covalid lobes` as a library: the cut and the scan as a user states them, checked before
//! any work; one pose's lobes as the report the JSON, the table and the figure are made from;
//! the work-plane map's table. A script or a second front end calls these; the command line
//! only parses flags into a [`LobesRequest`] and prints.

use std::fmt::Write as _;

use super::{
    cut::{CutSpec, validate_rpm},
    lobes::{CuttingParams, LobesError, envelope},
    stability::{
        RPM_POINTS, ScanParams, StabilityError, ToolPointLobes, default_rpm_range, feed_rad,
        pose_lobes, rpm_grid,
    },
    stability_map::LobesMap,
};
use crate::{
    maps::plot::LobesFigure,
    report::lobes::{CutReport, LobeReport, LobesReport, ScanReport},
    scenario::{PoseSpec, Scenario},
};

/// Lobes drawn by default: five, k = 0..4. They reach down to a fifth of the speed whose
/// tooth-passing frequency is the chatter frequency; slower lobes crowd towards the absolute
/// limit, where the zero-order method (no process damping) is least trustworthy anyway.
pub const DEFAULT_LOBES: u32 = 5;

/// What the report says of the cutter's diameter.
const DIAMETER_NOTE: &str = "cutting data only: the zero-order method takes the immersion as \
                             angles, and the average directional coefficients use no other \
                             geometry of the cutter";

/// The cut and the scan as the user gives them (mm, deg, N/mm², rev/min).
#[derive(Debug, Clone, PartialEq)]
pub struct LobesRequest {
    pub cut: CutSpec,
    /// Feed direction, deg, from the platform's u axis about w (the tool axis).
    pub feed_deg: f64,
    /// The envelope's speed range, rev/min; `None` for [`default_rpm_range`]'s.
    pub rpm: Option<(f64, f64)>,
    /// Lobes drawn, k = 0 .. lobes - 1.
    pub lobes: u32,
    /// Chatter-frequency lines per half-power bandwidth of the narrowest mode in the band.
    pub lines_per_bandwidth: f64,
}

/// A checked request: the cut in SI and the scan's parameters for a scenario.
#[derive(Debug, Clone)]
pub struct CheckedRequest {
    pub cutting: CuttingParams,
    pub scan: ScanParams,
}

impl LobesRequest {
    /// Every field checked before any work: the cut, the speeds, the scan and the feed.
    pub fn check(&self) -> Result<CheckedRequest, LobesError> {
        let cutting = self.cut.validate()?;
        if let Some((lo, hi)) = self.rpm {
            validate_rpm(lo, hi)?;
        }
        let l = self.lines_per_bandwidth;
        if !(l.is_finite() && (2.0..=1000.0).contains(&l)) {
            return Err(LobesError::OutOfRange {
                field: "lines_per_bandwidth",
                value: l,
                allowed: "[2, 1000] (2 reads the limit up to 12.5 % high; 1000 is far past \
                          any need)",
            });
        }
        if !(self.feed_deg.is_finite() && self.feed_deg.abs() <= 360.0) {
            return Err(LobesError::OutOfRange {
                field: "feed_deg",
                value: self.feed_deg,
                allowed: "[-360, 360] deg",
            });
        }
        Ok(CheckedRequest {
            cutting,
            scan: ScanParams {
                lines_per_bandwidth: l,
                ..ScanParams::default()
            },
        })
    }

    /// The cut as the report echoes it; `cutting` is this cut validated (its SI form).
    pub fn cut_report(&self, cutting: &CuttingParams) -> CutReport {
        let c = &self.cut;
        CutReport {
            teeth: c.teeth,
            diameter_mm: c.diameter_mm,
            kt_n_per_mm2: c.kt_n_per_mm2,
            kr: c.kr,
            immersion_start_deg: c.start_deg,
            immersion_exit_deg: c.exit_deg,
            feed_deg: self.feed_deg,
            diameter_note: DIAMETER_NOTE.into(),
            teeth_in_cut: cutting.teeth_in_cut(),
            caveat: cutting.caveat().map(Into::into),
        }
    }
}

/// The scan for a scenario: the resolved band is judged on three times the modes its verdict
/// compares (at least six), as `covalid frf` judges it.
pub fn scan_for(scenario: &Scenario, scan: &ScanParams) -> ScanParams {
    ScanParams {
        checked_modes: 3 * scenario.tolerances.modes.max(6),
        ..*scan
    }
}

/// One pose's lobes, as `covalid lobes --json` prints them.
pub fn pose_report(
    scenario: &Scenario,
    pose: PoseSpec,
    request: &LobesRequest,
    checked: &CheckedRequest,
) -> Result<LobesReport, StabilityError> {
    let scan = scan_for(scenario, &checked.scan);
    let t = pose_lobes(
        &scenario.params,
        &pose.to_pose(),
        &checked.cutting,
        feed_rad(request.feed_deg),
        request.lobes as usize,
        &scan,
    )?;
    Ok(build_report(
        request,
        &checked.cutting,
        scenario,
        pose,
        &t,
        &scan,
    ))
}

/// The speed range and the rule that chose it, said in words for the report.
fn speed_range(request: &LobesRequest, t: &ToolPointLobes) -> (f64, f64, String) {
    if let Some((lo, hi)) = request.rpm {
        return (lo, hi, "--rpm as given".to_string());
    }
    let teeth = request.cut.teeth;
    let (lo, hi) = default_rpm_range(&t.lobes, teeth, request.lobes as usize, t.resolved_up_to_hz);
    let chatters = t.lobes.at_hz.is_finite();
    let f = if chatters {
        t.lobes.at_hz
    } else {
        t.resolved_up_to_hz
    };
    let rule = format!(
        "60 f*/(N K) to 1.5 n0*, f* = {} Hz the chatter frequency of the absolute limit{}, n0* \
         the speed of lobe 0 there, N = {teeth}, K = {} lobes: lobe K-1 ends at the range's \
         start, and lobe 0's minimum and rising flank show",
        (f * 1e3).round() / 1e3,
        if chatters {
            ""
        } else {
            "; nothing chatters, so the scan's top"
        },
        request.lobes
    );
    (lo, hi, rule)
}

fn build_report(
    request: &LobesRequest,
    cutting: &CuttingParams,
    scenario: &Scenario,
    pose: PoseSpec,
    t: &ToolPointLobes,
    scan: &ScanParams,
) -> LobesReport {
    let (rpm_lo, rpm_hi, rule) = speed_range(request, t);
    let rpms = rpm_grid(rpm_lo, rpm_hi, RPM_POINTS);
    let env = envelope(&t.lobes, &rpms);
    let finite = |v: f64| v.is_finite().then_some(v);
    let lines = &t.chatter_hz;
    let col = |c: usize| {
        let v = t.cutter_axes.column(c);
        [v.x, v.y, v.z]
    };
    let p = t.tool_point_base_m * 1e3;
    LobesReport {
        schema_version: crate::report::SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        machine: crate::report::MachineReport::of(scenario),
        pose,
        method: "zero-order (average tooth angle) lobes, Altintas & Budak 1995: \
                 harness/src/machining/lobes.rs (Z1)-(Z9)"
            .into(),
        frf_source: "FE direct solution of (K - w^2 M + i w C) at every chatter frequency, \
                     receptance at the tool point, the 2 x 2 block along the cutter frame's \
                     x (feed) and y (cutter_frame_base), m/N"
            .into(),
        cutter_frame_base: [col(0), col(1), col(2)],
        tool_point_base_mm: [p.x, p.y, p.z],
        cut: request.cut_report(cutting),
        scan: ScanReport {
            lo_hz: lines[0],
            hi_hz: lines[lines.len() - 1],
            lines: lines.len(),
            spacing_hz: lines[1] - lines[0],
            lines_per_bandwidth: scan.lines_per_bandwidth,
            narrowest_mode_hz: t.narrowest.natural_hz,
            narrowest_damping_ratio: t.narrowest.damping_ratio,
            narrowest_half_power_hz: t.narrowest.half_power_hz,
        },
        resolved_up_to_hz: t.resolved_up_to_hz,
        a_lim_min_mm: finite(t.lobes.a_lim_min_m * 1e3),
        chatter_hz_at_a_lim_min: finite(t.lobes.at_hz),
        rpm_rule: rule,
        spindle_rpm: rpms,
        a_lim_mm: env.iter().map(|a| a.map(|v| v * 1e3)).collect(),
        lobes: request.lobes as usize,
        curves: t
            .lobes
            .curves
            .iter()
            .map(|c| LobeReport {
                k: c.k,
                eigenvalue: c.eigenvalue,
                rpm: c.points.iter().map(|p| p.rpm).collect(),
                a_lim_mm: c.points.iter().map(|p| p.a_lim_m * 1e3).collect(),
                chatter_hz: c.points.iter().map(|p| p.chatter_hz).collect(),
            })
            .collect(),
    }
}

/// The lobes figure (`--png`): every lobe and the envelope, a_lim in mm against rev/min.
pub fn figure(r: &LobesReport) -> LobesFigure {
    let (lo, hi) = (r.spindle_rpm[0], r.spindle_rpm[r.spindle_rpm.len() - 1]);
    let pairs = |x: &[f64], y: &[f64]| x.iter().copied().zip(y.iter().copied()).collect();
    LobesFigure {
        title: format!(
            "{}: pose ({}, {}, {}); N = {}, K_t = {} N/mm², K_r = {}, {}..{}°, feed {}°",
            r.scenario,
            r.pose.psi_deg,
            r.pose.theta_deg,
            r.pose.z_mm,
            r.cut.teeth,
            r.cut.kt_n_per_mm2,
            r.cut.kr,
            r.cut.immersion_start_deg,
            r.cut.immersion_exit_deg,
            r.cut.feed_deg
        ),
        rpm_range: (lo, hi),
        lobes: r
            .curves
            .iter()
            .map(|c| (c.k, pairs(&c.rpm, &c.a_lim_mm)))
            .collect(),
        envelope: r
            .spindle_rpm
            .iter()
            .copied()
            .zip(r.a_lim_mm.iter().copied())
            .collect(),
        a_lim_min_mm: r.a_lim_min_mm,
    }
}

/// One pose's lobes for people: the cut, the scan, the absolute limit and the envelope.
pub fn table(r: &LobesReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: psi {} deg, theta {} deg, z {} mm; N = {}, K_t = {} N/mm^2, K_r = {}, immersion \
         {} to {} deg, feed {} deg from u (diameter {} mm: not used by the zero-order method)",
        r.scenario,
        r.pose.psi_deg,
        r.pose.theta_deg,
        r.pose.z_mm,
        r.cut.teeth,
        r.cut.kt_n_per_mm2,
        r.cut.kr,
        r.cut.immersion_start_deg,
        r.cut.immersion_exit_deg,
        r.cut.feed_deg,
        r.cut.diameter_mm
    );
    let _ = writeln!(
        s,
        "chatter frequencies: {} lines {:.2} to {:.2} Hz ({:.4} Hz apart: {} lines in the \
         {:.3} Hz half-power bandwidth of the mode at {:.2} Hz, zeta {:.2} %); mesh resolves \
         up to {:.1} Hz",
        r.scan.lines,
        r.scan.lo_hz,
        r.scan.hi_hz,
        r.scan.spacing_hz,
        r.scan.lines_per_bandwidth,
        r.scan.narrowest_half_power_hz,
        r.scan.narrowest_mode_hz,
        100.0 * r.scan.narrowest_damping_ratio,
        r.resolved_up_to_hz
    );
    if let Some(caveat) = &r.cut.caveat {
        let _ = writeln!(s, "note: {caveat}");
    }
    let _ = match (r.a_lim_min_mm, r.chatter_hz_at_a_lim_min) {
        (Some(a), Some(f)) => writeln!(
            s,
            "absolute stability limit: {a:.4} mm, chatter at {f:.2} Hz"
        ),
        _ => writeln!(
            s,
            "absolute stability limit: none (nothing in the band can chatter)"
        ),
    };
    let covered: Vec<(f64, f64)> = r
        .spindle_rpm
        .iter()
        .zip(&r.a_lim_mm)
        .filter_map(|(n, a)| a.map(|a| (*n, a)))
        .collect();
    let (lo, hi) = (r.spindle_rpm[0], r.spindle_rpm[r.spindle_rpm.len() - 1]);
    let least = covered.iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let greatest = covered.iter().max_by(|a, b| a.1.total_cmp(&b.1));
    let _ = writeln!(
        s,
        "envelope over {lo:.0} to {hi:.0} rev/min ({} speeds, {} covered by a lobe): {}",
        r.spindle_rpm.len(),
        covered.len(),
        match (least, greatest) {
            (Some(l), Some(g)) => format!(
                "least {:.4} mm at {:.0} rev/min, greatest {:.4} mm at {:.0} rev/min",
                l.1, l.0, g.1, g.0
            ),
            _ => "no lobe covers the range".into(),
        }
    );
    let _ = writeln!(s, "speed range: {}", r.rpm_rule);
    let _ = writeln!(
        s,
        "--json for the envelope and every lobe; --png for the figure."
    );
    s
}

/// The files a lobes map writes, in its folder: CSV, JSON, PNG.
pub const MAP_FILES: [&str; 3] = ["lobes-map.csv", "lobes-map.json", "lobes-map.png"];

/// The lobes map for people: where the plane chatters first and where it is stiffest.
pub fn map_table(
    scenario: &Scenario,
    m: &LobesMap,
    caveat: Option<&str>,
    threads: usize,
    seconds: f64,
) -> String {
    let g = &m.spec.grid;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: absolute stability limit over the work plane z = {} mm, theta <= {} deg, {} x {} \
         grid ({} poses), n = {}",
        scenario.name,
        g.z_m * 1e3,
        crate::scenario::ranges::deg(g.theta_max_rad),
        g.points_per_side,
        g.points_per_side,
        m.points.len(),
        scenario.params.mesh.elements_per_limb
    );
    if let Some(caveat) = caveat {
        let _ = writeln!(s, "note: {caveat}");
    }
    match m.extremes() {
        None => {
            let _ = writeln!(
                s,
                "  no pose can chatter in its band (or every pose is excluded)"
            );
        }
        Some((lo, hi)) => {
            let at = |i: usize| {
                format!(
                    "(theta_x, theta_y) = ({:.1}, {:.1}) deg",
                    m.points[i].theta_x_rad.to_degrees(),
                    m.points[i].theta_y_rad.to_degrees()
                )
            };
            for (label, i) in [("chatter first:", lo), ("stiffest:     ", hi)] {
                let _ = writeln!(
                    s,
                    "{label} a_lim,min {:.4} mm at {}, chatter {:.2} Hz",
                    m.a_lim_min_m[i] * 1e3,
                    at(i),
                    m.at_hz[i]
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "unreachable (marked): {} of {} poses",
        m.unreachable_count(),
        m.points.len()
    );
    let _ = writeln!(s, "solved in {seconds:.3} s on {threads} thread(s)");
    s
}
