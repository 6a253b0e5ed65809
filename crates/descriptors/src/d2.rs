//! The D2 shape distribution (Osada, Funkhouser, Chazelle and Dobkin, "Shape Distributions",
//! ACM TOG 21(4), 2002): the distribution of the Euclidean distance between two random points
//! on the surface, as a histogram, compared with the earth mover's distance.
//!
//! Points are drawn uniformly by area (seeded), or given (the paper's variant: farthest-point
//! samples, [`d2_describe_points`]); pairs are drawn among them. The descriptor keeps
//! the sorted pair distances, so that a histogram can be made over any range when two shapes
//! are compared. For 1-D histograms of equal mass the earth mover's distance is the L1 distance
//! between the cumulative histograms times the bin width (in mesh units).
//!
//! D2 is invariant to rigid motions and sensitive to scale: normalise scale first (for example
//! to unit area) where sizes should not count.

use mesh::sampling::sample_surface;
use mesh::{Mesh, SplitMix64};

/// The histogram's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum D2Range {
    /// `[0, max]` with `max` the larger of the two shapes' largest sampled distances.
    PerPair,
    /// `[0, max]` for every shape (mesh units); larger distances fall in the last bin.
    Fixed(f64),
}

/// D2 parameters (the paper: 125 bins).
#[derive(Debug, Clone, PartialEq)]
pub struct D2Params {
    /// Points drawn on the surface.
    pub n_points: usize,
    /// Random pairs of those points whose distances are taken.
    pub n_pairs: usize,
    /// Histogram bins.
    pub n_bins: usize,
    /// Histogram range.
    pub range: D2Range,
    /// Seed of the sampling.
    pub seed: u64,
}

impl Default for D2Params {
    fn default() -> Self {
        Self {
            n_points: 2048,
            n_pairs: 1 << 18,
            n_bins: 125,
            range: D2Range::PerPair,
            seed: 0,
        }
    }
}

/// Parameters out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum D2Error {
    /// A parameter is out of range.
    #[error("D2 parameter {name} = {value} is out of range: {expected}")]
    BadParameter {
        /// Which.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
}

/// A shape's D2 description: `n_pairs` pair distances, sorted increasingly (mesh units).
#[derive(Debug, Clone, PartialEq)]
pub struct D2Descriptor {
    /// The sorted distances.
    pub distances: Vec<f64>,
}

impl D2Params {
    /// Checks the parameters: at least 2 points, 1 pair and 1 bin, a positive finite range.
    pub fn check(&self) -> Result<(), D2Error> {
        let bad = |name, value: usize, expected| {
            Err(D2Error::BadParameter {
                name,
                value: value as f64,
                expected,
            })
        };
        if self.n_points < 2 {
            return bad("n_points", self.n_points, ">= 2");
        }
        if self.n_pairs == 0 {
            return bad("n_pairs", self.n_pairs, ">= 1");
        }
        if self.n_bins == 0 {
            return bad("n_bins", self.n_bins, ">= 1");
        }
        if let D2Range::Fixed(max) = self.range
            && !(max.is_finite() && max > 0.0)
        {
            return Err(D2Error::BadParameter {
                name: "range",
                value: max,
                expected: "a finite number > 0",
            });
        }
        Ok(())
    }
}

/// Describes a shape by points drawn uniformly by area.
pub fn d2_describe(mesh: &Mesh, params: &D2Params) -> Result<D2Descriptor, D2Error> {
    params.check()?;
    let mut rng = SplitMix64::new(params.seed);
    let points = sample_surface(mesh, params.n_points, &mut rng);
    Ok(pair_distances(&points, params.n_pairs, &mut rng))
}

/// Describes a shape by given points (such as farthest-point samples, as in Bronstein et al.
/// 2009, section 5.3); `params.n_points` is not used: all of `points` are.
pub fn d2_describe_points(points: &[[f64; 3]], params: &D2Params) -> Result<D2Descriptor, D2Error> {
    params.check()?;
    if points.len() < 2 {
        return Err(D2Error::BadParameter {
            name: "points",
            value: points.len() as f64,
            expected: ">= 2",
        });
    }
    Ok(pair_distances(
        points,
        params.n_pairs,
        &mut SplitMix64::new(params.seed),
    ))
}

/// The sorted distances of `n_pairs` random pairs of distinct points.
fn pair_distances(points: &[[f64; 3]], n_pairs: usize, rng: &mut SplitMix64) -> D2Descriptor {
    let mut distances: Vec<f64> = (0..n_pairs)
        .map(|_| {
            let i = rng.below(points.len());
            let j = (i + 1 + rng.below(points.len() - 1)) % points.len();
            mesh::vec3::distance(points[i], points[j])
        })
        .collect();
    distances.sort_by(f64::total_cmp);
    D2Descriptor { distances }
}

impl D2Descriptor {
    /// The largest sampled distance.
    pub fn max_distance(&self) -> f64 {
        self.distances.last().copied().unwrap_or(0.0)
    }

    /// The share of distances strictly below `x`.
    pub fn cumulative_share_below(&self, x: f64) -> f64 {
        self.distances.partition_point(|&d| d < x) as f64 / self.distances.len().max(1) as f64
    }

    /// The normalised histogram (sums to 1) over `[0, max]` in `n_bins` bins; distances at or
    /// beyond `max` fall in the last bin.
    pub fn histogram(&self, n_bins: usize, max: f64) -> Vec<f64> {
        let mut counts = vec![0.0; n_bins];
        let width = max / n_bins as f64;
        for &d in &self.distances {
            let bin = if width > 0.0 {
                ((d / width) as usize).min(n_bins - 1)
            } else {
                0
            };
            counts[bin] += 1.0;
        }
        let total = self.distances.len() as f64;
        counts.iter_mut().for_each(|c| *c /= total);
        counts
    }
}

/// The earth mover's distance between the two shapes' D2 histograms (mesh units).
pub fn d2_distance(a: &D2Descriptor, b: &D2Descriptor, params: &D2Params) -> Result<f64, D2Error> {
    params.check()?;
    let max = match params.range {
        D2Range::PerPair => a.max_distance().max(b.max_distance()),
        D2Range::Fixed(max) => max,
    };
    if max <= 0.0 {
        return Ok(0.0);
    }
    // The cumulative histograms at each bin's upper edge, read off the sorted distances: the
    // last bin takes everything beyond, so both end at 1 and its term vanishes.
    let width = max / params.n_bins as f64;
    let emd = (1..params.n_bins)
        .map(|k| {
            let edge = k as f64 * width;
            (a.cumulative_share_below(edge) - b.cumulative_share_below(edge)).abs() * width
        })
        .sum();
    Ok(emd)
}
