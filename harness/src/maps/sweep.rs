//! Design sweeps (the paper's Figs. 9 to 11): f1min over the work plane, and with `frf` the
//! largest peak tool-point compliance, against a design parameter: the base radius r_b (every
//! limb's base joint, or rail, at one radius); one scale lambda on every platform-joint (or
//! every base-joint and rail) stiffness; lambda on each platform-joint component (the A3's S
//! joint: short, long, cross axis) per axis. [`sweep`] evaluates a [`SweepSpec`] into the
//! report; [`figures`], [`write_csv`] and [`table`] give it to people. `covalid sweep` parses
//! its flags into the spec and prints.

use clap::ValueEnum;
use covalid_model::{
    Params,
    machine::BaseSide,
    sensitivity::{JointRef, LimbScalar, LimbSet, Parameter},
    workplane::Grid,
};

use crate::{
    maps::figures::{SweepFigure, SweepSeries},
    maps::workplane::{MapPose, create_output, work_plane_f1min},
    report::sweep::{CurveReport, FrfDamping, RbRule, SweepCompliance, SweepPoint, SweepReport},
    scenario::Scenario,
};

/// Which sweeps to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SweepKind {
    /// f1min against the base radius r_b (Fig. 9).
    Rb,
    /// f1min against one scale lambda on all platform-joint, and separately all base-joint (and
    /// rail), stiffness
    /// (Fig. 10).
    Joints,
    /// f1min against lambda on each platform-joint component (the A3: short, long, cross axis), per limb
    /// axis x, y, z (Fig. 11).
    SComponents,
    /// All three.
    All,
}

/// What a sweep varies, and how (the flags of `covalid sweep`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSpec {
    pub kind: SweepKind,
    /// Smallest and largest lambda, and how many values (evenly in log lambda; 1 added when
    /// inside).
    pub lambda_min: f64,
    pub lambda_max: f64,
    pub lambda_steps: usize,
    /// Smallest and largest r_b, mm, and how many values (evenly spaced).
    pub rb_min_mm: f64,
    pub rb_max_mm: f64,
    pub rb_steps: usize,
    /// How r_p and H follow r_b.
    pub rb_rule: RbRule,
    /// Also the largest peak compliance over each plane.
    pub frf: bool,
    /// With `frf`, what the swept joints' dampers do.
    pub frf_damping: FrfDamping,
}

/// Why a sweep stopped: the user's input (a flag, or a design the sweep reaches that the
/// model refuses), or the program.
#[derive(Debug)]
pub enum SweepError {
    Input(anyhow::Error),
    Internal(anyhow::Error),
}

/// One sweep curve: a name, what varies, and the scenario variant at each x.
pub struct Curve {
    pub figure: &'static str,
    pub name: String,
    pub parameter: String,
    pub x: Vec<f64>,
    pub variants: Vec<(Params, Grid)>,
}

fn lambdas(args: &SweepSpec) -> Result<Vec<f64>, SweepError> {
    let (a, b) = (args.lambda_min, args.lambda_max);
    // 1e-3 to 1e3: three decades either way cover any design study; beyond them a joint is
    // effectively rigid or absent, and K loses the positive definiteness the solver needs.
    if !(a.is_finite() && b.is_finite() && a >= 1e-3 && b > a && b <= 1e3) {
        return Err(SweepError::Input(anyhow::anyhow!(
            "--lambda-min = {a}, --lambda-max = {b}: not allowed: \
             1e-3 <= lambda-min < lambda-max <= 1e3"
        )));
    }
    let n = args.lambda_steps;
    let mut v: Vec<f64> = (0..n)
        .map(|i| (a.ln() + (b.ln() - a.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect();
    if a <= 1.0 && b >= 1.0 && !v.iter().any(|&x| (x - 1.0).abs() < 1e-12) {
        v.push(1.0);
        v.sort_by(f64::total_cmp);
    }
    Ok(v)
}

/// `base` with every parameter scaled by `lambda`, each limb's value from its own (a shared
/// set's limbs may differ in an asymmetric machine: setting them all from the first limb's
/// value would make them equal).
fn scaled(base: &Params, parameters: &[Parameter], lambda: f64, damping: FrfDamping) -> Params {
    // The dampers at their nominal values: a ratio's would otherwise follow the stiffness.
    let mut base = base.clone();
    covalid_model::sensitivity::hold_dampers(&mut base.machine);
    let base = &base;
    let mut p = base.clone();
    for &q in parameters {
        let singles: Vec<Parameter> = match q {
            Parameter::Limbs { limbs, scalar } => limbs
                .iter()
                .map(|i| Parameter::Limbs {
                    limbs: LimbSet::one(i),
                    scalar,
                })
                .collect(),
            platform => vec![platform],
        };
        for one in singles {
            one.set(&mut p, one.get(base) * lambda);
            if damping == FrfDamping::Ratio {
                one.scale_damper(&mut p, lambda.sqrt());
            }
        }
    }
    p
}

/// The one base radius every limb shares (its base joint's, or its rail's, r coordinate with
/// no tangential offset), m: what the r_b sweep varies.
pub fn base_radius(params: &Params) -> Option<f64> {
    let radii: Vec<(f64, f64)> = params
        .machine
        .limbs
        .iter()
        .map(|l| match &l.base {
            BaseSide::Through { joint, .. } => (joint.point_m.x, joint.point_m.y),
            BaseSide::Rail { rail, .. } => (rail.origin_m.x, rail.origin_m.y),
        })
        .collect();
    let first = radii.first()?.0;
    radii
        .iter()
        .all(|&(r, t)| r == first && t == 0.0 && r > 0.0)
        .then_some(first)
}

/// Every spring component of one joint of every limb: each component and axis once, over the
/// limbs that have it (an Exechon's U joints' spin springs on two limbs, its S joint's on the
/// third), so that "all base joints" scales every spring those joints have.
fn joint_springs(params: &Params, joint: JointRef) -> Vec<Parameter> {
    let mut out: Vec<Parameter> = Vec::new();
    for p in Parameter::all(params) {
        let Parameter::Limbs {
            limbs,
            scalar: s @ LimbScalar::Spring { joint: j, .. },
        } = p
        else {
            continue;
        };
        if j != joint {
            continue;
        }
        match out.iter_mut().find_map(|q| match q {
            Parameter::Limbs { limbs: set, scalar } if *scalar == s => Some(set),
            _ => None,
        }) {
            Some(set) => set.0 |= limbs.0,
            None => out.push(p),
        }
    }
    out
}

/// The curves of `args` about `scenario`'s design, each value's variant and grid.
pub fn curves(
    scenario: &Scenario,
    base_grid: Grid,
    args: &SweepSpec,
) -> Result<Vec<Curve>, SweepError> {
    let base = &scenario.params;
    let mut out = Vec::new();
    let want = |k: SweepKind| args.kind == k || args.kind == SweepKind::All;
    if want(SweepKind::Rb) {
        let Some(rb0) = base_radius(base) else {
            return Err(SweepError::Input(anyhow::anyhow!(
                "--kind rb is not allowed for {}: the r_b sweep sets one base radius for every \
                 limb, and this machine's limbs do not share one (their base joints or rails \
                 differ in r_mm, or have a t_mm offset)",
                scenario.name
            )));
        };
        let (a, b) = (args.rb_min_mm, args.rb_max_mm);
        if !(a.is_finite() && b.is_finite() && a > 0.0 && b > a) {
            return Err(SweepError::Input(anyhow::anyhow!(
                "--rb-min = {a}, --rb-max = {b}: not allowed: 0 < rb-min < rb-max (mm)"
            )));
        }
        let n = args.rb_steps;
        let x: Vec<f64> = (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect();
        let variants = x
            .iter()
            .map(|&rb_mm| {
                let mut p = base.clone();
                let rb = rb_mm * 1e-3;
                let s = rb / rb0;
                let mut g = base_grid;
                for l in &mut p.machine.limbs {
                    match &mut l.base {
                        BaseSide::Through { joint, .. } => joint.point_m.x = rb,
                        BaseSide::Rail { rail, .. } => rail.origin_m.x = rb,
                    }
                    if args.rb_rule == RbRule::Proportional {
                        l.platform_joint.point_m.x *= s;
                    }
                }
                if args.rb_rule == RbRule::Proportional {
                    g.z_m = base_grid.z_m * s;
                }
                (p, g)
            })
            .collect();
        out.push(Curve {
            figure: "rb",
            name: format!(
                "r_b ({} rule)",
                args.rb_rule
                    .to_possible_value()
                    .map_or_else(String::new, |v| v.get_name().to_owned())
            ),
            parameter: "limb.base_joint.r_mm".into(),
            x,
            variants,
        });
    }
    let lam = if want(SweepKind::Joints) || want(SweepKind::SComponents) {
        lambdas(args)?
    } else {
        Vec::new()
    };
    let lambda_curve =
        |figure: &'static str, name: String, parameter: String, ps: Vec<Parameter>| Curve {
            figure,
            name,
            parameter,
            x: lam.clone(),
            variants: lam
                .iter()
                .map(|&l| (scaled(base, &ps, l, args.frf_damping), base_grid))
                .collect(),
        };
    const AXES: [&str; 3] = ["x", "y", "z"];
    if want(SweepKind::Joints) {
        let mut base_side = joint_springs(base, JointRef::Base);
        base_side.extend(joint_springs(base, JointRef::Rail));
        out.push(lambda_curve(
            "joints",
            "all platform joints".into(),
            "limb.platform_joint.*".into(),
            joint_springs(base, JointRef::Platform),
        ));
        out.push(lambda_curve(
            "joints",
            "all base joints (and rails)".into(),
            "limb.base_joint.*, limb.rail.*".into(),
            base_side,
        ));
    }
    if want(SweepKind::SComponents) {
        let components = &base.machine.limbs[0]
            .platform_joint
            .translational
            .components;
        for (a, axis) in AXES.iter().enumerate() {
            let figure = match a {
                0 => "s-components-x",
                1 => "s-components-y",
                _ => "s-components-z",
            };
            for (c, component) in components.iter().enumerate() {
                let p = Parameter::Limbs {
                    limbs: LimbSet::first_n(base.machine.limbs.len()),
                    scalar: LimbScalar::Spring {
                        joint: JointRef::Platform,
                        rotational: false,
                        component: c as u8,
                        axis: a as u8,
                    },
                };
                if !p.exists(base) || component.stiffness[a].is_none() {
                    continue;
                }
                let name = if component.name.is_empty() {
                    format!("platform joint {axis}")
                } else {
                    format!("{} {axis}", component.name.replace('_', " "))
                };
                let field = if component.name.is_empty() {
                    format!("limb.platform_joint.translational.{axis}_n_per_um")
                } else {
                    format!(
                        "limb.platform_joint.translational.{}.{axis}_n_per_um",
                        component.name
                    )
                };
                out.push(lambda_curve(figure, name, field, vec![p]));
            }
        }
    }
    Ok(out)
}

/// The figures: one per sweep figure of f1min, and with `--frf` one of the largest peak
/// compliance beside each (named `<figure>-compliance`, um/N).
pub fn figures(report: &SweepReport, scenario: &Scenario) -> Vec<(String, SweepFigure)> {
    let mut names: Vec<&str> = Vec::new();
    for c in &report.curves {
        if !names.contains(&c.figure.as_str()) {
            names.push(&c.figure);
        }
    }
    let compliance = report.nominal_compliance.is_some();
    let mut out = Vec::new();
    for name in names {
        out.push((name.to_string(), f1min_figure(report, scenario, name)));
        if compliance {
            let mut fig = f1min_figure(report, scenario, name);
            fig.title = fig.title.replacen("f1min", "peak compliance", 1);
            // The damping rule goes in the axis label: the titles already fill the width.
            fig.y_label = match (name, report.frf_damping) {
                ("rb", _) => "largest peak |H_dd| over the plane (um/N)",
                (_, Some(FrfDamping::Ratio)) => "largest peak |H_dd| (um/N), damping ratio held",
                _ => "largest peak |H_dd| (um/N), dampers fixed",
            }
            .into();
            for (series, c) in fig
                .series
                .iter_mut()
                .zip(report.curves.iter().filter(|c| c.figure == name))
            {
                series.y = c
                    .points
                    .iter()
                    .map(|p| p.compliance.map_or(f64::NAN, |h| h.peak_max_m_per_n * 1e6))
                    .collect();
            }
            out.push((format!("{name}-compliance"), fig));
        }
    }
    out
}

/// The f1min figure `name`: its curves against their swept value.
fn f1min_figure(report: &SweepReport, scenario: &Scenario, name: &str) -> SweepFigure {
    let series = report
        .curves
        .iter()
        .filter(|c| c.figure == name)
        .map(|c| SweepSeries {
            name: c.name.clone(),
            x: c.points.iter().map(|p| p.x).collect(),
            y: c.points.iter().map(|p| p.f1min_hz).collect(),
        })
        .collect();
    let (title, x_label, log_x, reference_x) = match name {
        "rb" => (
            format!(
                "{}: f1min against the base radius r_b ({} rule)",
                scenario.name,
                report
                    .rb_rule
                    .to_possible_value()
                    .map_or_else(String::new, |v| v.get_name().to_owned())
            ),
            "r_b (mm)".to_string(),
            false,
            base_radius(&scenario.params).map(|r| r * 1e3),
        ),
        "joints" => (
            format!(
                "{}: f1min against a scale lambda on the joint stiffness",
                scenario.name
            ),
            "lambda".to_string(),
            true,
            Some(1.0),
        ),
        other => (
            format!(
                "{}: f1min against lambda on each platform-joint component, {} axis",
                scenario.name,
                other.trim_start_matches("s-components-")
            ),
            "lambda".to_string(),
            true,
            Some(1.0),
        ),
    };
    SweepFigure {
        title,
        x_label,
        y_label: "f1min (Hz)".into(),
        log_x,
        series,
        reference_x,
    }
}

/// Evaluate the curves on the current rayon pool: f1min (and with `spec.frf` the largest peak
/// compliance) of the nominal design and of every variant. `progress` is called once a pose
/// of every map.
pub fn sweep(
    scenario: &Scenario,
    grid: Grid,
    spec: &SweepSpec,
    curves: &[Curve],
    progress: &(dyn Fn() + Sync),
) -> Result<SweepReport, SweepError> {
    let unusable = |e: crate::maps::workplane::MapError| {
        if e.is_input() {
            SweepError::Input(anyhow::anyhow!("the sweep reaches an unusable design: {e}"))
        } else {
            SweepError::Internal(anyhow::anyhow!(e))
        }
    };
    let f1min = |params: &Params, g: Grid| work_plane_f1min(params, g, progress).map_err(unusable);
    let compliance = |params: &Params, g: Grid| -> Result<Option<SweepCompliance>, SweepError> {
        if !spec.frf {
            return Ok(None);
        }
        crate::maps::compliance::compute(params, g, false, &|_| Vec::new(), progress)
            .map(|map| map.largest_peak())
            .map_err(unusable)
    };
    let nominal = f1min(&scenario.params, grid)?.0;
    let nominal_compliance = compliance(&scenario.params, grid)?;
    let mut reports = Vec::with_capacity(curves.len());
    for c in curves {
        let mut points = Vec::with_capacity(c.x.len());
        for (&x, (p, g)) in c.x.iter().zip(&c.variants) {
            let (f, at): (f64, MapPose) = f1min(p, *g)?;
            points.push(SweepPoint {
                x,
                f1min_hz: f,
                at,
                z_mm: g.z_m * 1e3,
                compliance: compliance(p, *g)?,
            });
        }
        reports.push(CurveReport {
            figure: c.figure.into(),
            name: c.name.clone(),
            parameter: c.parameter.clone(),
            points,
        });
    }
    Ok(SweepReport {
        schema_version: crate::report::SCHEMA_VERSION,
        scenario: scenario.name.clone(),
        machine: crate::report::MachineReport::of(scenario),
        grid: grid.points_per_side,
        z_mm: grid.z_m * 1e3,
        theta_max_deg: crate::scenario::ranges::deg(grid.theta_max_rad),
        elements_per_limb: scenario.params.mesh.elements_per_limb,
        rb_rule: spec.rb_rule,
        nominal_f1min_hz: nominal,
        frf_damping: nominal_compliance.is_some().then_some(spec.frf_damping),
        nominal_compliance,
        curves: reports,
    })
}

/// The report as `sweep.csv`: one row a curve point (the compliance's cells empty without
/// `frf`).
pub fn write_csv(report: &SweepReport, path: &std::path::Path, force: bool) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(create_output(path, force)?);
    w.write_record([
        "figure",
        "curve",
        "parameter",
        "x",
        "f1min_hz",
        "theta_x_deg",
        "theta_y_deg",
        "z_mm",
        "peak_max_m_per_n",
        "peak_max_axis",
        "peak_max_at_hz",
        "peak_max_theta_x_deg",
        "peak_max_theta_y_deg",
    ])?;
    for c in &report.curves {
        for p in &c.points {
            // The compliance's cells, empty without --frf.
            let h = p.compliance.map_or_else(
                || vec![String::new(); 5],
                |h| {
                    vec![
                        format!("{:.9e}", h.peak_max_m_per_n),
                        h.axis.to_string(),
                        format!("{:.6}", h.at_hz),
                        format!("{:.6}", h.at.theta_x_deg),
                        format!("{:.6}", h.at.theta_y_deg),
                    ]
                },
            );
            w.write_record(
                [
                    c.figure.clone(),
                    c.name.clone(),
                    c.parameter.clone(),
                    format!("{}", p.x),
                    format!("{:.9}", p.f1min_hz),
                    format!("{:.6}", p.at.theta_x_deg),
                    format!("{:.6}", p.at.theta_y_deg),
                    format!("{}", p.z_mm),
                ]
                .into_iter()
                .chain(h),
            )?;
        }
    }
    w.flush()?;
    Ok(())
}

/// The table for people: the nominal design, then every curve; `maps` maps of `per_map`
/// poses solved in `seconds`.
pub fn table(report: &SweepReport, maps: usize, per_map: usize, seconds: f64) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: f1min over the work plane z = {} mm, theta <= {} deg ({} x {} grid, {} poses a map), n = {}",
        report.scenario,
        report.z_mm,
        report.theta_max_deg,
        report.grid,
        report.grid,
        per_map,
        report.elements_per_limb
    );
    let _ = writeln!(
        s,
        "nominal design: f1min = {:.3} Hz",
        report.nominal_f1min_hz
    );
    if let Some(d) = report.frf_damping {
        let _ = writeln!(s, "swept joints' dampers: {}", d.describe());
    }
    if let Some(h) = &report.nominal_compliance {
        let _ = writeln!(
            s,
            "nominal design: largest peak tool-point receptance |H_{a}{a}| = {:.4} um/N at {:.2} \
             Hz, ({:.1}, {:.1}) deg (the tool frame's x, y, z)",
            h.peak_max_m_per_n * 1e6,
            h.at_hz,
            h.at.theta_x_deg,
            h.at.theta_y_deg,
            a = h.axis
        );
    }
    for c in &report.curves {
        let _ = writeln!(s, "\n{} ({}), figure {}", c.name, c.parameter, c.figure);
        let _ = write!(
            s,
            "{:>10}  {:>10}  {:>22}",
            "x", "f1min (Hz)", "at (theta_x, theta_y)"
        );
        if report.nominal_compliance.is_some() {
            let _ = write!(
                s,
                "  {:>16}  {:>4}  {:>22}",
                "peak |H| (um/N)", "axis", "at"
            );
        }
        let _ = writeln!(s);
        for p in &c.points {
            let _ = write!(
                s,
                "{:>10.4}  {:>10.3}  {:>22}",
                p.x,
                p.f1min_hz,
                format!("({:.1}, {:.1}) deg", p.at.theta_x_deg, p.at.theta_y_deg)
            );
            if let Some(h) = &p.compliance {
                let _ = write!(
                    s,
                    "  {:>16.4}  {:>4}  {:>22}",
                    h.peak_max_m_per_n * 1e6,
                    h.axis,
                    format!("({:.1}, {:.1}) deg", h.at.theta_x_deg, h.at.theta_y_deg)
                );
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(s, "\n{maps} maps solved in {seconds:.2} s");
    s
}
