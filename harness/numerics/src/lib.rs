//! # covalid-numerics
//!
//! Generic numerics that the harness and the independent twin may share: they know nothing of
//! any machine, so a slip in them cannot move both models' physics together (the agreement
//! gate still sees it: the twin's convergence study and the verdict would pair wrongly).
//!
//! - [`signal`]: windowed spectra by FFT, peaks, ESPRIT free-decay poles;
//! - [`correlation`]: MAC in a weighted inner product, principal angles, Kuhn-Munkres pairing;
//! - [`frf`]: FRFs compared on common lines (FRAC, CSAC, CSF) and their peaks with half-power
//!   damping;
//! - [`doe`]: design studies: Sobol', Latin hypercube and grid designs, parameter laws,
//!   Saltelli's design and Sobol' sensitivity indices with bootstrap intervals;
//! - [`identification`]: modal identification from FRFs (pLSCF/PolyMAX poles, stabilisation
//!   diagram, automatic mode selection, LSFD residues and shapes).

pub mod correlation;
pub mod doe;
pub mod frf;
pub mod identification;
pub mod signal;
