//! ROC curves and the equal error rate, as in section 5.2 of Bronstein, Bronstein and Kimmel
//! (2009): the distance matrix is thresholded; pairs closer than the threshold are accepted as
//! the same object.
//!
//! Definitions used here, over the pairs `i < j` (the diagonal is excluded; the matrix is read
//! above the diagonal, so symmetrise asymmetric matrices first):
//! - at threshold `t`, a pair is *accepted* when `d(i, j) <= t`;
//! - FAR(t) = accepted different-class pairs / all different-class pairs;
//! - FRR(t) = rejected same-class pairs / all same-class pairs.
//!
//! The curve has one point per distinct distance value (ties enter together), plus the point
//! (FAR 0, FRR 1) below the smallest value. The EER is where FAR = FRR on the polyline through
//! these points, found by linear interpolation between the two points that bracket the crossing.
//! The AUC is the area under (FAR, 1 − FRR) by the trapezoid rule on the same points, which
//! equals P(same-class distance < different-class distance) with ties counted as one half.

use crate::error::EvalError;
use crate::matrix::DistanceMatrix;

/// One point of a ROC curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RocPoint {
    /// The threshold (`-inf` for the first point).
    pub threshold: f64,
    /// False acceptance rate at it, in [0, 1].
    pub far: f64,
    /// False rejection rate at it, in [0, 1].
    pub frr: f64,
}

/// A ROC curve with its summary numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct RocCurve {
    /// Points by increasing threshold: FAR rises from 0 to 1, FRR falls from 1 to 0.
    pub points: Vec<RocPoint>,
    /// The equal error rate, in [0, 1].
    pub eer: f64,
    /// The threshold at the EER (interpolated like the rates).
    pub eer_threshold: f64,
    /// Area under the (FAR, 1 − FRR) curve, in [0, 1]; 1 is perfect.
    pub auc: f64,
    /// Same-class pairs.
    pub n_same: usize,
    /// Different-class pairs.
    pub n_different: usize,
}

/// The ROC curve of a distance matrix.
pub fn roc_curve(matrix: &DistanceMatrix) -> Result<RocCurve, EvalError> {
    let n = matrix.len();
    let mut pairs: Vec<(f64, bool)> = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in i + 1..n {
            pairs.push((matrix.get(i, j), matrix.same_class(i, j)));
        }
    }
    let n_same = pairs.iter().filter(|p| p.1).count();
    let n_different = pairs.len() - n_same;
    if n_same == 0 || n_different == 0 {
        return Err(EvalError::DegenerateLabels {
            same: n_same,
            different: n_different,
        });
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));

    let mut points = vec![RocPoint {
        threshold: f64::NEG_INFINITY,
        far: 0.0,
        frr: 1.0,
    }];
    let (mut accepted_same, mut accepted_different) = (0usize, 0usize);
    for group in pairs.chunk_by(|a, b| a.0 == b.0) {
        for &(_, same) in group {
            if same {
                accepted_same += 1;
            } else {
                accepted_different += 1;
            }
        }
        points.push(RocPoint {
            threshold: group[0].0,
            far: accepted_different as f64 / n_different as f64,
            frr: 1.0 - accepted_same as f64 / n_same as f64,
        });
    }

    // The first point with FAR >= FRR; the one before it has FAR < FRR (the first point does).
    let k = points
        .iter()
        .position(|p| p.far >= p.frr)
        .expect("the last point has FRR 0");
    let (a, b) = (points[k - 1], points[k]);
    let gap_before = a.frr - a.far;
    let s = gap_before / (gap_before + (b.far - b.frr));
    let eer = a.far + s * (b.far - a.far);
    let eer_threshold = if a.threshold.is_finite() {
        a.threshold + s * (b.threshold - a.threshold)
    } else {
        b.threshold
    };
    let auc = points
        .windows(2)
        .map(|w| (w[1].far - w[0].far) * (2.0 - w[0].frr - w[1].frr) / 2.0)
        .sum();
    Ok(RocCurve {
        points,
        eer,
        eer_threshold,
        auc,
        n_same,
        n_different,
    })
}
