//! Why a command failed, which decides its exit code: the library's capabilities return it
//! where a user's input and the program's own failure must be told apart, and the command line
//! maps it to exit code 2 or 3.

use covalid_model::ModelError;

use crate::{twin::TwinError, verification::pose::ValidationError};

/// Why a command failed, which decides the exit code.
#[derive(Debug)]
pub enum Failure {
    /// The user's input is wrong: exit code 2.
    Input(anyhow::Error),
    /// Something went wrong inside: exit code 3.
    Internal(anyhow::Error),
}

impl Failure {
    pub(crate) fn input(e: impl Into<anyhow::Error>) -> Self {
        Failure::Input(e.into())
    }
    pub(crate) fn internal(e: impl Into<anyhow::Error>) -> Self {
        Failure::Internal(e.into())
    }
}

/// Map a validation error to the exit-code class: a refused time step, a work budget or a pose
/// (or description) the models cannot close is the user's input; anything else is internal.
pub fn validation_failure(e: ValidationError) -> Failure {
    match e {
        ValidationError::Step(_)
        | ValidationError::Budget(_)
        | ValidationError::Model(
            ModelError::Unreachable { .. }
            | ModelError::NoClosure { .. }
            | ModelError::CannotClose { .. }
            | ModelError::IdleMotion { .. },
        )
        | ValidationError::Twin(
            TwinError::Unreachable { .. }
            | TwinError::Branch { .. }
            | TwinError::Kinematics { .. }
            | TwinError::IdleSpin { .. }
            | TwinError::Mobility { .. }
            | TwinError::Singular { .. }
            | TwinError::Description { .. },
        ) => Failure::Input(e.into()),
        other => Failure::Internal(other.into()),
    }
}
