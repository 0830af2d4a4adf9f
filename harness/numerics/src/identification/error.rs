//! What can go wrong in modal identification, each with the value found and what is allowed,
//! so that a caller can name the file, the record and the line.

/// Errors of the identification ([`super::plscf`], [`super::lsfd`], [`super::identify`], the
/// window correction). None of them is a bug: each is bad input, and no input panics.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentificationError {
    /// A dimension is zero: no frequency lines, no outputs or no inputs.
    #[error("the FRF set has no {what}: at least one is needed")]
    Empty {
        /// `"frequency lines"`, `"outputs"` or `"inputs"`.
        what: &'static str,
    },
    /// The data do not hold lines x outputs x inputs values.
    #[error(
        "the FRF data hold {found} values, but {lines} lines x {outputs} outputs x {inputs} \
         inputs need {expected}"
    )]
    LengthMismatch {
        /// Values found.
        found: usize,
        /// Values needed.
        expected: usize,
        /// Lines.
        lines: usize,
        /// Outputs.
        outputs: usize,
        /// Inputs.
        inputs: usize,
    },
    /// A frequency is not finite, or is negative.
    #[error("frequency line {line} is {value_hz} Hz: a finite frequency of 0 Hz or more is needed")]
    BadFrequency {
        /// The line, 0-based over the whole set.
        line: usize,
        /// Its frequency, Hz.
        value_hz: f64,
    },
    /// An FRF value in the band is NaN or infinite.
    #[error(
        "the FRF at line {line} ({freq_hz} Hz), output {output}, input {input} is {value}: \
         finite values are needed in the band"
    )]
    NonFinite {
        /// The line, 0-based over the whole set.
        line: usize,
        /// Its frequency, Hz.
        freq_hz: f64,
        /// Output, 0-based.
        output: usize,
        /// Input, 0-based.
        input: usize,
        /// The value.
        value: nalgebra::Complex<f64>,
    },
    /// An FRF record is zero at every line of the band: it holds nothing to fit, and scaling it
    /// to unit size would divide by zero.
    #[error(
        "the FRF of output {output} and input {input} is zero at every line of the band: a \
         record with a nonzero value is needed"
    )]
    ZeroRecord {
        /// Output, 0-based.
        output: usize,
        /// Input, 0-based.
        input: usize,
    },
    /// The lines in the band are not uniformly spaced (or not increasing).
    #[error(
        "frequency line {line} is {freq_hz} Hz where the uniform grid of {spacing_hz} Hz \
         spacing through the band's end lines has {expected_hz} Hz: within {tolerance_hz:.3e} Hz \
         is allowed (the lines of the band must be increasing and uniform)"
    )]
    NonUniformSpacing {
        /// The offending line, 0-based over the whole set.
        line: usize,
        /// Its frequency, Hz.
        freq_hz: f64,
        /// Where the uniform grid puts it, Hz.
        expected_hz: f64,
        /// The spacing of the band's uniform grid, Hz.
        spacing_hz: f64,
        /// The distance from the grid allowed, Hz.
        tolerance_hz: f64,
    },
    /// The band holds no line of the data.
    #[error(
        "the band {min_hz} to {max_hz} Hz holds no line of the data (lines from {data_min_hz} \
         to {data_max_hz} Hz)"
    )]
    EmptyBand {
        /// Band's lower edge, Hz.
        min_hz: f64,
        /// Band's upper edge, Hz.
        max_hz: f64,
        /// Lowest line of the data, Hz.
        data_min_hz: f64,
        /// Highest line of the data, Hz.
        data_max_hz: f64,
    },
    /// The band holds a line at 0 Hz, where the lower residual LR / (i w)^2 of the LSFD model
    /// is infinite.
    #[error("the band holds a line at 0 Hz (line {line}): LSFD needs the band to start above 0 Hz")]
    ZeroFrequencyLine {
        /// The line, 0-based over the whole set.
        line: usize,
    },
    /// Fewer lines in the band than the highest model order needs (see
    /// [`super::plscf::required_lines`] for the count, and [`super::lsfd`] for LSFD's).
    #[error(
        "the band holds {lines} lines, but {what} needs at least {required} (model order \
         {order}, {outputs} outputs, {inputs} inputs)"
    )]
    TooFewLines {
        /// Lines in the band.
        lines: usize,
        /// Lines needed.
        required: usize,
        /// `"pLSCF"` or `"LSFD"`.
        what: &'static str,
        /// The model order (pLSCF's polynomial order; LSFD's number of modes).
        order: usize,
        /// Outputs.
        outputs: usize,
        /// Inputs.
        inputs: usize,
    },
    /// The references are not independent: the inputs' Gram matrix over the band,
    /// sum_k H_k^H H_k (inputs x inputs), is singular to working precision, and a matrix
    /// denominator of that size is then not determined by the data (use fewer inputs).
    #[error(
        "the inputs are not independent: their Gram matrix over the band has a reciprocal \
         condition of {reciprocal_condition:.3e}, at least {min_allowed:.1e} is needed (drop a \
         dependent input)"
    )]
    DependentInputs {
        /// The Gram matrix's smallest eigenvalue over its largest.
        reciprocal_condition: f64,
        /// The smallest allowed.
        min_allowed: f64,
    },
    /// The normal equations of a model order cannot be solved: not finite, or not positive
    /// definite even with the rounding-level ridge (see [`super::plscf`]).
    #[error(
        "the normal equations of model order {order} cannot be solved: their reciprocal \
         condition is {reciprocal_condition:.3e}, at least {min_allowed:.1e} is needed (lower \
         the order)"
    )]
    IllConditioned {
        /// The model order.
        order: usize,
        /// The reciprocal condition found (0 or NaN when the matrix is not finite or not
        /// positive definite).
        reciprocal_condition: f64,
        /// The smallest allowed.
        min_allowed: f64,
    },
    /// A parameter outside its range.
    #[error("{name} = {value} is not allowed: {allowed}")]
    InvalidParameter {
        /// The parameter's name in the Rust API.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// An eigen-decomposition or SVD did not converge.
    #[error("the {what} did not converge (model order {order})")]
    NoConvergence {
        /// What did not converge.
        what: &'static str,
        /// The model order (0 for LSFD).
        order: usize,
    },
}
