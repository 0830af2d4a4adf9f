//! The whole identification of one set of FRFs: pLSCF poles over the orders, the
//! stabilisation diagram, the automatic selection, LSFD on the selected poles, and the modes
//! with their uncertainty, shapes, complexity and whether each is probably two coincident
//! modes.
//!
//! # Coincident modes
//!
//! Two modes closer than the estimator resolves (0.005 % apart, say) make one cluster and are
//! selected as one pole. LSFD then fits both residues with that pole: the residue matrix
//! (outputs x inputs) is psi_a l_a^T + psi_b l_b^T, rank two, where one mode's is rank one.
//! With two references or more the ratio sigma_2 / sigma_1 of that matrix is the indicator
//! ([`Multiplicity::ProbablyCoincident`] above [`SelectionParams::coincidence_ratio`], when
//! sigma_2 is also more than [`COINCIDENCE_NOISE_FACTOR`] times the residue's noise, so that a
//! weak mode's noisy residue is not taken for two modes); with
//! one reference the residue is a column, rank one whatever it holds, and the diagram cannot
//! tell ([`Multiplicity::Undetermined`]). Nothing is merged silently: every mode carries one of
//! the three.

use nalgebra::{Complex, DMatrix};

use super::IdentificationError;
use super::frf_set::{Band, FrfSet};
use super::lsfd::{LsfdParams, ModalModel, ModeShape, lsfd};
use super::plscf::{PlscfParams, plscf};
use super::selection::{SelectedMode, SelectionParams, select_modes};
use super::stabilisation::{StabilisationDiagram, StabilityCriteria, stabilisation_diagram};
use super::window::remove_exponential_window;

/// A second singular value must exceed this many times the residue's noise norm
/// ([`ModeShape::residue_noise`]) to count: the second singular value of a rank-one matrix
/// plus noise N is at most |N|_2 <= |N|_F, and three times the expected |N|_F is not reached
/// by chance.
pub const COINCIDENCE_NOISE_FACTOR: f64 = 3.0;

/// Everything [`identify`] takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentificationParams {
    /// The band. Default: every line.
    pub band: Band,
    /// The estimator's orders and mapping.
    pub plscf: PlscfParams,
    /// The stabilisation limits.
    pub criteria: StabilityCriteria,
    /// The selection's limits.
    pub selection: SelectionParams,
    /// The residual terms of LSFD.
    pub lsfd: LsfdParams,
    /// The time constant tau of an exponential window exp(-t / tau) the data were taken with,
    /// s, or None for unwindowed data. Default None. When given, every mode's pole is shifted
    /// back by [`remove_exponential_window`] after LSFD: the diagram, the selection and the
    /// LSFD model ([`Identification::model`]) stay those of the windowed data, whose residues
    /// are the true ones (see [`super::window`]).
    pub exponential_window_tau_s: Option<f64>,
}

impl Default for IdentificationParams {
    fn default() -> Self {
        Self {
            band: Band::all(),
            plscf: PlscfParams::default(),
            criteria: StabilityCriteria::default(),
            selection: SelectionParams::default(),
            lsfd: LsfdParams::default(),
            exponential_window_tau_s: None,
        }
    }
}

/// Whether a selected mode is one mode or probably two the references cannot separate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Multiplicity {
    /// The residue matrix is rank one: sigma_2 / sigma_1 at or below the limit.
    Single {
        /// sigma_2 / sigma_1 of the residue matrix.
        singular_value_ratio: f64,
    },
    /// The residue matrix is not rank one: probably two (or more) coincident modes, reported
    /// as one pole with their summed residue.
    ProbablyCoincident {
        /// sigma_2 / sigma_1 of the residue matrix.
        singular_value_ratio: f64,
    },
    /// One reference: the residue is a column, and a pair of coincident modes would look like
    /// one mode. The diagram cannot tell.
    Undetermined,
}

/// An identified mode.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifiedMode {
    /// The pole, rad/s: the selection's representative, refined by the output-error fit when
    /// that was asked for and accepted ([`LsfdParams::refine_poles`]), and with an exponential
    /// window's shift removed when [`IdentificationParams::exponential_window_tau_s`] is given.
    pub s: Complex<f64>,
    /// Undamped natural frequency |s| / (2 pi), Hz.
    pub freq_hz: f64,
    /// Damping ratio -Re(s) / |s|.
    pub damping_ratio: f64,
    /// The spread of the frequency over the cluster's orders (sample standard deviation), Hz.
    pub std_hz: f64,
    /// The spread of the damping ratio over the cluster's orders.
    pub std_damping: f64,
    /// The refined pole's linearised standard deviation of frequency, Hz (None without an
    /// accepted refinement).
    pub fit_std_hz: Option<f64>,
    /// The refined pole's linearised standard deviation of damping ratio.
    pub fit_std_damping: Option<f64>,
    /// The selection's cluster.
    pub selection: SelectedMode,
    /// The LSFD shape.
    pub shape: ModeShape,
    /// One mode or probably two.
    pub multiplicity: Multiplicity,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The stabilisation diagram.
    pub diagram: StabilisationDiagram,
    /// The modes, ascending in frequency.
    pub modes: Vec<IdentifiedMode>,
    /// The LSFD model of the selected poles.
    pub model: ModalModel,
    /// FRAC of each FRF against the model over the band (outputs x inputs).
    pub frac: DMatrix<f64>,
    /// The z-domain sampling interval the estimator used, s.
    pub dt_s: f64,
}

/// Identifies the modes of `frf` (module notes).
pub fn identify(
    frf: &FrfSet,
    params: &IdentificationParams,
) -> Result<Identification, IdentificationError> {
    if let Some(tau_s) = params.exponential_window_tau_s {
        // Checked before the work, so that a bad tau is not reported after a second of it.
        remove_exponential_window(Complex::new(-1.0, 1.0), tau_s)?;
    }
    let estimate = plscf(frf, params.band, &params.plscf)?;
    let diagram = stabilisation_diagram(&estimate, &params.criteria)?;
    let selected = select_modes(&diagram, &params.criteria, &params.selection)?;
    let poles: Vec<Complex<f64>> = selected.iter().map(|m| m.pole.s).collect();
    let model = lsfd(frf, params.band, &poles, &params.lsfd)?;
    let frac = model.frac(frf, params.band)?;
    let refined = model.refinement.as_ref().filter(|r| r.accepted);
    let true_poles = model
        .poles
        .iter()
        .map(|&s| match params.exponential_window_tau_s {
            Some(tau_s) => remove_exponential_window(s, tau_s).map(|w| w.s),
            None => Ok(s),
        })
        .collect::<Result<Vec<_>, _>>()?;
    let modes = selected
        .into_iter()
        .zip(&model.shapes)
        .zip(&true_poles)
        .enumerate()
        .map(|(r, ((sel, shape), &s))| IdentifiedMode {
            s,
            freq_hz: s.norm() / (2.0 * std::f64::consts::PI),
            damping_ratio: -s.re / s.norm(),
            std_hz: sel.std_hz,
            std_damping: sel.std_damping,
            fit_std_hz: refined.map(|x| x.std_hz[r]),
            fit_std_damping: refined.map(|x| x.std_damping[r]),
            multiplicity: match shape.singular_value_ratio {
                None => Multiplicity::Undetermined,
                Some(r)
                    if r > params.selection.coincidence_ratio
                        && shape.singular_values.1
                            > COINCIDENCE_NOISE_FACTOR * shape.residue_noise =>
                {
                    Multiplicity::ProbablyCoincident {
                        singular_value_ratio: r,
                    }
                }
                Some(r) => Multiplicity::Single {
                    singular_value_ratio: r,
                },
            },
            selection: sel,
            shape: shape.clone(),
        })
        .collect();
    Ok(Identification {
        diagram,
        modes,
        model,
        frac,
        dt_s: estimate.dt_s,
    })
}
