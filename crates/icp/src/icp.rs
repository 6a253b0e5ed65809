//! ICP from several starts, and the distances between aligned shapes.

use mesh::{RigidMotion, SplitMix64, best_rigid_motion, vec3};

use crate::target::{IcpTarget, principal_frame};

/// Which error ICP minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IcpVariant {
    /// Squared distances to the closest points (Besl and McKay 1992), solved in closed form.
    #[default]
    PointToPoint,
    /// Squared distances to the tangent planes at the closest points (Chen and Medioni 1991),
    /// linearised at each step; needs target normals.
    PointToPlane,
}

/// ICP parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct IcpParams {
    /// Point-to-point or point-to-plane.
    pub variant: IcpVariant,
    /// Most iterations per start.
    pub max_iterations: usize,
    /// Stop when the mean squared error improves by less than this share.
    pub tolerance: f64,
    /// Start from the four proper alignments of the principal axes (else from the identity).
    pub principal_axes: bool,
    /// Further starts: random rotations about the centroids (seeded).
    pub extra_rotations: usize,
    /// Share of the worst correspondences ignored when fitting each step (0 = none, < 1).
    pub trim: f64,
    /// Seed of the extra rotations.
    pub seed: u64,
    /// Iterations every start runs before all but the best are dropped (0: run every start to
    /// the end).
    pub screen_iterations: usize,
}

impl Default for IcpParams {
    fn default() -> Self {
        Self {
            variant: IcpVariant::PointToPoint,
            max_iterations: 60,
            tolerance: 1e-5,
            principal_axes: true,
            extra_rotations: 0,
            // A tenth of the correspondences ignored: after bending, parts of one shape have
            // no counterpart near them on the other, and fitting them pulls the whole.
            trim: 0.1,
            seed: 0,
            screen_iterations: 8,
        }
    }
}

/// Parameters out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IcpError {
    /// A parameter is out of range.
    #[error("ICP parameter {name} = {value} is out of range: {expected}")]
    BadParameter {
        /// Which.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        expected: &'static str,
    },
    /// Point-to-plane ICP without target normals.
    #[error("point-to-plane ICP needs target normals")]
    MissingNormals,
    /// No source points.
    #[error("ICP needs at least one source point")]
    NoPoints,
}

/// The outcome of ICP: the motion that takes the source onto the target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    /// Source -> target.
    pub motion: RigidMotion,
    /// Mean squared closest-point distance after the motion, over the correspondences kept
    /// after trimming (squared units).
    pub mean_squared_error: f64,
    /// Iterations of the winning start.
    pub iterations: usize,
    /// Whether the winning start met the tolerance before `max_iterations`.
    pub converged: bool,
    /// Which start won (0..4: principal-axis alignments, then the extra rotations).
    pub start: usize,
    /// How many starts were tried.
    pub n_starts: usize,
}

impl IcpParams {
    /// Checks the parameters: tolerance >= 0, trim in [0, 1), at least one iteration.
    pub fn check(&self) -> Result<(), IcpError> {
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return Err(IcpError::BadParameter {
                name: "tolerance",
                value: self.tolerance,
                expected: ">= 0",
            });
        }
        if !(0.0..1.0).contains(&self.trim) {
            return Err(IcpError::BadParameter {
                name: "trim",
                value: self.trim,
                expected: "in [0, 1)",
            });
        }
        if self.max_iterations == 0 {
            return Err(IcpError::BadParameter {
                name: "max_iterations",
                value: 0.0,
                expected: ">= 1",
            });
        }
        Ok(())
    }
}

/// ICP from one starting motion.
pub fn align_from(
    source: &[[f64; 3]],
    target: &IcpTarget,
    start: RigidMotion,
    params: &IcpParams,
) -> Result<Alignment, IcpError> {
    params.check()?;
    if source.is_empty() {
        return Err(IcpError::NoPoints);
    }
    let normals = match params.variant {
        IcpVariant::PointToPoint => None,
        IcpVariant::PointToPlane => Some(target.normals().ok_or(IcpError::MissingNormals)?),
    };
    let mut motion = start;
    let mut previous = f64::INFINITY;
    let mut moved = vec![[0.0; 3]; source.len()];
    let mut matches: Vec<(usize, f64)> = vec![(0, 0.0); source.len()];
    let mut converged = false;
    let mut iterations = 0;
    let mut error = f64::INFINITY;
    while iterations < params.max_iterations {
        iterations += 1;
        for (i, &p) in source.iter().enumerate() {
            moved[i] = motion.apply(p);
            matches[i] = target.closest(moved[i]);
        }
        // The error being minimised: over the kept (untrimmed) correspondences.
        let kept = kept_correspondences(&matches, params.trim);
        error = kept.iter().map(|&i| matches[i].1).sum::<f64>() / kept.len() as f64;
        if previous.is_finite()
            && previous - error <= params.tolerance * previous.max(f64::MIN_POSITIVE)
        {
            converged = true;
            break;
        }
        previous = error;
        let step = match normals {
            None => {
                let from: Vec<[f64; 3]> = kept.iter().map(|&i| moved[i]).collect();
                let to: Vec<[f64; 3]> = kept
                    .iter()
                    .map(|&i| target.points()[matches[i].0])
                    .collect();
                best_rigid_motion(&from, &to, None)
            }
            Some(normals) => point_to_plane_step(&kept, &moved, &matches, target.points(), normals),
        };
        motion = step.after(&motion);
    }
    Ok(Alignment {
        motion,
        mean_squared_error: error,
        iterations,
        converged,
        start: 0,
        n_starts: 1,
    })
}

/// The indices of the correspondences kept after trimming the worst share.
fn kept_correspondences(matches: &[(usize, f64)], trim: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..matches.len()).collect();
    if trim > 0.0 {
        order.sort_by(|&a, &b| matches[a].1.total_cmp(&matches[b].1).then(a.cmp(&b)));
        let keep = ((1.0 - trim) * matches.len() as f64).ceil().max(3.0) as usize;
        order.truncate(keep.min(matches.len()));
    }
    order
}

/// One Gauss–Newton step of point-to-plane ICP: the small rotation `r` and translation `t`
/// minimising `sum ((p + r × p + t - q) · n)^2`, applied as an exact rotation.
fn point_to_plane_step(
    kept: &[usize],
    moved: &[[f64; 3]],
    matches: &[(usize, f64)],
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
) -> RigidMotion {
    let mut a = [[0.0; 6]; 6];
    let mut b = [0.0; 6];
    for &i in kept {
        let (p, j) = (moved[i], matches[i].0);
        let (q, n) = (points[j], normals[j]);
        let c = vec3::cross(p, n);
        let row = [c[0], c[1], c[2], n[0], n[1], n[2]];
        let residual = vec3::dot(vec3::sub(p, q), n);
        for r in 0..6 {
            for s in 0..6 {
                a[r][s] += row[r] * row[s];
            }
            b[r] -= row[r] * residual;
        }
    }
    let Some(x) = solve_6(a, b) else {
        return RigidMotion::IDENTITY;
    };
    let r = [x[0], x[1], x[2]];
    let angle = vec3::norm(r);
    let rotation = if angle > 0.0 {
        let axis = vec3::scale(r, 1.0 / angle);
        let half = 0.5 * angle;
        RigidMotion::from_quaternion([
            half.cos(),
            axis[0] * half.sin(),
            axis[1] * half.sin(),
            axis[2] * half.sin(),
        ])
    } else {
        RigidMotion::IDENTITY
    };
    RigidMotion {
        rotation: rotation.rotation,
        translation: [x[3], x[4], x[5]],
    }
}

/// Solves a 6×6 system by Gaussian elimination with partial pivoting; `None` if singular.
#[allow(clippy::needless_range_loop)] // row operations read clearest with indices
fn solve_6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    for col in 0..6 {
        let pivot = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            for k in col..6 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for row in (0..6).rev() {
        let sum: f64 = (row + 1..6).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - sum) / a[row][row];
    }
    Some(x)
}

/// The starting motions: the four proper rotations that map the source's principal axes onto
/// the target's (axis signs with an even number of flips), then random rotations about the
/// centroids; or the identity alone.
fn starts(source: &[[f64; 3]], target: &IcpTarget, params: &IcpParams) -> Vec<RigidMotion> {
    let (source_centroid, source_axes) = principal_frame(source);
    let about_centroids = |rotation: [[f64; 3]; 3]| {
        let r = RigidMotion {
            rotation,
            translation: [0.0; 3],
        };
        RigidMotion {
            rotation,
            translation: vec3::sub(target.centroid(), r.rotate(source_centroid)),
        }
    };
    let mut motions = Vec::new();
    if params.principal_axes {
        let t = target.axes();
        for signs in [
            [1.0, 1.0, 1.0],
            [1.0, -1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, 1.0],
        ] {
            // R = Tᵀ diag(signs) S, taking source axis k to signs[k] × target axis k.
            let mut rotation = [[0.0; 3]; 3];
            for (i, row) in rotation.iter_mut().enumerate() {
                for (j, cell) in row.iter_mut().enumerate() {
                    *cell = (0..3).map(|k| t[k][i] * signs[k] * source_axes[k][j]).sum();
                }
            }
            motions.push(about_centroids(rotation));
        }
    } else {
        motions.push(RigidMotion::IDENTITY);
    }
    let mut rng = SplitMix64::new(params.seed);
    for _ in 0..params.extra_rotations {
        let q = [rng.normal(), rng.normal(), rng.normal(), rng.normal()];
        motions.push(about_centroids(RigidMotion::from_quaternion(q).rotation));
    }
    motions
}

/// ICP from every start; the alignment with the smallest error wins (ties: the first). Each
/// start first runs `screen_iterations` iterations; only the best of them then runs on to
/// convergence (with `screen_iterations = 0`, every start runs to convergence).
pub fn align(
    source: &[[f64; 3]],
    target: &IcpTarget,
    params: &IcpParams,
) -> Result<Alignment, IcpError> {
    params.check()?;
    if source.is_empty() {
        return Err(IcpError::NoPoints);
    }
    let starts = starts(source, target, params);
    let screening = IcpParams {
        max_iterations: if params.screen_iterations == 0 {
            params.max_iterations
        } else {
            params.screen_iterations.min(params.max_iterations)
        },
        ..params.clone()
    };
    let mut best: Option<Alignment> = None;
    for (k, start) in starts.iter().enumerate() {
        let mut a = align_from(source, target, *start, &screening)?;
        a.start = k;
        if best.is_none_or(|b| a.mean_squared_error < b.mean_squared_error) {
            best = Some(a);
        }
    }
    let mut best = best.expect("at least one start");
    if !best.converged && screening.max_iterations < params.max_iterations {
        let rest = IcpParams {
            max_iterations: params.max_iterations - screening.max_iterations,
            ..params.clone()
        };
        let more = align_from(source, target, best.motion, &rest)?;
        best = Alignment {
            iterations: best.iterations + more.iterations,
            start: best.start,
            ..more
        };
    }
    best.n_starts = starts.len();
    Ok(best)
}

/// Distances from the moved source points to their closest target points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtrinsicDistances {
    /// Mean squared closest-point distance (the ICP criterion), in squared units.
    pub mean_squared: f64,
    /// Root of `mean_squared`, in units.
    pub rms: f64,
    /// The largest closest-point distance: the non-symmetric Hausdorff distance of eq. 6
    /// from the source to the target, in units.
    pub hausdorff: f64,
    /// The root mean square over the closest `1 − trim` share of points, in units.
    pub trimmed_rms: f64,
}

/// The distances from `source` (moved by `motion`) to `target`; `trim` as in [`IcpParams`].
pub fn extrinsic_distances(
    source: &[[f64; 3]],
    motion: &RigidMotion,
    target: &IcpTarget,
    trim: f64,
) -> ExtrinsicDistances {
    let mut squared: Vec<f64> = source
        .iter()
        .map(|&p| target.closest(motion.apply(p)).1)
        .collect();
    squared.sort_by(f64::total_cmp);
    let n = squared.len().max(1) as f64;
    let mean_squared = squared.iter().sum::<f64>() / n;
    let keep = (((1.0 - trim.clamp(0.0, 0.99)) * squared.len() as f64).ceil() as usize)
        .clamp(1, squared.len().max(1));
    let trimmed = squared.iter().take(keep).sum::<f64>() / keep as f64;
    ExtrinsicDistances {
        mean_squared,
        rms: mean_squared.sqrt(),
        hausdorff: squared.last().copied().unwrap_or(0.0).sqrt(),
        trimmed_rms: trimmed.sqrt(),
    }
}
