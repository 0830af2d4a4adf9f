//! A study for people: one shard's line and a whole study's summary (the outputs' spreads, the
//! Sobol' indices with their bootstrap intervals, the designs refused or failed). The command
//! line prints them.

use std::fmt::Write as _;

use crate::report::study::{StudyReport, StudyShardReport};

/// One shard's line: its designs, how many came out ok, refused or failed, and its speed.
pub fn shard_text(r: &StudyShardReport, threads: usize) -> String {
    if r.skipped {
        return format!(
            "study {} shard {} of {}: {} exists, kept (pass --force to compute it again)\n",
            r.study, r.shard, r.of, r.part
        );
    }
    format!(
        "study {} shard {} of {}: designs {}..{} ({}): {} ok, {} refused, {} failed in {:.2} s, \
         {:.2} designs/s ({threads} threads)\npart: {}\n",
        r.study,
        r.shard,
        r.of,
        r.rows[0],
        r.rows[1],
        r.designs,
        r.ok,
        r.refused,
        r.failed,
        r.elapsed_s,
        r.designs_per_second,
        r.part
    )
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.6}"))
}

/// A whole study (or a merge) for people: the design, the counts, each output's spread, the
/// Sobol' indices with their intervals, the designs that did not come out, the files.
pub fn summary_text(r: &StudyReport, dir: &std::path::Path, threads: Option<usize>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "study {} ({}, {}): {} designs by {}{} over {} parameter(s), seed {}",
        r.study,
        r.scenario,
        r.machine.topology,
        r.designs,
        r.sampling.method,
        r.sampling
            .base_points
            .map_or_else(String::new, |n| format!(" ({n} base points)")),
        r.parameters.len(),
        r.sampling.seed
    );
    let _ = writeln!(
        s,
        "{} ok, {} refused, {} failed; {:.2} s of evaluation{}: {:.2} designs/s{}",
        r.ok,
        r.refused,
        r.failed,
        r.evaluation_s,
        if r.shards > 1 {
            format!(" summed over {} shards", r.shards)
        } else {
            String::new()
        },
        r.designs_per_second,
        threads.map_or_else(String::new, |t| format!(" ({t} threads)"))
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<32} {:>6} {:>8} {:>16} {:>16} {:>16}",
        "output", "unit", "computed", "min", "mean", "max"
    );
    for o in &r.outputs {
        let _ = writeln!(
            s,
            "{:<32} {:>6} {:>8} {:>16} {:>16} {:>16}",
            o.name,
            o.unit,
            o.computed,
            opt(o.min),
            opt(o.mean),
            opt(o.max)
        );
    }
    if let (Some(sobol), Some(details)) = (&r.sobol, &r.sobol_details) {
        let level = 100.0 * r.sampling.confidence.unwrap_or(0.95);
        for (name, d) in details {
            let _ = writeln!(s);
            match sobol.get(name) {
                Some(per) => {
                    let _ = writeln!(
                        s,
                        "Sobol' indices of {name} ({} base points, {} dropped; {level:.0} % bootstrap intervals; dimensionless)",
                        d.groups_used, d.groups_dropped
                    );
                    let _ = writeln!(
                        s,
                        "{:<60} {:>28} {:>28}",
                        "parameter", "first-order S_i [low, high]", "total ST_i [low, high]"
                    );
                    // The study's order of parameters, not the map's alphabetical one.
                    for (field, ix) in r
                        .parameters
                        .iter()
                        .filter_map(|p| per.get(&p.field).map(|ix| (&p.field, ix)))
                    {
                        let f = |v: [Option<f64>; 3]| {
                            let g = |x: Option<f64>| {
                                x.map_or_else(|| "-".into(), |x| format!("{x:.3}"))
                            };
                            format!("{} [{}, {}]", g(v[0]), g(v[1]), g(v[2]))
                        };
                        let _ =
                            writeln!(s, "{:<60} {:>28} {:>28}", field, f(ix.first), f(ix.total));
                    }
                }
                None => {
                    let _ = writeln!(
                        s,
                        "Sobol' indices of {name}: none ({})",
                        d.undefined.as_deref().unwrap_or("undefined")
                    );
                }
            }
        }
    }
    if !r.not_ok.is_empty() {
        let _ = writeln!(s);
        for n in &r.not_ok {
            let _ = writeln!(s, "design {} {}: {}", n.index, n.status, n.reason);
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "files in {}: {}", dir.display(), r.files.join(", "));
    s
}
