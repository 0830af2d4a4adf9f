//! Calibration from a hammer test: measured modes read ([`measured`], [`uff`]), measured FRFs
//! read and written ([`uff58`], with covalid's ID lines [`frf_ids`]), grouped by pose
//! ([`frf_group`], for `correlate --frf` and `identify`) and correlated with the FE model's
//! ([`frf_correlate`]), FE modes seen
//! at the sensors ([`sensors`]), correlation ([`correlate`], its report and tables by
//! [`correlate_report`]), Bayesian model updating
//! ([`updating`], its misfit test by [`chi_square`], its report and updated scenario by
//! [`update_report`]), and the twin as a virtual test rig
//! ([`virtual_test`] for modes, [`virtual_frf`] for the tool point's FRFs).

pub mod chi_square;
pub mod correlate;
pub mod correlate_report;
pub mod frf_correlate;
pub mod frf_group;
pub mod frf_ids;
pub mod measured;
pub mod sensors;
pub mod uff;
pub mod uff58;
pub mod update_report;
pub mod updating;
pub mod virtual_frf;
pub mod virtual_test;
