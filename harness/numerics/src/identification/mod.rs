//! Modal identification from measured FRFs, as a PolyMAX-type tool does it: poles at a range
//! of model orders, a stabilisation diagram, the physical modes picked from it automatically,
//! and residues, mode shapes and residual terms by least squares in the frequency domain.
//!
//! - [`frf_set`]: the FRF array ([`FrfSet`], line-major) and the band ([`Band`]);
//! - [`plscf`]: the poly-reference least-squares complex frequency-domain estimator;
//! - [`stabilisation`]: the diagram and its o / f / v / d / s statuses;
//! - [`selection`]: clustering of the stable poles into modes, with their spread over orders;
//! - [`lsfd`]: residues, residual terms, shapes and the synthesised FRFs;
//! - [`refine`]: the selected poles refined by the output-error (maximum-likelihood) fit;
//! - [`shape`]: real normalisation and the complexity indicators MPC and MPD;
//! - [`window`]: poles of exponentially windowed data shifted back;
//! - [`identify`]: the whole chain, and the flag on modes that are probably two;
//! - [`error`]: what can go wrong, with the values that explain it.
//!
//! SI units throughout: Hz for frequencies, rad/s for poles, s for times; FRFs in their own
//! units (LSFD assumes receptance).

pub mod error;
pub mod frf_set;
pub mod identify;
mod linalg;
pub mod lsfd;
pub mod plscf;
pub mod refine;
pub mod selection;
pub mod shape;
pub mod stabilisation;
pub mod window;

pub use error::IdentificationError;
pub use frf_set::{Band, FrfSet};
pub use identify::{
    COINCIDENCE_NOISE_FACTOR, Identification, IdentificationParams, IdentifiedMode, Multiplicity,
    identify,
};
pub use lsfd::{LsfdParams, ModalModel, ModeShape, lsfd};
pub use plscf::{EstimatedPole, OrderPoles, PlscfEstimate, PlscfParams, plscf, required_lines};
pub use refine::PoleRefinement;
pub use selection::{SelectedMode, SelectionParams, select_modes};
pub use shape::{mpc, mpd_deg, normalise_shape};
pub use stabilisation::{
    DiagramPole, PoleStatus, StabilisationDiagram, StabilityCriteria, complex_mac,
    stabilisation_diagram,
};
pub use window::{WindowCorrectedPole, remove_exponential_window};
