//! The Rerun SDK as covalid's recordings use it, under one name (`rerun`, as Rerun's own
//! examples write it): the recording stream, its file sink and the local viewer's gRPC from
//! `re_sdk`, the archetypes and components from `re_sdk_types`, the time columns from
//! `re_chunk`. These are the crates the `rerun` facade re-exports; covalid depends on them
//! directly because the facade's `sdk` feature also links the data-platform client (OAuth, a
//! TLS stack with a C build) that writing files and streaming to a local viewer never calls.

pub use re_chunk::TimeColumn;
pub use re_sdk::*;
pub use re_sdk_types::archetypes::*;
pub use re_sdk_types::components::Radius;
pub use re_sdk_types::datatypes::Quaternion;
pub use re_sdk_types::{archetypes, components, datatypes};
