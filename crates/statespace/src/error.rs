//! The error type shared by every fallible operation of the crate.
//!
//! One variant per way of failing, each carrying the data that explains it
//! (which argument, which dimensions, which number), so that a caller — or a
//! person reading a log — can tell what went wrong without a debugger.

use crate::TimeDomain;

/// Everything that can go wrong in `statespace`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Two matrices (or a matrix and a model) have sizes that do not fit.
    #[error("dimension mismatch in {what}: expected {expected:?}, got {got:?}")]
    DimensionMismatch {
        /// Which argument or relation is wrong.
        what: &'static str,
        /// Expected (rows, columns).
        expected: (usize, usize),
        /// Actual (rows, columns).
        got: (usize, usize),
    },
    /// A matrix that must be square is not.
    #[error("{what} must be square, got {rows}x{cols}")]
    NotSquare {
        /// Which argument.
        what: &'static str,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
    /// An input contains NaN or an infinity.
    #[error("{what} contains a non-finite entry (NaN or infinity)")]
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// Two models live in different time domains (continuous vs discrete, or
    /// two different sampling times).
    #[error("time-domain mismatch: {left} vs {right}")]
    DomainMismatch {
        /// The domain of the first operand.
        left: TimeDomain,
        /// The domain of the second operand.
        right: TimeDomain,
    },
    /// A sampling time that is not a finite positive number.
    #[error("invalid sampling time {0}: must be finite and > 0")]
    InvalidSamplingTime(f64),
    /// The operation needs a model of the other time domain.
    #[error("{operation} needs a {expected} model")]
    WrongDomain {
        /// What was attempted.
        operation: &'static str,
        /// "continuous" or "discrete".
        expected: &'static str,
    },
    /// The operation needs an (asymptotically) stable model.
    #[error("{operation} needs a stable model; the worst pole has {measure} = {value:e}")]
    Unstable {
        /// What was attempted.
        operation: &'static str,
        /// "real part" (continuous) or "modulus" (discrete).
        measure: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A matrix that must be inverted is singular to working precision.
    #[error("{what} is singular to working precision (reciprocal condition {rcond:e})")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Estimated reciprocal condition number.
        rcond: f64,
    },
    /// An iterative algorithm did not converge.
    #[error("{what} did not converge after {iterations} iterations")]
    NoConvergence {
        /// Which algorithm.
        what: &'static str,
        /// Iterations spent.
        iterations: usize,
    },
    /// An argument value outside its admissible range.
    #[error("invalid argument {what}: {detail}")]
    InvalidArgument {
        /// Which argument.
        what: &'static str,
        /// Why it is invalid.
        detail: String,
    },
    /// An equation whose coefficient spectra make it (nearly) singular, e.g.
    /// a Sylvester equation with λ(A) ∩ λ(−B) ≠ ∅.
    #[error("{what} has no unique solution: {detail}")]
    IllPosed {
        /// Which equation.
        what: &'static str,
        /// The spectral condition that failed, with numbers.
        detail: String,
    },
}

/// Shorthand for `Result<T, statespace::Error>`.
pub type Result<T> = core::result::Result<T, Error>;
