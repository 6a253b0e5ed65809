//! The crate's errors.

use mesh::MeshError;

/// What can go wrong in this crate (its solvers take checked meshes and cannot fail; these are
/// the computations on derived meshes).
#[derive(Debug, thiserror::Error)]
pub enum GeodesicError {
    /// A sample mesh's triangles do not make a [`mesh::Mesh`].
    #[error("the sample mesh is not a mesh: {0}")]
    SampleMesh(#[from] MeshError),
    /// Samples that no path along the sample mesh reaches from another sample.
    #[error(
        "{unreachable} of the sample mesh's {n_samples} samples cannot be reached from its first along its triangles and edges"
    )]
    Unreachable {
        /// Samples at an infinite distance from sample 0.
        unreachable: usize,
        /// Samples in all.
        n_samples: usize,
    },
}
