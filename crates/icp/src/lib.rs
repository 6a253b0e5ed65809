//! Extrinsic similarity: the distance between two shapes after the best rigid motion (the
//! paper's eqs. 5–8), computed by the iterative closest point algorithm (Besl and McKay 1992;
//! Chen and Medioni 1991 for the point-to-plane variant).
//!
//! Two phases: [`IcpTarget::new`] prepares a shape once (k-d tree, normals, principal axes);
//! [`align`] runs ICP from several starting poses and keeps the best; [`extrinsic_distances`]
//! measures the aligned shapes.

mod icp;
mod target;

pub use icp::{
    Alignment, ExtrinsicDistances, IcpError, IcpParams, IcpVariant, align, align_from,
    extrinsic_distances,
};
pub use target::{IcpTarget, principal_frame};
