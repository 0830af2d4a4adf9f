//! The verdict and the gate: one pose's FE model against the twin ([`pose`], [`compare`],
//! with the impulse test also identified by pLSCF, [`identified`]),
//! and the verification table over every scenario and pose ([`table`]), with its analytical
//! references ([`analytical`]) and non-regression values ([`golden`]); the response at the
//! tool point against the twin's ([`response`]), and `covalid frf`'s report of the tool
//! point's FRF by every source ([`tool_frf`]). The rows as `run` and `check` gather them
//! ([`suite`]), their tables for people ([`text`]) and for CI servers ([`junit`]).

pub mod analytical;
pub mod compare;
pub mod golden;
pub mod identified;
pub mod junit;
pub mod pose;
pub mod response;
pub mod suite;
pub mod table;
pub mod text;
pub mod tool_frf;
