//! Joint intrinsic–extrinsic similarity (Bronstein, Bronstein and Kimmel, "Topology-Invariant
//! Similarity of Nonrigid Shapes", IJCV 2009, sections 3–4): the probe X̂ is deformed into Z,
//! keeping its connectivity, to fit the model Ŷ like a glove, trading the stretch of its
//! geodesics (d_int) against the misfit to the model's surface (d_ext):
//!
//! `min_Z (1/N²) ‖D̂(Z) − D_X̂‖²_F + (λ/N) Σ_i d²(z_i, Ŷ)` (eq. 19),
//!
//! with D̂(Z) by Dijkstra on the probe's edges with the deformed lengths and its derivative
//! along the fixed shortest paths (eqs. 21–27, a subgradient where paths change).
//!
//! - [`Probe`]: N points, their edges and the reference distances D_X̂.
//! - [`Model`]: M points and their triangles with closest-point queries ([`ClosestPoint`]).
//! - [`fit`]: the iteration of section 4.3 at one λ ([`JointParams`], [`Fit`]).
//! - [`frontier`]: a sweep over λ with continuation, from several starts ([`Frontier`]);
//!   [`frontier_multiresolution`] fits a coarse level first at each λ ([`Multiresolution`]).
//! - [`Scalarization`]: the scalar distances of section 3.2 from one frontier.
//!
//! The crate knows nothing of ICP or GMDS: the starts (a rigidly moved probe, a probe placed
//! by an intrinsic correspondence) are given to it as point lists.

mod cost;
mod error;
mod fit;
mod frontier;
mod model;
mod multiresolution;
mod path_tensor;
mod probe;
mod scalar;

pub use cost::{ExtrinsicTerm, IntrinsicTerm, Misfit, Terms};
pub use error::JointError;
pub use fit::{Fit, FitProfile, JointParams, Solver, fit, terms};
pub use frontier::{
    Frontier, FrontierPoint, default_lambdas, frontier, frontier_multiresolution, non_dominated,
};
pub use model::{ClosestPoint, Model, closest_on_triangle};
pub use multiresolution::Multiresolution;
pub use probe::{Probe, Reference};
pub use scalar::Scalarization;
