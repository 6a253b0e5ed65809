//! How much a weld changed a shape's intrinsic geometry: the geodesic distances from a set of
//! farthest-point sources to every vertex, before and after welding, compared vertex by vertex.
//!
//! A weld that joins two places the geodesics never pass near changes nothing for an intrinsic
//! method; one that joins a hand to a thigh shortens every path from the hand to the leg. The
//! report says which, so that a welded variant in an experiment is known to be topological noise
//! and not a no-op (Bronstein, Bronstein and Kimmel 2009, section 5: welding "changes the
//! intrinsic geometry" while the extrinsic stays).

use geodesic::{FirstSample, GeodesicMethod, Stop, farthest_point_sampling};
use mesh::Mesh;

use crate::WeldError;

/// A relative shortening above this counts as "shortened" (fast marching on the welded mesh
/// moves distances near a bridge by far less than 1%, so the share counts real shortcuts).
pub const SHORTENED_BY: f64 = 0.01;

/// The comparison of a shape's geodesics before and after welding, over `n_pairs` (source,
/// vertex) pairs. Relative shortening of a pair: `1 - d_after / d_before`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeodesicShortening {
    /// Farthest-point sources on the original (the first is vertex 0).
    pub n_sources: usize,
    /// Pairs compared: every source with every other vertex it reached before welding.
    pub n_pairs: usize,
    /// Mean relative shortening over the pairs.
    pub mean: f64,
    /// Share of pairs shortened by more than [`SHORTENED_BY`].
    pub share_shortened: f64,
    /// Largest relative shortening.
    pub max: f64,
    /// Pairs unreachable before welding and reachable after (a weld joined two components);
    /// not in the other figures.
    pub newly_connected: usize,
}

/// Compares the geodesics of `original` and of `welded`, its welded variant (same vertices),
/// from `n_sources` farthest-point sources, with the solver `method`.
pub fn geodesic_shortening(
    original: &Mesh,
    welded: &Mesh,
    n_sources: usize,
    method: GeodesicMethod,
) -> Result<GeodesicShortening, WeldError> {
    if welded.n_vertices() != original.n_vertices() {
        return Err(WeldError::NotAVariant {
            original: original.n_vertices(),
            welded: welded.n_vertices(),
        });
    }
    if n_sources == 0 {
        return Err(WeldError::BadParameter {
            name: "n_sources",
            value: 0.0,
            expected: "at least 1",
        });
    }
    let before = method.solver(original);
    let after = method.solver(welded);
    let sources = farthest_point_sampling(before.as_ref(), n_sources, FirstSample::Vertex(0));
    let (mut n_pairs, mut sum, mut n_shortened, mut max, mut newly_connected) =
        (0usize, 0.0, 0usize, 0.0f64, 0usize);
    for &source in &sources.indices {
        let d_before = before.distances(&[source], &Stop::NEVER);
        let d_after = after.distances(&[source], &Stop::NEVER);
        for (&b, &a) in d_before.iter().zip(&d_after) {
            if !b.is_finite() {
                newly_connected += usize::from(a.is_finite());
                continue;
            }
            if b <= 0.0 {
                continue;
            }
            let shortening = 1.0 - a / b;
            n_pairs += 1;
            sum += shortening;
            n_shortened += usize::from(shortening > SHORTENED_BY);
            max = max.max(shortening);
        }
    }
    let per_pair = |x: f64| if n_pairs > 0 { x / n_pairs as f64 } else { 0.0 };
    Ok(GeodesicShortening {
        n_sources: sources.indices.len(),
        n_pairs,
        mean: per_pair(sum),
        share_shortened: per_pair(n_shortened as f64),
        max,
        newly_connected,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::weld_pairs;

    /// A strip of `n` unit squares along x, folded into a U so that its two ends face each other
    /// across a gap of 0.2: a weld across the gap makes a short path between the ends.
    fn folded_strip(n: usize) -> Mesh {
        let mut positions = Vec::new();
        for i in 0..=n {
            // The first half along +x at y = 0, the second back along -x at y = 0.2 (a hairpin).
            let (x, y) = if i <= n / 2 {
                (i as f64, 0.0)
            } else {
                ((n - i) as f64, 0.2)
            };
            positions.push([x, y, 0.0]);
            positions.push([x, y, 1.0]);
        }
        let mut triangles = Vec::new();
        for i in 0..n as u32 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
        Mesh::new(positions, triangles).unwrap()
    }

    #[test]
    fn an_unwelded_copy_is_not_shortened() {
        let strip = folded_strip(10);
        let s = geodesic_shortening(&strip, &strip, 4, GeodesicMethod::Dijkstra).unwrap();
        assert_eq!(s.n_sources, 4);
        assert_eq!(s.n_pairs, 4 * (strip.n_vertices() - 1));
        assert_eq!((s.mean, s.share_shortened, s.max), (0.0, 0.0, 0.0));
    }

    #[test]
    fn a_weld_between_the_ends_shortens_paths_between_them() {
        let strip = folded_strip(10);
        // Vertex 0 (x = 0, y = 0, z = 0) faces vertex 20 (x = 0, y = 0.2, z = 0), 10 apart along the strip.
        let welded = weld_pairs(&strip, &[(0, 20)]).unwrap();
        let s = geodesic_shortening(&strip, &welded, 2, GeodesicMethod::Dijkstra).unwrap();
        // Sources: vertex 0 and the farthest vertex from it, at the other end. From either end,
        // the far end's vertices are about 10 away before and within about 1.2 after.
        assert!(s.max > 0.85, "{s:?}");
        assert!(s.share_shortened > 0.3, "{s:?}");
        assert!(s.mean > 0.1 && s.mean < s.max, "{s:?}");
        assert_eq!(s.newly_connected, 0);
    }

    #[test]
    fn meshes_of_different_sizes_are_refused() {
        let err = geodesic_shortening(
            &folded_strip(10),
            &folded_strip(12),
            2,
            GeodesicMethod::Dijkstra,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("22") && err.to_string().contains("26"),
            "{err}"
        );
    }
}
