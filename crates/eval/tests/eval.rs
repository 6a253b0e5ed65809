//! ROC/EER on hand-computed matrices (ties included), retrieval scores, MDS exactness.

use eval::{DistanceMatrix, Symmetrization, classical_mds, retrieval_scores, roc_curve};
use mesh::SplitMix64;
use ndarray::{Array2, array};

/// A matrix from its upper triangle (row by row), symmetric, with the given classes.
fn matrix(classes: &[&str], upper: &[f64]) -> DistanceMatrix {
    let n = classes.len();
    let mut values = Array2::zeros((n, n));
    let mut k = 0;
    for i in 0..n {
        for j in i + 1..n {
            values[[i, j]] = upper[k];
            values[[j, i]] = upper[k];
            k += 1;
        }
    }
    assert_eq!(k, upper.len());
    DistanceMatrix::new(
        (0..n).map(|i| format!("s{i}")).collect(),
        classes.iter().map(|c| c.to_string()).collect(),
        vec![false; n],
        values,
    )
    .unwrap()
}

#[test]
fn perfect_separation_has_zero_eer_and_unit_auc() {
    // Classes a a b b: same-class pairs (0,1), (2,3) at 1; different-class pairs at 5.
    let m = matrix(&["a", "a", "b", "b"], &[1.0, 5.0, 5.0, 5.0, 5.0, 1.0]);
    let roc = roc_curve(&m).unwrap();
    assert_eq!((roc.n_same, roc.n_different), (2, 4));
    assert_eq!(roc.eer, 0.0);
    assert_eq!(roc.auc, 1.0);
    assert_eq!(roc.points.len(), 3);
    let nn = retrieval_scores(&m);
    assert_eq!(
        (nn.nearest_neighbor, nn.first_tier, nn.second_tier, nn.dcg),
        (1.0, 1.0, 1.0, 1.0)
    );
}

#[test]
fn hand_computed_eer_with_interpolation() {
    // Pairs (i<j): (0,1)=1 same, (0,2)=2 diff, (0,3)=4 diff, (1,2)=3 diff, (1,3)=5 diff, (2,3)=6 same.
    // Thresholds: 1: FAR 0, FRR 1/2. 2: FAR 1/4, FRR 1/2. 3: FAR 2/4, FRR 1/2 -> FAR >= FRR.
    // Crossing between t=2 (0.25, 0.5) and t=3 (0.5, 0.5): s = 0.25 / 0.25 = 1 -> EER 0.5.
    let m = matrix(&["a", "a", "b", "b"], &[1.0, 2.0, 4.0, 3.0, 5.0, 6.0]);
    let roc = roc_curve(&m).unwrap();
    assert!((roc.eer - 0.5).abs() < 1e-12, "{}", roc.eer);
    assert!((roc.eer_threshold - 3.0).abs() < 1e-12);
    // AUC = P(same < diff): pair (0,1)=1 beats all 4 diffs, pair (2,3)=6 beats none -> 4/8.
    assert!((roc.auc - 0.5).abs() < 1e-12, "{}", roc.auc);

    // A crossing strictly inside a segment: same pairs at 1 and 3, diff pairs at 2 and 4,4,4.
    // t=1: (0, 1/2); t=2: (1/4, 1/2); t=3: (1/4, 0) -> crossing between t=2 and t=3:
    // gap before 0.25, after 0.25 -> s = 0.5, EER = 0.25, threshold 2.5.
    let m = matrix(&["a", "a", "b", "b"], &[1.0, 2.0, 4.0, 4.0, 4.0, 3.0]);
    let roc = roc_curve(&m).unwrap();
    assert!((roc.eer - 0.25).abs() < 1e-12, "{}", roc.eer);
    assert!((roc.eer_threshold - 2.5).abs() < 1e-12);
}

#[test]
fn ties_enter_together() {
    // All pairs at the same distance: one step from (0, 1) to (1, 0); EER 0.5, AUC 0.5.
    let m = matrix(&["a", "a", "b", "b"], &[2.0; 6]);
    let roc = roc_curve(&m).unwrap();
    assert_eq!(roc.points.len(), 2);
    assert!((roc.eer - 0.5).abs() < 1e-12);
    assert!((roc.auc - 0.5).abs() < 1e-12);
    // A tie between a same and a different pair counts one half in the AUC.
    let m = matrix(&["a", "a", "b"], &[1.0, 1.0, 3.0]);
    let roc = roc_curve(&m).unwrap();
    assert!((roc.auc - 0.75).abs() < 1e-12, "{}", roc.auc);
}

#[test]
fn auc_matches_pair_counting_and_eer_is_on_the_curve() {
    let mut rng = SplitMix64::new(11);
    for _ in 0..50 {
        let n = 4 + rng.below(12);
        let classes: Vec<String> = (0..n).map(|i| format!("c{}", i % 3)).collect();
        let refs: Vec<&str> = classes.iter().map(|s| s.as_str()).collect();
        let upper: Vec<f64> = (0..n * (n - 1) / 2).map(|_| rng.below(6) as f64).collect();
        let m = matrix(&refs, &upper);
        let roc = roc_curve(&m).unwrap();
        let (mut wins, mut total) = (0.0, 0.0);
        for i in 0..n {
            for j in i + 1..n {
                for k in 0..n {
                    for l in k + 1..n {
                        if m.same_class(i, j) && !m.same_class(k, l) {
                            total += 1.0;
                            let (s, d) = (m.get(i, j), m.get(k, l));
                            wins += if s < d {
                                1.0
                            } else if s == d {
                                0.5
                            } else {
                                0.0
                            };
                        }
                    }
                }
            }
        }
        assert!((roc.auc - wins / total).abs() < 1e-12);
        assert!(
            roc.points
                .windows(2)
                .all(|w| w[1].far >= w[0].far && w[1].frr <= w[0].frr)
        );
        // The point (EER, EER) lies on a segment of the polyline: on the segment from a
        // point with FAR < FRR to the next, at the parameter where the two rates meet.
        let on_curve = roc.points.windows(2).any(|w| {
            let (a, b) = (w[0], w[1]);
            let (gap_a, gap_b) = (a.frr - a.far, b.frr - b.far);
            if !(gap_a > 0.0 && gap_b <= 0.0) {
                return false;
            }
            let s = gap_a / (gap_a - gap_b);
            let far = a.far + s * (b.far - a.far);
            let frr = a.frr + s * (b.frr - a.frr);
            (far - roc.eer).abs() < 1e-12 && (frr - roc.eer).abs() < 1e-12
        });
        assert!(on_curve, "EER {} is not where FAR = FRR", roc.eer);
        // And no threshold does better on both rates at once.
        assert!(
            roc.points
                .iter()
                .all(|p| p.far.max(p.frr) >= roc.eer - 1e-12),
            "a point has both rates below the EER {}",
            roc.eer
        );
    }
}

#[test]
fn degenerate_labels_are_an_error() {
    let m = matrix(&["a", "a", "a"], &[1.0, 2.0, 3.0]);
    assert!(roc_curve(&m).is_err());
}

#[test]
fn retrieval_by_hand() {
    // Classes a a b; from s0: s2 (1) then s1 (2) -> NN miss, FT 0, ST 1, DCG 1/log2(2) = 1.
    let m = matrix(&["a", "a", "b"], &[2.0, 1.0, 3.0]);
    let r = retrieval_scores(&m);
    assert_eq!(r.n_queries, 2, "s2 is alone in its class");
    // s1: s0 (2) then s2 (3) -> hit.
    assert!((r.nearest_neighbor - 0.5).abs() < 1e-12);
    assert!((r.first_tier - 0.5).abs() < 1e-12);
    assert!((r.second_tier - 1.0).abs() < 1e-12);
    assert!((r.dcg - 1.0).abs() < 1e-12);

    // Classes a a b b: from s0 the order is s2 (1), s3 (2), s1 (3): the hit is at rank 3,
    // DCG 1/log2(3). The other three queries find their partner first.
    let m = matrix(&["a", "a", "b", "b"], &[3.0, 1.0, 2.0, 5.0, 5.0, 0.5]);
    let r = retrieval_scores(&m);
    assert_eq!(r.n_queries, 4);
    assert!((r.nearest_neighbor - 0.75).abs() < 1e-12);
    assert!((r.first_tier - 0.75).abs() < 1e-12);
    assert!(
        (r.second_tier - 0.75).abs() < 1e-12,
        "s0's partner is 3rd, beyond 2C = 2"
    );
    assert!((r.dcg - (3.0 + 1.0 / 3f64.log2()) / 4.0).abs() < 1e-12);
}

#[test]
fn symmetrization_policies() {
    let m = DistanceMatrix::new(
        vec!["x".into(), "y".into()],
        vec!["a".into(), "b".into()],
        vec![false, true],
        array![[0.0, 1.0], [3.0, 0.0]],
    )
    .unwrap();
    assert_eq!(m.asymmetry(), 2.0);
    assert_eq!(m.symmetrized(Symmetrization::Max).get(0, 1), 3.0);
    assert_eq!(m.symmetrized(Symmetrization::Mean).get(1, 0), 2.0);
    assert_eq!(m.symmetrized(Symmetrization::Min).get(1, 0), 1.0);
    assert!(
        DistanceMatrix::new(
            vec!["x".into()],
            vec!["a".into()],
            vec![false],
            array![[f64::NAN]]
        )
        .is_err()
    );
    assert!(DistanceMatrix::new(vec!["x".into()], vec![], vec![false], array![[0.0]]).is_err());
    assert!(
        DistanceMatrix::new(
            vec!["x".into()],
            vec!["a".into()],
            vec![false],
            Array2::zeros((1, 2))
        )
        .is_err()
    );
}

#[test]
fn mds_reproduces_a_euclidean_point_set() {
    let mut rng = SplitMix64::new(5);
    let n = 30;
    // Points in 3-D, embedded back into 3-D: all distances are reproduced.
    let points: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.normal() * 3.0, rng.normal(), rng.normal() * 0.5])
        .collect();
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let values = Array2::from_shape_fn((n, n), |(i, j)| dist(&points[i], &points[j]));
    let m = DistanceMatrix::new(
        (0..n).map(|i| i.to_string()).collect(),
        vec!["a".into(); n],
        vec![false; n],
        values,
    )
    .unwrap();
    let embedding = classical_mds(&m, 3).unwrap();
    for i in 0..n {
        for j in 0..n {
            let d = dist(&embedding.coordinates[i], &embedding.coordinates[j]);
            assert!(
                (d - m.get(i, j)).abs() < 1e-9 * (1.0 + m.get(i, j)),
                "({i}, {j})"
            );
        }
    }
    assert!((embedding.explained - 1.0).abs() < 1e-9);
    assert!(embedding.eigenvalues.windows(2).all(|w| w[0] >= w[1]));
    // Two dimensions keep less than all of the variance.
    let flat = classical_mds(&m, 2).unwrap();
    assert!(flat.explained < 1.0 && flat.explained > 0.5);
}
