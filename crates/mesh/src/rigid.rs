//! Rigid motions and the best rigid motion between corresponding point sets (Horn 1987, the
//! closed form by unit quaternions: always a proper rotation, det R = +1, never a reflection).

use crate::vec3::{self, Vec3};

/// A rigid motion `x -> rotation * x + translation` (`rotation` is row-major and orthonormal
/// with determinant +1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMotion {
    /// Rows of the rotation matrix.
    pub rotation: [[f64; 3]; 3],
    /// The translation.
    pub translation: Vec3,
}

impl RigidMotion {
    /// The identity.
    pub const IDENTITY: RigidMotion = RigidMotion {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// The motion applied to a point.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        vec3::add(self.rotate(p), self.translation)
    }

    /// The rotation alone applied to a vector.
    pub fn rotate(&self, v: Vec3) -> Vec3 {
        let r = &self.rotation;
        [vec3::dot(r[0], v), vec3::dot(r[1], v), vec3::dot(r[2], v)]
    }

    /// `self` after `first`: `x -> self(first(x))`.
    pub fn after(&self, first: &RigidMotion) -> RigidMotion {
        let mut rotation = [[0.0; 3]; 3];
        for (i, row) in rotation.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3)
                    .map(|k| self.rotation[i][k] * first.rotation[k][j])
                    .sum();
            }
        }
        RigidMotion {
            rotation,
            translation: self.apply(first.translation),
        }
    }

    /// The inverse motion.
    pub fn inverse(&self) -> RigidMotion {
        let r = &self.rotation;
        let transposed = [
            [r[0][0], r[1][0], r[2][0]],
            [r[0][1], r[1][1], r[2][1]],
            [r[0][2], r[1][2], r[2][2]],
        ];
        let inverse_rotation = RigidMotion {
            rotation: transposed,
            translation: [0.0; 3],
        };
        RigidMotion {
            rotation: transposed,
            translation: vec3::scale(inverse_rotation.rotate(self.translation), -1.0),
        }
    }

    /// The rotation by the unit quaternion `(w, x, y, z)` (normalised here).
    pub fn from_quaternion(q: [f64; 4]) -> RigidMotion {
        let n = (q.iter().map(|c| c * c).sum::<f64>()).sqrt();
        let [w, x, y, z] = q.map(|c| c / n);
        RigidMotion {
            rotation: [
                [
                    w * w + x * x - y * y - z * z,
                    2.0 * (x * y - w * z),
                    2.0 * (x * z + w * y),
                ],
                [
                    2.0 * (x * y + w * z),
                    w * w - x * x + y * y - z * z,
                    2.0 * (y * z - w * x),
                ],
                [
                    2.0 * (x * z - w * y),
                    2.0 * (y * z + w * x),
                    w * w - x * x - y * y + z * z,
                ],
            ],
            translation: [0.0; 3],
        }
    }

    /// The angle of the rotation, in radians.
    pub fn rotation_angle(&self) -> f64 {
        let trace = self.rotation[0][0] + self.rotation[1][1] + self.rotation[2][2];
        ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
    }
}

/// The rigid motion minimising `sum_i w_i |M(source_i) - target_i|^2` (Horn's quaternion
/// method), with `weights` all 1 when `None`. Returns the identity for fewer than one point.
///
/// # Panics
/// If the slices differ in length.
pub fn best_rigid_motion(source: &[Vec3], target: &[Vec3], weights: Option<&[f64]>) -> RigidMotion {
    assert_eq!(
        source.len(),
        target.len(),
        "corresponding point sets differ in size"
    );
    let weight = |i: usize| weights.map_or(1.0, |w| w[i]);
    let total: f64 = (0..source.len()).map(weight).sum();
    if source.is_empty() || total <= 0.0 {
        return RigidMotion::IDENTITY;
    }
    let centroid = |points: &[Vec3]| {
        let sum = (0..points.len()).fold([0.0; 3], |s, i| {
            vec3::add(s, vec3::scale(points[i], weight(i)))
        });
        vec3::scale(sum, 1.0 / total)
    };
    let (cs, ct) = (centroid(source), centroid(target));
    // Cross-covariance S[a][b] = sum w (s - cs)_a (t - ct)_b.
    let mut s = [[0.0; 3]; 3];
    for i in 0..source.len() {
        let (p, q) = (vec3::sub(source[i], cs), vec3::sub(target[i], ct));
        for a in 0..3 {
            for b in 0..3 {
                s[a][b] += weight(i) * p[a] * q[b];
            }
        }
    }
    let [[sxx, sxy, sxz], [syx, syy, syz], [szx, szy, szz]] = s;
    let n = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let quaternion = top_eigenvector_4(n);
    let rotation = RigidMotion::from_quaternion(quaternion);
    RigidMotion {
        rotation: rotation.rotation,
        translation: vec3::sub(ct, rotation.rotate(cs)),
    }
}

/// The eigenvector of the largest eigenvalue of a symmetric 4×4 matrix.
fn top_eigenvector_4(a: [[f64; 4]; 4]) -> [f64; 4] {
    let (values, vectors) = symmetric_eigen(a);
    let best = (0..4)
        .max_by(|&i, &j| values[i].total_cmp(&values[j]))
        .expect("four eigenvalues");
    vectors.map(|row| row[best])
}

/// Eigenvalues and eigenvectors of a small symmetric matrix by cyclic Jacobi rotations:
/// `a = V diag(values) Vᵀ` with the eigenvectors in the *columns* of `V` (unsorted).
#[allow(clippy::needless_range_loop)] // index arithmetic mirrors the textbook rotation
pub fn symmetric_eigen<const N: usize>(mut a: [[f64; N]; N]) -> ([f64; N], [[f64; N]; N]) {
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..60 {
        let mut off = 0.0;
        let mut diagonal = 0.0;
        for i in 0..N {
            for j in 0..N {
                if i == j {
                    diagonal += a[i][j] * a[i][j];
                } else {
                    off += a[i][j] * a[i][j];
                }
            }
        }
        if off <= 1e-30 * (diagonal + off).max(1e-300) {
            break;
        }
        for p in 0..N {
            for q in p + 1..N {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = if theta == 0.0 {
                    1.0
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    (std::array::from_fn(|i| a[i][i]), v)
}
