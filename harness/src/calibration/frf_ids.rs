//! What a measured FRF's universal file must say that dataset 58 cannot: the pose the record
//! was measured at, the window its response was multiplied by, and the frame its X, Y, Z
//! directions are in. covalid writes them on ID lines 3 to 5 ([`FrfRecord::notes`]) and
//! reads them from any of ID lines 1, 3, 4 and 5:
//!
//! - `pose <psi_deg> <theta_deg> <z_mm>`, as `uff.rs` reads a mode's pose. `covalid correlate
//!   --frf` takes a file without pose lines with one `--pose` for all its records.
//! - `window none`: the record is H on the frequency axis, s = i w; or `window exponential
//!   tau_s <T>`: the response was multiplied by exp(-t / T) before its transform, so the record
//!   is H at s = 1 / T + i w (the window moves every pole by -1 / T; see
//!   `covalid_twin::response`). A file that does not say is refused: the two differ by the
//!   whole of a light damping, and guessing either would compare different functions.
//!   The line assumes the window starts at the hit (t = 0 at the impact) and that the force
//!   spectrum is the windowed force's: either the force channel was multiplied by the same
//!   exponential, or the hit is an impulse far shorter than T (the window is 1 over it), which
//!   covalid's virtual test is. An optional `force windowed` or `force impulse` after the time
//!   constant says which; any other force word (a transient or rectangular force window, say)
//!   contradicts the line and is refused.
//! - `axes tool` (X, Y, Z are the tool frame's x, y, z: the platform's u, v, w at the pose) or
//!   `axes base` (the base frame's). Refused when absent, for the same reason.
//!
//! A line that starts with one of the three words but does not parse, or two lines of one
//! word that disagree, is refused with its text.

use crate::{calibration::uff58::FrfRecord, scenario::PoseSpec};

pub use crate::report::frf_correlate::{Axes, Window};

/// The ID line of a pose.
pub fn pose_line(p: &PoseSpec) -> String {
    format!("pose {} {} {}", p.psi_deg, p.theta_deg, p.z_mm)
}

/// The ID line of a window (`{:e}`: the shortest text that reads back to the same double).
pub fn window_line(w: Window) -> String {
    match w {
        Window::None => "window none".into(),
        Window::Exponential { tau_s } => format!("window exponential tau_s {tau_s:e}"),
    }
}

/// The ID line of the axes, with the convention spelled out.
pub fn axes_line(a: Axes) -> String {
    match a {
        Axes::Tool => "axes tool (X Y Z = the platform's u v w at the pose)".into(),
        Axes::Base => "axes base".into(),
    }
}

/// What a record's ID lines say (None: nothing).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RecordIds {
    pub pose: Option<PoseSpec>,
    pub window: Option<Window>,
    pub axes: Option<Axes>,
}

/// Read the ID lines of `r`; `Err((line, allowed))` for a line that starts with a keyword but
/// does not parse, or that contradicts another.
pub fn read(r: &FrfRecord) -> Result<RecordIds, (String, String)> {
    let mut out = RecordIds::default();
    for line in std::iter::once(&r.id).chain(&r.notes) {
        let line = line.trim();
        let word = line.split_whitespace().next().unwrap_or("");
        let bad = |allowed: &str| Err((line.to_string(), allowed.to_string()));
        match word {
            "pose" => {
                let Some(p) = super::uff::parse_pose(line) else {
                    return bad("pose <psi_deg> <theta_deg> <z_mm>: three numbers");
                };
                if out.pose.is_some_and(|q| q != p) {
                    return bad("one pose a record: another ID line gives a different one");
                }
                out.pose = Some(p);
            }
            "window" => {
                let rest: Vec<&str> = line.split_whitespace().skip(1).collect();
                let w = match rest.as_slice() {
                    ["none"] => Window::None,
                    ["exponential", "tau_s", t, force @ ..] => {
                        match force {
                            [] | ["force", "windowed" | "impulse"] => {}
                            _ => {
                                return bad(
                                    "window exponential tau_s <T>, optionally followed by \
                                     `force windowed` (the force channel multiplied by the same \
                                     exp(-t / T)) or `force impulse` (a hit far shorter than T): \
                                     only then is the record H at s = 1 / T + i w; a force \
                                     window of another kind makes it neither",
                                );
                            }
                        }
                        match t.parse::<f64>() {
                            Ok(tau_s) if tau_s.is_finite() && tau_s > 0.0 => {
                                Window::Exponential { tau_s }
                            }
                            _ => {
                                return bad(
                                    "window exponential tau_s <T>, T a time constant > 0 s",
                                );
                            }
                        }
                    }
                    _ => {
                        return bad(
                            "window none, or window exponential tau_s <T> [force windowed | \
                             force impulse] (seconds)",
                        );
                    }
                };
                if out.window.is_some_and(|v| v != w) {
                    return bad("one window a record: another ID line gives a different one");
                }
                out.window = Some(w);
            }
            "axes" => {
                let a = match line.split_whitespace().nth(1) {
                    Some("tool") => Axes::Tool,
                    Some("base") => Axes::Base,
                    _ => return bad("axes tool, or axes base"),
                };
                if out.axes.is_some_and(|b| b != a) {
                    return bad("one frame a record: another ID line gives a different one");
                }
                out.axes = Some(a);
            }
            _ => {}
        }
    }
    Ok(out)
}
