//! Reachability marks for work-plane maps: the model's [`ReachChecker`] (stroke rule and
//! parry3d interference of the real section boxes, `[reach]` in the scenario) at every point.

use covalid_model::{kinematics::inverse_position, reach::ReachChecker, workplane::GridPoint};

use crate::scenario::{Scenario, ScenarioError};

/// The marker a map calls at every point: why the pose is unreachable (empty when it is
/// reachable). Built once per map; errors name the scenario field whose workspace the stroke
/// rule cannot use.
pub fn marker(
    scenario: &Scenario,
) -> Result<impl Fn(&GridPoint) -> Vec<String> + Sync + use<>, ScenarioError> {
    let checker: ReachChecker = scenario.reach_checker()?;
    let geometry = scenario.params.geometry;
    Ok(move |p: &GridPoint| {
        let Ok(g) = inverse_position(&geometry, &p.pose) else {
            return vec!["d_i outside (0, L): no limb reaches".to_string()];
        };
        let reach = checker.check(&g);
        let mut marks: Vec<String> = reach
            .out_of_stroke()
            .map(|l| {
                format!(
                    "limb {} out of stroke: d = {:.1} mm, stroke {:.1} to {:.1} mm",
                    l.limb,
                    l.d_m * 1e3,
                    l.allowed.min_m * 1e3,
                    l.allowed.max_m * 1e3
                )
            })
            .collect();
        marks.extend(
            reach
                .interfering()
                .map(|c| format!("{} interferes with {}", c.first, c.second)),
        );
        marks
    })
}
