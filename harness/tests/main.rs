//! The harness's integration tests, one test binary: each file here is a module of it (the
//! files keep their names and their own doc headers), so that the suite links once instead of
//! once a file, most of CI's test build (issue 25, item 9). Run one file's tests with
//! `cargo test -p covalid --test harness <file>::`.

mod common;

mod check;
mod cli;
mod compliance_map;
mod figures;
mod frf;
mod frf_measured;
mod identify;
mod lobes;
mod lobes_cli;
mod lobes_sdm;
mod map;
mod measured;
mod recording;
mod scenario_fuzz;
mod scenarios;
mod schemas;
mod sensitivity;
mod study;
mod tidy;
mod uff58_pyuff;
mod uff_pyuff;
mod updating;
mod updating_honesty;
