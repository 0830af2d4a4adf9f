//! Shared helpers for the agreement tests (see the `[[test]]` targets in Cargo.toml).
