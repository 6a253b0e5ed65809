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
//! 2.74% of the diameter over 26 pose pairs (docs/benchmarks.md lists each class). Time on one core, in
//! the bench's currency (one fast-marching field on david0, measured in the same run): a
//! direction 6.1 fields and a symmetric pair with the cross term 15.7 (medians over the 26
//! pairs; 148 ms and 378 ms at that run's 24.1 ms a field), against targets of 14.8 and 35.5
//! (0.25 s and 0.6 s at the 16.9 ms of the quiet geodesic table of docs/benchmarks.md): both
//! are met; the paper's MATLAB took 30–60 s a pair.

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
