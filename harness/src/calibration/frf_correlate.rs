//! Measured tool-point FRFs against the FE model (`covalid correlate --frf`): the records of a
//! universal file (dataset 58) grouped by pose, the FE direct solution evaluated at each
//! record's lines, window and directions, and per pose FRAC per FRF, CSAC and CSF per line and
//! the gaps of the peaks.
//!
//! **Grouping** ([`group`]): [`frf_group`]'s, shared with `identify`, under its one-point
//! policy. A record's pose, window and axes come from its ID lines
//! ([`crate::calibration::frf_ids`]); a file without pose lines takes one pose for all its
//! records from the caller (`--pose`), and a file whose pose lines disagree with it is refused,
//! as is one where some records give a pose and others do not. A record must be a
//! driving-point or transfer FRF at one point (response node = reference node: the tool point;
//! the FE model has no other point to give), in X, Y, Z translations (a negative direction
//! flips the sign, so that every value is along +x, +y, +z). At one pose every record must have
//! the same node, the same axes, window, form and lines (CSAC and CSF compare them at a line as
//! one vector), and no response-reference pair may come twice (+X/+Y and -X/+Y are the same
//! FRF: which one is measured would be a guess).
//!
//! **The FE side.** At each pose the assembly's direct solution [`covalid_model::frf::direct_at`]
//! at s = 1 / tau + i w (the record's window; s = i w for `window none`), at the tool point
//! (`machine.platform.tool_point_m`), along the tool frame (the platform's u, v, w) or the base
//! frame as the records say, in the records' form (receptance H, mobility s H, accelerance
//! s^2 H: exact for a windowed record too, the transform of a derivative from rest).
//!
//! **What is compared.** FRAC of each FRF against its FE partner over the lines (shape over
//! frequency, blind to scale); CSAC (shape over the FRFs at a line) and CSF (shape and
//! amplitude) at every line over all the pose's FRFs as one vector; and for each FE peak of an
//! FRF (local maxima of |H| standing [`PEAK_PROMINENCE`] above their surroundings and at least
//! [`PEAK_SHARE`] of the FRF's largest), the highest measured peak within [`PEAK_WINDOW`] of its
//! frequency: the frequency gap and the compliance (|H| at the peak) gap, both relative to the
//! FE. An FRF is judged when its FE or its measured peak reaches `judged_share` of the pose's
//! largest (a coupling either side shows), and the report says which; [`judge`] lists what is
//! outside the limits of [`FrfTolerances`] (their reasons on its `Default`): per FRF its FRAC,
//! sign and level against the FE's, CSAC and CSF per pose, and each judged peak's frequency
//! and compliance.

use covalid_model::{ModelError, Params, assemble, frf};
use covalid_numerics::frf::{csac, csf, frac, peaks};
use nalgebra::{Complex, Matrix3};

use crate::{
    calibration::{
        frf_group::{self, NodePolicy},
        frf_ids::{Axes, Window},
        measured::DataError,
        uff58::{FrfForm, FrfRecord},
    },
    scenario::PoseSpec,
    twin::response::s_of,
};

pub use crate::report::frf_correlate::{
    FrfFinding, FrfPair, FrfTolerances, PeakGap, PoseFrfCorrelation, Summary,
};

type C64 = Complex<f64>;

/// A peak must stand above its surroundings by this ratio of its height (a resonance, not the
/// ripple of a neighbour's skirt): 1.05, as `covalid frf` finds them.
pub const PEAK_PROMINENCE: f64 = 1.05;

/// An FE peak is compared when it is at least this share of its FRF's largest |H|: 0.05. Below
/// it a peak is a neighbour's shoulder, and its measured partner drowns in a noise of a few
/// percent of the peak (the default 1 % noise is a fifth of it there).
pub const PEAK_SHARE: f64 = 0.05;

/// The measured partner of an FE peak lies within this relative distance of its frequency:
/// 0.1. A model 20 % off in a stiffness is about 10 % off in frequency; a wider window would
/// reach the neighbouring resonance (at the A3's home pose the transfer FRFs peak at 85 and
/// 95 Hz, 11 % apart).
pub const PEAK_WINDOW: f64 = 0.1;

impl Default for FrfTolerances {
    /// The limits a right model passes and a planted error fails, measured on the A3's rapier
    /// hammer test (two suite poses, (0, 0, 775) and (0, 40, 775), 1 % noise of each hit's
    /// strongest record, seed 1; `harness/tests/frf_measured.rs`):
    ///
    /// - `min_frac` 0.99: the unchanged model reaches 0.99869 to 0.99931, and 1 - FRAC grows
    ///   as the noise's square, so 0.99 leaves room for a noise of about 2.5 % of the peak.
    ///   FRAC alone cannot see scale or sign, nor (under the window) a few percent of stiffness:
    ///   the base joints 10 % softer leave every FRAC above 0.9935.
    /// - `max_amplitude_gap_pct` 3: each judged FRF's level (root-sum-square over the lines)
    ///   against the FE's. The unchanged model's are within 0.92 % (the twin's lumping at 10
    ///   segments a limb and the noise); a hammer test's force and response calibrations are
    ///   usually within 1 to 2 %. The base joints 10 % softer bring H zz at home to 0.9375
    ///   (its mode lies above the band, so its level is the quasi-static compliance): 6.25 %,
    ///   the planted error the defaults must catch, caught here alone.
    /// - `min_csac` 0.9: the shape at a line, sign included, median over the lines. The
    ///   unchanged model's medians are 0.960 and 0.975 (not nearer 1: at lines where every
    ///   record is small the vanishing transfer records' noise, 1 % of the strongest, weighs);
    ///   a reversed record is judged by its own `sign` (below).
    /// - `min_csf` 0.9: CSAC with amplitude. The unchanged model's medians are 0.978 and 0.986;
    ///   every value 1000 times too large (millimetres under a metre label) gives about 2e-3.
    /// - `max_frequency_gap_pct` 5: the exponential window (1 / tau = 58 /s of added decay)
    ///   merges the lateral pair into one broad hump whose top wanders with either member: the
    ///   unchanged model's peaks are 0.7 to 2.4 % from the FE's. So the peak frequency is no
    ///   sharp judge of a windowed test (FRAC and the level are); 5 % catches a resonance that
    ///   is gone or a wrong mode, and `correlate` of identified modes judges frequencies.
    /// - `max_compliance_gap_pct` 5: the unchanged model's peak |H| are within 0.72 % (noise
    ///   of 1 % of the peak and the lumping); a units or calibration slip of a few percent in
    ///   the force or response channel is what this is for.
    /// - `judged_share` 0.05: a coupling that reaches 5 % of the pose's strongest peak in the
    ///   FE or in the test is judged; below it, a measured record is mostly noise (1 % noise of
    ///   the strongest record peaks at about 2.5 % of it over 400 lines, the Rayleigh maximum
    ///   sigma sqrt(2 ln 400)) and an FE one a coupling no hammer test resolves. At the A3's
    ///   home pose the symmetric transfer FRFs vanish (FE shares below 1e-7); the weakest
    ///   coupling judged, zz at home, stands at 0.085.
    fn default() -> Self {
        FrfTolerances {
            min_frac: 0.99,
            min_csac: 0.9,
            min_csf: 0.9,
            max_frequency_gap_pct: 5.0,
            max_compliance_gap_pct: 5.0,
            max_amplitude_gap_pct: 3.0,
            judged_share: 0.05,
        }
    }
}

impl FrfTolerances {
    /// The first limit outside its range, as (flag, value, what is allowed).
    pub fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        let unit = |v: f64| v.is_finite() && (0.0..=1.0).contains(&v);
        let positive = |v: f64| v.is_finite() && v > 0.0;
        [
            (
                "--min-frac",
                self.min_frac,
                unit(self.min_frac),
                "a FRAC from 0 to 1",
            ),
            (
                "--min-csac",
                self.min_csac,
                unit(self.min_csac),
                "a CSAC from 0 to 1",
            ),
            (
                "--min-csf",
                self.min_csf,
                unit(self.min_csf),
                "a CSF from 0 to 1",
            ),
            (
                "--max-frequency-gap-pct",
                self.max_frequency_gap_pct,
                positive(self.max_frequency_gap_pct),
                "a percentage > 0",
            ),
            (
                "--max-compliance-gap-pct",
                self.max_compliance_gap_pct,
                positive(self.max_compliance_gap_pct),
                "a percentage > 0",
            ),
            (
                "--max-amplitude-gap-pct",
                self.max_amplitude_gap_pct,
                positive(self.max_amplitude_gap_pct),
                "a percentage > 0",
            ),
            (
                "--judged-share",
                self.judged_share,
                self.judged_share.is_finite()
                    && self.judged_share > 0.0
                    && self.judged_share <= 1.0,
                "a share of the largest peak, above 0 and at most 1",
            ),
        ]
        .into_iter()
        .find(|x| !x.2)
        .map(|(f, v, _, a)| (f, v, a))
    }
}

/// One measured FRF, along +x, +y or +z.
#[derive(Debug, Clone)]
pub struct MeasuredFrf {
    /// Its record's 1-based index among the file's datasets 58.
    pub record: usize,
    /// Output and input axes, 0 to 2 (x, y, z of `axes`).
    pub output: usize,
    pub input: usize,
    /// Its values along +output / +input, in the record's form, SI.
    pub values: Vec<C64>,
}

/// The measured FRFs of one pose.
#[derive(Debug, Clone)]
pub struct MeasuredFrfPose {
    pub pose: PoseSpec,
    /// The tool point's node label.
    pub node: i32,
    pub axes: Axes,
    pub window: Window,
    pub form: FrfForm,
    pub lines_hz: Vec<f64>,
    pub frfs: Vec<MeasuredFrf>,
}

/// Group the records of `file` by pose (see the module's doc), as
/// [`frf_group::group`] does under [`NodePolicy::OnePoint`]; `pose` is the caller's pose for a
/// file without pose lines. Poses in the order of their first record.
pub fn group(
    records: &[FrfRecord],
    file: &str,
    pose: Option<PoseSpec>,
) -> Result<Vec<MeasuredFrfPose>, DataError> {
    Ok(
        frf_group::group(&[(file, records)], pose, NodePolicy::OnePoint)?
            .into_iter()
            .map(|p| MeasuredFrfPose {
                pose: p.pose,
                node: p.first().output.node,
                axes: p.axes,
                window: p.window,
                form: p.first().form,
                lines_hz: p.lines_hz,
                frfs: p
                    .frfs
                    .into_iter()
                    .map(|f| MeasuredFrf {
                        record: f.at.index,
                        output: f.output.axis,
                        input: f.input.axis,
                        values: f.values,
                    })
                    .collect(),
            })
            .collect(),
    )
}

const AXIS: [&str; 3] = ["x", "y", "z"];

fn form_name(f: FrfForm) -> &'static str {
    match f {
        FrfForm::Receptance => "receptance",
        FrfForm::Mobility => "mobility",
        FrfForm::Accelerance => "accelerance",
    }
}

/// The receptance `h` at `s` in `form`.
fn in_form(form: FrfForm, h: C64, s: C64) -> C64 {
    match form {
        FrfForm::Receptance => h,
        FrfForm::Mobility => h * s,
        FrfForm::Accelerance => h * s * s,
    }
}

/// The FE model of `params` against the measured poses; an FE failure is returned with its pose.
/// `judged_share`: see [`FrfTolerances::judged_share`].
pub fn correlate_frf(
    params: &Params,
    measured: &[MeasuredFrfPose],
    judged_share: f64,
) -> Result<Vec<PoseFrfCorrelation>, (PoseSpec, ModelError)> {
    measured
        .iter()
        .map(|m| correlate_pose(params, m, judged_share).map_err(|e| (m.pose, e)))
        .collect()
}

fn correlate_pose(
    params: &Params,
    m: &MeasuredFrfPose,
    judged_share: f64,
) -> Result<PoseFrfCorrelation, ModelError> {
    let assembly = assemble(params, &m.pose.to_pose())?;
    let lever = frf::tool_lever_base_m(&assembly, &params.machine.platform.tool_point_m);
    let axes = match m.axes {
        Axes::Tool => assembly.geometry.rotation,
        Axes::Base => Matrix3::identity(),
    };
    let s: Vec<C64> = m
        .lines_hz
        .iter()
        .map(|&f| s_of(f, m.window.tau_s()))
        .collect();
    let h = frf::direct_at(&assembly, &lever, &axes, &s);
    let fe: Vec<Vec<C64>> = m
        .frfs
        .iter()
        .map(|x| {
            h.iter()
                .zip(&s)
                .map(|(h, &s)| in_form(m.form, h[(x.output, x.input)], s))
                .collect()
        })
        .collect();
    let peak_of = |v: &[C64]| v.iter().map(|x| x.norm()).fold(0.0, f64::max);
    let largest =
        |v: &mut dyn Iterator<Item = &Vec<C64>>| v.map(|x| peak_of(x)).fold(0.0, f64::max);
    let largest_measured = largest(&mut m.frfs.iter().map(|x| &x.values));
    let largest_fe = largest(&mut fe.iter());
    let share = |v: &[C64], of: f64| if of > 0.0 { peak_of(v) / of } else { 0.0 };
    let frfs: Vec<FrfPair> = m
        .frfs
        .iter()
        .zip(&fe)
        .map(|(x, fe)| {
            let peak_share = share(&x.values, largest_measured);
            let fe_peak_share = share(fe, largest_fe);
            let judged_by = match (fe_peak_share >= judged_share, peak_share >= judged_share) {
                (true, true) => "both",
                (true, false) => "fe",
                (false, true) => "measured",
                (false, false) => "neither",
            };
            let judged = judged_by != "neither";
            let (sign_correlation, amplitude_ratio) = sign_and_scale(fe, &x.values);
            FrfPair {
                record: x.record,
                output: AXIS[x.output],
                input: AXIS[x.input],
                frac: frac(&x.values, fe),
                sign_correlation,
                amplitude_ratio,
                peak_share,
                fe_peak_share,
                judged,
                judged_by,
                // An FRF neither side shows: its peaks are rounding's and noise's.
                peaks: if judged {
                    peak_gaps(&m.lines_hz, &x.values, fe)
                } else {
                    Vec::new()
                },
            }
        })
        .collect();
    let at_line = |series: &dyn Fn(usize) -> Vec<C64>| -> Vec<Vec<C64>> {
        (0..m.lines_hz.len()).map(series).collect()
    };
    let measured_lines = at_line(&|l| m.frfs.iter().map(|x| x.values[l]).collect());
    let fe_lines = at_line(&|l| fe.iter().map(|v| v[l]).collect());
    let csac = csac(&measured_lines, &fe_lines);
    let csf = csf(&measured_lines, &fe_lines);
    let judged: Vec<f64> = frfs.iter().filter(|f| f.judged).map(|f| f.frac).collect();
    Ok(PoseFrfCorrelation {
        pose: m.pose,
        node: m.node,
        axes: m.axes,
        window: m.window,
        form: form_name(m.form),
        frequencies_hz: m.lines_hz.clone(),
        frac_summary: Summary::of(&judged),
        csac_summary: Summary::of(&csac),
        csf_summary: Summary::of(&csf),
        frfs,
        csac,
        csf,
    })
}

/// Each FE peak of `fe` and the highest measured peak within [`PEAK_WINDOW`] of it.
fn peak_gaps(lines_hz: &[f64], measured: &[C64], fe: &[C64]) -> Vec<PeakGap> {
    let magnitude = |v: &[C64]| v.iter().map(|x| x.norm()).collect::<Vec<f64>>();
    let fe_peaks = peaks(lines_hz, &magnitude(fe), PEAK_PROMINENCE);
    let measured_peaks = peaks(lines_hz, &magnitude(measured), PEAK_PROMINENCE);
    let top = fe_peaks.iter().map(|p| p.magnitude).fold(0.0, f64::max);
    fe_peaks
        .iter()
        .filter(|p| p.magnitude >= PEAK_SHARE * top)
        .map(|p| {
            let partner = measured_peaks
                .iter()
                .filter(|q| (q.frequency_hz / p.frequency_hz - 1.0).abs() <= PEAK_WINDOW)
                .max_by(|a, b| a.magnitude.total_cmp(&b.magnitude));
            PeakGap {
                fe_hz: p.frequency_hz,
                fe_compliance: p.magnitude,
                measured_hz: partner.map(|q| q.frequency_hz),
                measured_compliance: partner.map(|q| q.magnitude),
                frequency_gap_pct: partner.map(|q| 100.0 * (q.frequency_hz / p.frequency_hz - 1.0)),
                compliance_gap_pct: partner.map(|q| 100.0 * (q.magnitude / p.magnitude - 1.0)),
            }
        })
        .collect()
}

/// Re(conj(fe) . measured) / (|fe| |measured|) and |measured| / |fe| over the lines (NaN where
/// either is all zero).
fn sign_and_scale(fe: &[C64], measured: &[C64]) -> (f64, f64) {
    let dot: C64 = fe.iter().zip(measured).map(|(a, b)| a.conj() * b).sum();
    let norm = |v: &[C64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    let (a, b) = (norm(fe), norm(measured));
    if a > 0.0 && b > 0.0 {
        (dot.re / (a * b), b / a)
    } else {
        (f64::NAN, f64::NAN)
    }
}

/// Every judged quantity of `poses` outside `tol`, pose by pose, in the order FRAC, peaks, then
/// the pose's CSAC and CSF. A NaN (a non-finite record) is outside any limit.
pub fn judge(poses: &[PoseFrfCorrelation], tol: &FrfTolerances) -> Vec<FrfFinding> {
    // A NaN is outside every limit.
    let below = |v: f64, min: f64| v.is_nan() || v < min;
    let beyond = |v: f64, max: f64| v.is_nan() || v > max;
    let mut out = Vec::new();
    for (k, p) in poses.iter().enumerate() {
        let pose = k + 1;
        for f in p.frfs.iter().filter(|f| f.judged) {
            let name = format!("FRF {} (H {}{})", f.record, f.output, f.input);
            let mut finding = |quantity, value: f64, limit, message: String| {
                out.push(FrfFinding {
                    pose,
                    record: Some(f.record),
                    quantity,
                    value,
                    limit,
                    message,
                })
            };
            if below(f.frac, tol.min_frac) {
                let hint = if f.judged_by == "fe" {
                    ": the FE predicts a coupling the test barely shows"
                } else if f.judged_by == "measured" {
                    ": the test shows a coupling the FE lacks (or its noise floor is high)"
                } else {
                    ""
                };
                finding(
                    "frac",
                    f.frac,
                    tol.min_frac,
                    format!("{name}: FRAC {:.5} < {}{hint}", f.frac, tol.min_frac),
                );
            }
            // A judged FRF of the right sign correlates with its partner near +1 (FRAC, its
            // square's modulus, is at least 0.99 here); below 0 it has the opposite sign over
            // the band: a reversed direction, or a wrong model by far. No tolerance to choose.
            if below(f.sign_correlation, 0.0) {
                finding(
                    "sign",
                    f.sign_correlation,
                    0.0,
                    format!(
                        "{name}: of opposite sign to the FE (sign correlation {:.3}): a \
                         reversed response or reference direction?",
                        f.sign_correlation
                    ),
                );
            }
            let level = 100.0 * (f.amplitude_ratio - 1.0);
            if beyond(level.abs(), tol.max_amplitude_gap_pct) {
                let hint = if f.amplitude_ratio > 100.0 || f.amplitude_ratio < 0.01 {
                    ": a unit?"
                } else {
                    ""
                };
                finding(
                    "amplitude",
                    level,
                    tol.max_amplitude_gap_pct,
                    format!(
                        "{name}: its level is {:.4} times the FE's ({level:+.2} %), beyond {} %{hint}",
                        f.amplitude_ratio, tol.max_amplitude_gap_pct
                    ),
                );
            }
            for g in &f.peaks {
                match (g.frequency_gap_pct, g.compliance_gap_pct) {
                    (Some(df), Some(dh)) => {
                        if beyond(df.abs(), tol.max_frequency_gap_pct) {
                            finding(
                                "frequency_gap",
                                df,
                                tol.max_frequency_gap_pct,
                                format!(
                                    "{name}: the peak at {:.3} Hz (FE) is measured {df:+.3} % \
                                     away, beyond {} %",
                                    g.fe_hz, tol.max_frequency_gap_pct
                                ),
                            );
                        }
                        if beyond(dh.abs(), tol.max_compliance_gap_pct) {
                            let hint = if f.amplitude_ratio > 100.0 || f.amplitude_ratio < 0.01 {
                                format!(
                                    " (the whole record is {:.3e} times the FE's: a unit?)",
                                    f.amplitude_ratio
                                )
                            } else {
                                String::new()
                            };
                            finding(
                                "compliance_gap",
                                dh,
                                tol.max_compliance_gap_pct,
                                format!(
                                    "{name}: |H| at the {:.3} Hz peak is {dh:+.2} % off the \
                                     FE's, beyond {} %{hint}",
                                    g.fe_hz, tol.max_compliance_gap_pct
                                ),
                            );
                        }
                    }
                    _ => finding(
                        "no_measured_peak",
                        f64::NAN,
                        PEAK_WINDOW * 100.0,
                        format!(
                            "{name}: no measured peak within {} % of the FE's at {:.3} Hz",
                            PEAK_WINDOW * 100.0,
                            g.fe_hz
                        ),
                    ),
                }
            }
        }
        let reversed: Vec<String> = p
            .frfs
            .iter()
            .filter(|f| f.judged && f.sign_correlation < 0.0)
            .map(|f| format!("FRF {} (H {}{})", f.record, f.output, f.input))
            .collect();
        let hint = if reversed.is_empty() {
            String::new()
        } else {
            format!(
                "; of opposite sign to the FE: {} (a reversed direction?)",
                reversed.join(", ")
            )
        };
        let mut pose_finding = |quantity, value: f64, limit: f64, what: &str| {
            if below(value, limit) {
                out.push(FrfFinding {
                    pose,
                    record: None,
                    quantity,
                    value,
                    limit,
                    message: format!("{what} median over the lines {value:.5} < {limit}{hint}"),
                });
            }
        };
        pose_finding("csac", p.csac_summary.median, tol.min_csac, "CSAC");
        pose_finding("csf", p.csf_summary.median, tol.min_csf, "CSF");
    }
    out
}
