//! Points that share one position.
//!
//! k-d trees with fixed buckets (kiddo's hold 32 items) cannot split a bucket whose items all
//! sit at one position, and panic instead; a welded mesh, a collapsed triangle or a sampler
//! that returns a point twice can put more than that at one place. Callers build their trees
//! on one point per position and map the others to it.

use std::collections::HashMap;

/// The points grouped by position: `first[g]` is the index of the first point of group `g`
/// and `group[i]` the group of point `i` (groups in order of first appearance). Positions are
/// equal when their coordinates are (so `-0.0` and `0.0` are one position).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Coincident {
    /// The first point of each distinct position.
    pub first: Vec<usize>,
    /// Each point's group, an index into `first`.
    pub group: Vec<usize>,
}

impl Coincident {
    /// Groups `points` (any coordinates; NaN only equals a NaN of the same bits).
    pub fn of(points: &[[f64; 3]]) -> Self {
        let mut index: HashMap<[u64; 3], usize> = HashMap::with_capacity(points.len());
        let mut first = Vec::new();
        let group = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                // `+ 0.0` turns -0.0 into 0.0, which compares equal to it.
                let key = p.map(|c| (c + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    first.push(i);
                    first.len() - 1
                })
            })
            .collect();
        Self { first, group }
    }

    /// Whether every point has a position of its own.
    pub fn all_distinct(&self) -> bool {
        self.first.len() == self.group.len()
    }
}

#[cfg(test)]
mod tests {
    use super::Coincident;

    #[test]
    fn points_at_one_position_form_one_group() {
        let points = [
            [0.0, 1.0, 2.0],
            [1.0, 1.0, 1.0],
            [-0.0, 1.0, 2.0],
            [0.0, 1.0, 2.0],
            [1.0, 1.0, 1.0 + 1e-16],
        ];
        let c = Coincident::of(&points);
        assert_eq!(c.first, vec![0, 1]);
        assert_eq!(c.group, vec![0, 1, 0, 0, 1]);
        assert!(!c.all_distinct());
        assert!(Coincident::of(&points[..2]).all_distinct());
    }
}
