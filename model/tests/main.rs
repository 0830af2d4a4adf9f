//! The model's integration tests, one test binary: each file here is a module of it (the
//! files keep their names and their own doc headers), so that the suite links once instead of
//! once a file. Run one file's tests with `cargo test -p covalid-model --test model <file>::`.

mod common;

mod analytical;
mod closed_form_reference;
mod compliance;
mod convergence;
mod invariants;
mod kinematics;
mod machines;
mod matrix_derivatives;
mod reach;
mod sensitivity_fd;
mod structured;
