//! The verdict and the gate: one pose's FE model against the twin ([`pose`], [`compare`]),
//! and the verification table over every scenario and pose ([`table`]), with its analytical
//! references ([`analytical`]) and non-regression values ([`golden`]); the response at the
//! tool point against the twin's ([`response`]), and `covalid frf`'s report of the tool
//! point's FRF by every source ([`tool_frf`]).

pub mod analytical;
pub mod compare;
pub mod golden;
pub mod pose;
pub mod response;
pub mod table;
pub mod tool_frf;
