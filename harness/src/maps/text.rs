//! The work-plane maps for people: the frequency map's and the compliance map's tables, and
//! the names of their folders and files. Every function returns the text; the command line
//! prints it.

use std::fmt::Write as _;

use covalid_model::workplane::Grid;

use super::{
    compliance::{self, ComplianceMap},
    figures::{MapExtreme, MapFigure},
    workplane::WorkPlaneMap,
};
use crate::scenario::{Scenario, ranges::deg};

/// The folder name of a map: the scenario, the kind (`map`, `compliance`), the plane and the
/// grid.
pub fn stem(scenario: &Scenario, kind: &str, grid: &Grid) -> String {
    format!(
        "{}-{kind}-z{}-theta{}-grid{}",
        scenario.name,
        grid.z_m * 1e3,
        deg(grid.theta_max_rad),
        grid.points_per_side
    )
}

/// The files of a frequency map of `modes` modes: CSV, JSON, a PNG a mode.
pub fn map_files(modes: usize) -> Vec<String> {
    let mut names = vec!["map.csv".to_string(), "map.json".to_string()];
    names.extend((1..=modes).map(|j| format!("map-f{j}.png")));
    names
}

/// The files of a compliance map: CSV, JSON, a PNG a quantity of [`compliance::NAMES`].
pub fn compliance_files() -> Vec<String> {
    let slug = |n: &str| {
        n.replace("peak |H_", "peak-h")
            .replace("min Re H_", "min-re-h")
            .replace('|', "")
    };
    let mut names = vec!["compliance.csv".to_string(), "compliance.json".to_string()];
    names.extend(
        compliance::NAMES
            .iter()
            .map(|n| format!("compliance-{}.png", slug(n))),
    );
    names
}

/// The frequency map's table: each mode's least and greatest frequency and where, the
/// unreachable poses by kind, the time.
pub fn map_table(scenario: &Scenario, map: &WorkPlaneMap, threads: usize, seconds: f64) -> String {
    let g = &map.spec.grid;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: work plane z = {} mm, theta <= {} deg, {} x {} grid ({} poses), n = {}",
        scenario.name,
        g.z_m * 1e3,
        deg(g.theta_max_rad),
        g.points_per_side,
        g.points_per_side,
        map.points.len(),
        scenario.params.mesh.elements_per_limb
    );
    let _ = writeln!(
        s,
        "{:>5}  {:>10}  {:>22}  {:>10}  {:>22}",
        "mode", "min (Hz)", "at (theta_x, theta_y)", "max (Hz)", "at (theta_x, theta_y)"
    );
    match map.extremes() {
        None => {
            let _ = writeln!(s, "  every pose is marked unreachable and excluded");
        }
        Some(ext) => {
            for e in ext {
                let _ = writeln!(
                    s,
                    "{:>5}  {:>10.3}  {:>22}  {:>10.3}  {:>22}",
                    format!("f{}", e.mode),
                    e.min_hz,
                    format!(
                        "({:.1}, {:.1}) deg",
                        e.min_at.theta_x_deg, e.min_at.theta_y_deg
                    ),
                    e.max_hz,
                    format!(
                        "({:.1}, {:.1}) deg",
                        e.max_at.theta_x_deg, e.max_at.theta_y_deg
                    ),
                );
            }
        }
    }
    let marked = map.unreachable_count();
    let _ = writeln!(
        s,
        "unreachable (marked): {marked} of {} poses{}",
        map.points.len(),
        if marked > 0 && map.spec.exclude_unreachable {
            ", left out of the minima and maxima"
        } else if marked > 0 {
            ", included in the minima and maxima (--exclude-unreachable leaves them out)"
        } else {
            ""
        }
    );
    // Why, by kind: "limb 2 out of stroke", "limb 1 interferes with platform", ...
    let mut kinds: std::collections::BTreeMap<String, usize> = Default::default();
    for m in map.marks.iter().flatten() {
        let kind = m.split(':').next().unwrap_or(m).to_string();
        *kinds.entry(kind).or_default() += 1;
    }
    for (kind, count) in kinds {
        let _ = writeln!(s, "  {kind}: {count} poses");
    }
    let _ = writeln!(s, "solved in {seconds:.3} s on {threads} thread(s)");
    s
}

/// The compliance map's table: each quantity's least and greatest value (um/N) and where.
pub fn compliance_table(
    scenario: &Scenario,
    grid: &Grid,
    map: &ComplianceMap,
    figure: &MapFigure,
    threads: usize,
    seconds: f64,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: tool-point receptance over the work plane z = {} mm, theta <= {} deg, {} x {} \
         grid ({} poses); band 0 to {:.1} Hz; axes: the tool frame's x, y, z (the \
         platform's u, v, w)",
        scenario.name,
        grid.z_m * 1e3,
        deg(grid.theta_max_rad),
        grid.points_per_side,
        grid.points_per_side,
        map.points.len(),
        map.top_hz
    );
    let _ = writeln!(
        s,
        "{:>13}  {:>12}  {:>22}  {:>12}  {:>22}",
        "quantity", "min (um/N)", "at (theta_x, theta_y)", "max (um/N)", "at (theta_x, theta_y)"
    );
    let at = |x: &MapExtreme| format!("({:.1}, {:.1}) deg", x.at_deg[0].0, x.at_deg[0].1);
    for (j, name) in compliance::NAMES.iter().enumerate() {
        if let Some((lo, hi)) = figure.extremes(j) {
            let _ = writeln!(
                s,
                "{:>13}  {:>12.5}  {:>22}  {:>12.5}  {:>22}",
                name,
                lo.value,
                at(&lo),
                hi.value,
                at(&hi)
            );
        }
    }
    let _ = writeln!(
        s,
        "solved in {seconds:.3} s on {threads} thread(s) (a {}-vector Krylov reduction a pose, \
         grown from the tool point's loads)",
        compliance::DIMENSION
    );
    s
}
