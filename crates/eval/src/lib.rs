//! Evaluation of shape distances. This crate sees distance matrices and labels, never meshes.
//!
//! - [`DistanceMatrix`]: `n × n` distances with shape names, class labels and welded flags, and
//!   symmetrisation of asymmetric methods.
//! - [`roc`]: ROC curves, the equal error rate and the AUC, as in section 5.2 of Bronstein,
//!   Bronstein and Kimmel (2009).
//! - [`retrieval`]: nearest neighbour, first tier, second tier and DCG (Shilane et al. 2004,
//!   the Princeton Shape Benchmark).
//! - [`mds`]: classical multidimensional scaling, for the maps of the paper's Figs. 10–13.

mod error;
mod matrix;
pub mod mds;
pub mod retrieval;
pub mod roc;

pub use error::EvalError;
pub use matrix::{DistanceMatrix, Symmetrization};
pub use mds::{MdsEmbedding, classical_mds};
pub use retrieval::{RetrievalScores, retrieval_scores};
pub use roc::{RocCurve, RocPoint, roc_curve};
