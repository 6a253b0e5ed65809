//! Triangle meshes for tisim: the [`Mesh`] type with its invariants, readers for OFF, OBJ and
//! PLY with errors that name file, line and problem, safe repairs with a report, writers for
//! OFF and OBJ, and the basic geometry every method needs (areas, normals, edges, adjacency,
//! components, scale normalisation).
//!
//! This crate knows nothing of any shape-comparison method.

pub mod coincident;
pub mod decimate;
pub mod error;
pub mod io;
mod mesh;
pub mod primitives;
pub mod repair;
pub mod rigid;
pub mod rng;
pub mod sampling;
pub mod vec3;

pub use coincident::Coincident;
pub use decimate::decimate;
pub use error::{Location, MeshError, Position};
pub use io::{MeshFormat, read_mesh, write_mesh};
pub use mesh::{Adjacency, BoundingBox, Components, EdgeCounts, Mesh, ScaleNormalization};
pub use repair::{ComponentPolicy, PolygonSoup, RepairOptions, RepairReport, build_mesh};
pub use rigid::{RigidMotion, best_rigid_motion, symmetric_eigen};
pub use rng::SplitMix64;
