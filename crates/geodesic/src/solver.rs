//! The interface every geodesic distance solver implements.

use std::cmp::Ordering;

/// When a distance computation may stop early. Vertices it did not reach get `f64::INFINITY`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop<'a> {
    /// Stop once every vertex closer than this has its distance (mesh units).
    pub max_distance: f64,
    /// Stop once all of these vertices have their distances (empty: no such condition).
    pub targets: &'a [usize],
}

impl Stop<'_> {
    /// Compute every distance.
    pub const NEVER: Stop<'static> = Stop {
        max_distance: f64::INFINITY,
        targets: &[],
    };

    /// Stop at a radius.
    pub fn at_radius(max_distance: f64) -> Stop<'static> {
        Stop {
            max_distance,
            targets: &[],
        }
    }
}

impl<'a> Stop<'a> {
    /// Stop once `targets` are reached.
    pub fn at_targets(targets: &'a [usize]) -> Stop<'a> {
        Stop {
            max_distance: f64::INFINITY,
            targets,
        }
    }
}

/// A way of computing geodesic distances from sources on one fixed mesh.
pub trait DistanceSolver: Send + Sync {
    /// Number of vertices of the mesh.
    fn n_vertices(&self) -> usize;

    /// `n_vertices` distances (mesh units) from the nearest of `sources`; `f64::INFINITY` where
    /// a vertex is unreachable or was not reached before `stop`.
    ///
    /// # Panics
    /// If a source is out of range.
    fn distances(&self, sources: &[usize], stop: &Stop) -> Vec<f64>;

    /// Lowers `field[v]` to the distance from `source` wherever that is smaller, and appends to
    /// `lowered` each vertex whose value it lowered (the source always): the update step of
    /// farthest point sampling, which also gives each vertex its nearest sample. Solvers may
    /// visit only the region where the field drops.
    fn lower_field(&self, source: usize, field: &mut [f64], lowered: &mut Vec<usize>) {
        let fresh = self.distances(&[source], &Stop::NEVER);
        for (v, (old, new)) in field.iter_mut().zip(fresh).enumerate() {
            if new < *old || v == source {
                *old = old.min(new);
                lowered.push(v);
            }
        }
    }

    /// The distance between two vertices.
    fn distance(&self, from: usize, to: usize) -> f64 {
        self.distances(&[from], &Stop::at_targets(&[to]))[to]
    }
}

/// A heap entry of the solvers' priority queues: nearest first, ties by vertex index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub(crate) distance: f64,
    pub(crate) vertex: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap and we want the nearest first. Distances are
        // non-negative, where the order of the bit patterns is the order of the numbers.
        (other.distance.to_bits(), other.vertex).cmp(&(self.distance.to_bits(), self.vertex))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
