//! A point set prepared for closest-point queries.

use kiddo::{KdTree, SquaredEuclidean};

/// kiddo's mutable tree: faster here than its immutable one (measured by the kd_timing example).
type Tree = KdTree<f64, 3>;
use mesh::{symmetric_eigen, vec3};

/// Points with a k-d tree for closest-point queries, optional normals (for point-to-plane ICP),
/// and the principal frame (for the starting poses).
pub struct IcpTarget {
    points: Vec<[f64; 3]>,
    normals: Option<Vec<[f64; 3]>>,
    tree: Tree,
    centroid: [f64; 3],
    /// Principal axes as rows, by decreasing variance, forming a right-handed frame.
    axes: [[f64; 3]; 3],
}

impl IcpTarget {
    /// Prepares `points` (at least one; all finite) with optional unit `normals`, one per point.
    ///
    /// # Panics
    /// If `points` is empty or `normals` has another length.
    pub fn new(points: Vec<[f64; 3]>, normals: Option<Vec<[f64; 3]>>) -> Self {
        assert!(!points.is_empty(), "an ICP target needs points");
        if let Some(n) = &normals {
            assert_eq!(n.len(), points.len(), "one normal per point");
        }
        // One item per position: kiddo's buckets cannot hold more than 32 items at one
        // position, and a closest point is the same whichever of coincident points answers.
        let mut tree = Tree::with_capacity(points.len());
        for &i in &mesh::Coincident::of(&points).first {
            tree.add(&points[i], i as u64);
        }
        let (centroid, axes) = principal_frame(&points);
        Self {
            points,
            normals,
            tree,
            centroid,
            axes,
        }
    }

    /// The points.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The normals, if given.
    pub fn normals(&self) -> Option<&[[f64; 3]]> {
        self.normals.as_deref()
    }

    /// The centroid.
    pub fn centroid(&self) -> [f64; 3] {
        self.centroid
    }

    /// The principal axes (rows, decreasing variance, right-handed).
    pub fn axes(&self) -> [[f64; 3]; 3] {
        self.axes
    }

    /// The closest point's index and the squared distance to it.
    pub fn closest(&self, p: [f64; 3]) -> (usize, f64) {
        let found = self.tree.nearest_one::<SquaredEuclidean>(&p);
        (found.item as usize, found.distance)
    }
}

/// Centroid and principal axes (rows, by decreasing variance, right-handed) of a point set.
pub fn principal_frame(points: &[[f64; 3]]) -> ([f64; 3], [[f64; 3]; 3]) {
    let n = points.len() as f64;
    let centroid = vec3::scale(
        points.iter().fold([0.0; 3], |s, &p| vec3::add(s, p)),
        1.0 / n,
    );
    let mut covariance = [[0.0; 3]; 3];
    for p in points {
        let d = vec3::sub(*p, centroid);
        for a in 0..3 {
            for b in 0..3 {
                covariance[a][b] += d[a] * d[b] / n;
            }
        }
    }
    let (values, vectors) = symmetric_eigen(covariance);
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
    let column = |k: usize| [vectors[0][k], vectors[1][k], vectors[2][k]];
    let (x, y) = (column(order[0]), column(order[1]));
    (centroid, [x, y, vec3::cross(x, y)])
}

#[cfg(test)]
mod tests {
    use super::IcpTarget;

    /// 40 points at one place (more than a k-d tree bucket holds) and a few others: the
    /// target is built and its closest points are a linear scan's.
    #[test]
    fn forty_coincident_points_are_one_position() {
        let mut points = vec![[0.25, -1.0, 3.0]; 40];
        points.extend([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 2.0, 1.0]]);
        let target = IcpTarget::new(points.clone(), None);
        let mut rng = mesh::SplitMix64::new(4);
        for _ in 0..100 {
            let p = [0, 1, 2].map(|_| rng.next_f64() * 6.0 - 3.0);
            let (index, d2) = target.closest(p);
            let slow = points
                .iter()
                .map(|q| mesh::vec3::dot(mesh::vec3::sub(p, *q), mesh::vec3::sub(p, *q)))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(d2, slow);
            let q = points[index];
            assert_eq!(
                d2,
                mesh::vec3::dot(mesh::vec3::sub(p, q), mesh::vec3::sub(p, q))
            );
        }
    }
}
