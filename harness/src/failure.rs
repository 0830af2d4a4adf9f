//! Why a command failed, which decides its exit code: the library's capabilities return it
//! where a user's input and the program's own failure must be told apart, and the command line
//! maps it to exit code 2 or 3.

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
