//! The one error type of the `eval` crate.

/// What can be wrong with the data handed to the evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// Labels and values disagree in size.
    #[error("{what}: expected {expected} entries, found {found}")]
    SizeMismatch {
        /// Which input.
        what: &'static str,
        /// How many were expected.
        expected: usize,
        /// How many there are.
        found: usize,
    },
    /// A distance is NaN, infinite or negative.
    #[error(
        "distance between '{row}' and '{column}' is {value}; distances must be finite and >= 0"
    )]
    BadDistance {
        /// Row shape.
        row: String,
        /// Column shape.
        column: String,
        /// The value.
        value: f64,
    },
    /// ROC analysis needs at least one same-class and one different-class pair.
    #[error(
        "ROC analysis needs pairs of the same class and of different classes ({same} same, {different} different)"
    )]
    DegenerateLabels {
        /// Same-class pairs.
        same: usize,
        /// Different-class pairs.
        different: usize,
    },
    /// The eigensolver failed.
    #[error("the eigendecomposition for MDS failed to converge")]
    Eigensolver,
}
