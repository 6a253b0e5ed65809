//! Points drawn uniformly on a mesh's surface.

use crate::mesh::Mesh;
use crate::rng::SplitMix64;
use crate::vec3::{self, Vec3};

/// `n_points` points drawn independently and uniformly (by area) on the surface: a triangle is
/// picked with probability proportional to its area, then a point uniformly inside it.
/// Deterministic for the generator's seed. A mesh of zero area yields its first vertex.
pub fn sample_surface(mesh: &Mesh, n_points: usize, rng: &mut SplitMix64) -> Vec<Vec3> {
    let areas = mesh.face_areas();
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut total = 0.0;
    for a in &areas {
        total += a;
        cumulative.push(total);
    }
    (0..n_points)
        .map(|_| {
            if total <= 0.0 {
                return mesh.position(0);
            }
            let target = rng.next_f64() * total;
            let face = cumulative
                .partition_point(|&c| c <= target)
                .min(areas.len() - 1);
            let [a, b, c] = mesh.triangle_corners(face);
            // Uniform in the triangle: reflect the unit square's upper half onto the lower.
            let (mut u, mut v) = (rng.next_f64(), rng.next_f64());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            vec3::add(
                a,
                vec3::add(
                    vec3::scale(vec3::sub(b, a), u),
                    vec3::scale(vec3::sub(c, a), v),
                ),
            )
        })
        .collect()
}
