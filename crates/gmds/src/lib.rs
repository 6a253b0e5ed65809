//! Intrinsic similarity: the Gromov–Hausdorff distance between two shapes (the paper's eqs.
//! 11–14), approximated by generalized multidimensional scaling (GMDS; Bronstein, Bronstein
//! and Kimmel, PNAS 103(5), 2006, and SIAM J. Sci. Comput. 28(5), 2006).
//!
//! A shape is described once as a [`Model`]: the sample mesh of its farthest-point samples with
//! their geodesic distances on the full surface. Its first `n_probe` samples (a coarser
//! farthest-point sampling, since the order is farthest-point order) are its probe. [`embed`]
//! puts one shape's probe into the other's model with the least distortion of geodesic
//! distances; [`intrinsic_distance`] does so both ways and adds the cross term of eq. 13;
//! [`embed_from`] refines a given start (another method's correspondence).
//!
//! Measured on TOSCA (`cargo bench -p gmds`): the embeddings' mean correspondence error is
//! 2.74% of the diameter over 26 pose pairs (README.md lists each class); 0.18 s per direction
//! and 0.50 s per symmetric pair with the cross term on one core (median, with the Sammon
//! weights of before at a quiet moment; the elastic weights of now took the same time as
//! those when run one after the other), against 30–60 s a pair in the paper's MATLAB.

mod distance;
mod embed;
mod error;
mod interpolation;
mod model;
mod start;

pub use distance::{GmdsDistance, intrinsic_distance};
pub use embed::{Embedding, GmdsParams, Weighting, embed, embed_from, embed_starts};
pub use error::GmdsError;
pub use interpolation::Interpolation;
pub use model::{Model, SurfacePoint};
pub use start::{Placement, extremities};
