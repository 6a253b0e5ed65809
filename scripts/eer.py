"""The equal error rate as crates/eval/src/roc.rs computes it, for the scripts that read
results folders (standard library only)."""
import math


def eer(pairs):
    """(EER, threshold) of (distance, same-class) pairs, as crates/eval/src/roc.rs."""
    pairs = sorted(pairs)
    n_same = sum(1 for _, s in pairs if s)
    n_diff = len(pairs) - n_same
    points = [(-math.inf, 0.0, 1.0)]
    acc_same = acc_diff = 0
    i = 0
    while i < len(pairs):
        j = i
        while j < len(pairs) and pairs[j][0] == pairs[i][0]:
            acc_same += pairs[j][1]
            acc_diff += not pairs[j][1]
            j += 1
        points.append((pairs[i][0], acc_diff / n_diff, 1 - acc_same / n_same))
        i = j
    k = next(k for k, p in enumerate(points) if p[1] >= p[2])
    (ta, fa_a, fr_a), (tb, fa_b, fr_b) = points[k - 1], points[k]
    s = (fr_a - fa_a) / ((fr_a - fa_a) + (fa_b - fr_b))
    threshold = ta + s * (tb - ta) if math.isfinite(ta) else tb
    return 100 * (fa_a + s * (fa_b - fa_a)), threshold
