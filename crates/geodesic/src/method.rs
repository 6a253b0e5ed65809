//! The choice of geodesic solver, for callers that take it as a parameter.

use mesh::Mesh;

use crate::dijkstra::Dijkstra;
use crate::fast_marching::{FastMarching, FastMarchingOptions};
use crate::solver::DistanceSolver;

/// Which solver computes geodesic distances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum GeodesicMethod {
    /// Fast marching with point-source updates and obtuse corners unfolded (the default: the
    /// most accurate).
    #[default]
    FastMarching,
    /// Fast marching as Kimmel and Sethian published it (plane fronts, obtuse corners
    /// unfolded): the paper's scheme.
    KimmelSethian,
    /// Dijkstra's algorithm on the edge graph (overestimates by a few percent).
    Dijkstra,
}

impl GeodesicMethod {
    /// Every method, in the order of their names.
    pub const ALL: [GeodesicMethod; 3] = [
        GeodesicMethod::FastMarching,
        GeodesicMethod::KimmelSethian,
        GeodesicMethod::Dijkstra,
    ];

    /// A solver of this kind on `mesh`.
    pub fn solver(self, mesh: &Mesh) -> Box<dyn DistanceSolver> {
        match self {
            GeodesicMethod::FastMarching => Box::new(FastMarching::new(mesh)),
            GeodesicMethod::KimmelSethian => Box::new(FastMarching::with_options(
                mesh,
                FastMarchingOptions::kimmel_sethian(),
            )),
            GeodesicMethod::Dijkstra => Box::new(Dijkstra::new(mesh)),
        }
    }

    /// The name used in configs and reports: `fast-marching`, `kimmel-sethian`, `dijkstra`.
    pub fn name(self) -> &'static str {
        match self {
            GeodesicMethod::FastMarching => "fast-marching",
            GeodesicMethod::KimmelSethian => "kimmel-sethian",
            GeodesicMethod::Dijkstra => "dijkstra",
        }
    }

    /// The method of a name, as [`GeodesicMethod::name`] gives it.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}
