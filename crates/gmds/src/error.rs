//! The crate's error type.

use thiserror::Error;

/// What can go wrong building a model or embedding into it.
#[derive(Debug, Error, PartialEq)]
pub enum GmdsError {
    /// The model's distance matrix does not match its samples.
    #[error("the model has {samples} samples but a {rows}×{cols} distance matrix")]
    DistanceShape {
        /// Samples of the sample mesh.
        samples: usize,
        /// Rows of the matrix.
        rows: usize,
        /// Columns of the matrix.
        cols: usize,
    },
    /// A distance that is negative, infinite (samples on different components) or not a number.
    #[error(
        "the distance between samples {i} and {j} is {value}: GMDS needs finite geodesic distances"
    )]
    BadDistance {
        /// First sample.
        i: usize,
        /// Second sample.
        j: usize,
        /// The distance found.
        value: f64,
    },
    /// A sample mesh without triangles has no surface to embed into.
    #[error("the model's sample mesh has no triangles")]
    NoTriangles,
    /// The start search kept no assignment: every one had an infinite or undefined cost.
    #[error(
        "no start of the extremity search has a finite cost (coincident or nearly coincident probe samples make the stress weights infinite)"
    )]
    NoStart,
    /// A parameter outside its range.
    #[error("GMDS parameter {name} = {value} is out of range: {expected}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value, as text.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
}
