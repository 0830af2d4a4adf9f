//! The verification table as JUnit XML, for CI servers: one test suite per scenario file, one
//! test case per row (a known deviation is a skipped case with its reason), an error case for a
//! scenario that could not run.

use std::{path::Path, time::Duration};

use anyhow::Context;
use quick_junit::{NonSuccessKind, Property, Report, TestCase, TestCaseStatus, TestSuite};

use super::text::{difference, pose_label, tolerance, values, worst};
use crate::{
    failure::Failure,
    report::check::{CheckReport, Status},
};

/// The report as a JUnit document.
pub fn junit(report: &CheckReport) -> Report {
    let mut junit = Report::new("covalid check");
    for o in &report.scenarios {
        let name = o.scenario.clone().unwrap_or_else(|| o.file.clone());
        let mut suite = TestSuite::new(name.clone());
        suite.add_property(Property::new("file", o.file.clone()));
        suite.set_time(Duration::from_secs_f64(o.seconds));
        if let Some(e) = &o.error {
            let mut status = TestCaseStatus::non_success(NonSuccessKind::Error);
            status.set_message(e.clone());
            let mut case = TestCase::new("scenario runs", status);
            case.set_classname(format!("covalid.{name}"));
            suite.add_test_case(case);
        }
        for row in &o.rows {
            let k = worst(row);
            let detail = format!(
                "reference ({}): {}; computed: {}; difference: {}; tolerance: {} ({}); source: {}",
                row.reference_type.label(),
                values(&row.reference, k, 9),
                values(&row.computed, k, 9),
                difference(row),
                tolerance(row),
                row.tolerance_reason,
                row.source
            );
            let mut status = match row.status {
                Status::Pass => TestCaseStatus::success(),
                Status::Fail => {
                    let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
                    s.set_message(row.note.clone().unwrap_or_else(|| "failed".into()));
                    s.set_type(row.reference_type.label());
                    s
                }
                Status::KnownDeviation => {
                    let mut s = TestCaseStatus::skipped();
                    s.set_message(format!(
                        "known deviation: {}",
                        row.note.clone().unwrap_or_default()
                    ));
                    s
                }
            };
            if row.status != Status::Pass {
                status.set_description(detail.clone());
            }
            let mut case = TestCase::new(
                format!(
                    "{}: {} [{}]",
                    pose_label(&row.pose),
                    row.quantity,
                    row.reference_type.label()
                ),
                status,
            );
            case.set_classname(format!("covalid.{name}"));
            case.add_property(Property::new("reference_type", row.reference_type.label()));
            case.add_property(Property::new("detail", detail));
            suite.add_test_case(case);
        }
        junit.add_test_suite(suite);
    }
    junit
}

/// Write the report's JUnit document to `path` (an existing file only with `force`).
pub fn write_junit(path: &Path, report: &CheckReport, force: bool) -> Result<(), Failure> {
    let file = crate::maps::workplane::create_output(path, force).map_err(Failure::input)?;
    junit(report)
        .serialize(std::io::BufWriter::new(file))
        .with_context(|| format!("writing {}", path.display()))
        .map_err(Failure::internal)
}
