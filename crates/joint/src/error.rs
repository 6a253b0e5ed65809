//! The crate's error type.

use thiserror::Error;

/// What can go wrong preparing a probe or a model, or fitting one to the other.
#[derive(Debug, Error, PartialEq)]
pub enum JointError {
    /// An edge or triangle names a point the probe or model does not have.
    #[error("the {what} names point {index}, but there are {n_points} points")]
    Index {
        /// `"probe's edge list"`, `"model's triangles"`, ...
        what: &'static str,
        /// The index found.
        index: usize,
        /// Points there are.
        n_points: usize,
    },
    /// A coordinate or distance that is not a finite number.
    #[error("{what} {index} is not finite")]
    NotFinite {
        /// `"probe point"`, `"model point"`, `"start point"`, ...
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// The probe's graph does not connect two of its points.
    #[error(
        "probe points {i} and {j} are not connected by its edges: the joint distance needs a connected probe graph"
    )]
    Disconnected {
        /// A point.
        i: usize,
        /// A point it cannot reach.
        j: usize,
    },
    /// A given reference distance matrix does not fit the probe.
    #[error("the probe has {points} points but its reference distances are {rows}×{cols}")]
    ReferenceShape {
        /// Probe points.
        points: usize,
        /// Rows given.
        rows: usize,
        /// Columns given.
        cols: usize,
    },
    /// Too few points or no triangles.
    #[error("{0}")]
    Empty(&'static str),
    /// A start with another number of points than the probe.
    #[error("a start has {given} points but the probe has {expected}")]
    StartSize {
        /// Points of the start.
        given: usize,
        /// Points of the probe.
        expected: usize,
    },
    /// A parameter outside its range.
    #[error("joint parameter {name} = {value} is out of range: {expected}")]
    Parameter {
        /// The parameter.
        name: &'static str,
        /// Its value, as text.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
}
