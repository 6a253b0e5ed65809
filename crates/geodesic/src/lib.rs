//! Geodesic distances on triangle meshes.
//!
//! Every method that needs intrinsic distances goes through the [`DistanceSolver`] trait, so a
//! more accurate solver (fast marching, a later addition) can replace [`Dijkstra`] anywhere:
//! farthest point sampling, sample distance matrices, welding reports.
//!
//! - [`EdgeGraph`]: the mesh's edges with their Euclidean lengths.
//! - [`Dijkstra`]: exact shortest paths on the edge graph (which overestimate surface geodesics
//!   by a few percent: paths must follow edges).
//! - [`farthest_point_sampling`]: Hochbaum–Shmoys / Gonzalez sampling, an r-covering;
//!   [`FarthestPointParams`]: that sampling as the methods use it (count, solver, first sample,
//!   cache identity).
//! - [`sample_distance_matrix`]: distances between samples on the full surface;
//!   [`sample_mesh_distances`]: on their sample mesh itself (the paper's discretisation).

mod collapse;
mod dijkstra;
mod error;
mod farthest_point;
mod fast_marching;
mod graph;
mod heap;
mod matrix;
mod method;
mod sample_mesh;
mod sample_mesh_distances;
mod sampling;
mod solver;

pub use dijkstra::{Dijkstra, ShortestPathTree};
pub use error::GeodesicError;
pub use farthest_point::{FarthestPointSamples, FirstSample, NO_SAMPLE, farthest_point_sampling};
pub use fast_marching::{FastMarching, FastMarchingOptions, StencilCounts, TriangleUpdate};
pub use graph::EdgeGraph;
pub use matrix::{SampleDistances, sample_distance_matrix};
pub use method::GeodesicMethod;
pub use sample_mesh::{Connectivity, SampleMesh, SampleTopology};
pub use sample_mesh_distances::sample_mesh_distances;
pub use sampling::FarthestPointParams;
pub use solver::{DistanceSolver, Stop};
