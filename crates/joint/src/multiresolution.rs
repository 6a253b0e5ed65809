//! The multiresolution schedule of the paper's closing paragraph of section 4: a coarse probe
//! (the first `n` of the probe's farthest-point samples, with the edges of their own sample
//! mesh) is fitted first, and its motion is interpolated to the full probe, which then starts
//! from there.

use crate::error::JointError;
use crate::probe::{Probe, Reference};

/// A coarse level of a probe and the weights that carry its motion to every probe point.
#[derive(Debug, Clone)]
pub struct Multiresolution {
    coarse: Probe,
    /// For each probe point, coarse points and weights summing to 1.
    weights: Vec<Vec<(u32, f64)>>,
}

/// Coarse points that carry each probe point's motion: its nearest, by geodesic distance.
const NEIGHBOURS: usize = 3;

impl Multiresolution {
    /// The coarse level of `probe`: its first `n_coarse` points (a coarser farthest-point
    /// sampling, when the probe is in farthest-point order) joined by `coarse_edges` (indices
    /// below `n_coarse`: the coarse sample mesh's graph). Each probe point follows its three
    /// nearest coarse points by D_X̂, weighted by inverse distance.
    pub fn new(
        probe: &Probe,
        n_coarse: usize,
        coarse_edges: &[[u32; 2]],
    ) -> Result<Self, JointError> {
        if n_coarse < 2 || n_coarse >= probe.n_points() {
            return Err(JointError::Parameter {
                name: "n_coarse",
                value: n_coarse.to_string(),
                expected: "at least 2 and fewer than the probe's points",
            });
        }
        let coarse = Probe::new(
            probe.positions()[..n_coarse].to_vec(),
            coarse_edges,
            Vec::new(),
            Reference::Graph,
        )?;
        let weights = (0..probe.n_points())
            .map(|i| {
                let mut nearest: Vec<(u32, f64)> = (0..n_coarse)
                    .map(|c| (c as u32, probe.reference(i, c)))
                    .collect();
                nearest.sort_by(|a, b| a.1.total_cmp(&b.1));
                nearest.truncate(NEIGHBOURS);
                if nearest[0].1 == 0.0 {
                    return vec![(nearest[0].0, 1.0)];
                }
                let total: f64 = nearest.iter().map(|n| 1.0 / n.1).sum();
                nearest.iter().map(|&(c, d)| (c, 1.0 / d / total)).collect()
            })
            .collect();
        Ok(Self { coarse, weights })
    }

    /// The coarse probe.
    pub fn coarse(&self) -> &Probe {
        &self.coarse
    }

    /// `z` moved as the coarse points moved from `before` to `after`.
    pub(crate) fn carry(
        &self,
        z: &[[f64; 3]],
        before: &[[f64; 3]],
        after: &[[f64; 3]],
    ) -> Vec<[f64; 3]> {
        z.iter()
            .zip(&self.weights)
            .map(|(p, weights)| {
                let mut moved = *p;
                for &(c, w) in weights {
                    for m in 0..3 {
                        moved[m] += w * (after[c as usize][m] - before[c as usize][m]);
                    }
                }
                moved
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::probe::tests::grid;

    #[test]
    fn coarse_points_carry_themselves_and_a_translation_exactly() {
        let probe = grid(4);
        // The first 6 points of the 4 × 4 grid: the bottom row and two of the next.
        let levels =
            Multiresolution::new(&probe, 6, &[[0, 1], [1, 2], [2, 3], [0, 4], [1, 5], [4, 5]])
                .unwrap();
        let x = probe.positions();
        let before = &x[..6];
        let after: Vec<[f64; 3]> = before
            .iter()
            .map(|p| [p[0] + 1.0, p[1], p[2] - 2.0])
            .collect();
        let moved = levels.carry(x, before, &after);
        for (p, q) in x.iter().zip(&moved) {
            let expected = [p[0] + 1.0, p[1], p[2] - 2.0];
            assert!((0..3).all(|m| (q[m] - expected[m]).abs() < 1e-12), "{q:?}");
        }
        let mut one = before.to_vec();
        one[2][2] += 1.0;
        let moved = levels.carry(x, before, &one);
        assert_eq!(moved[2][2], 1.0, "a coarse point follows itself alone");
        assert!(Multiresolution::new(&probe, 16, &[]).is_err());
    }
}
