//! Starts from intrinsic information only: the extremities of the two shapes matched by an
//! exhaustive, pruned search, then every probe point placed by its distances to the matched
//! extremities.
//!
//! The first farthest-point samples of a surface are its extremities (tips of limbs, tail,
//! head), in any pose. The probe's first `n_extremities` (farthest-point order from its point
//! of largest eccentricity) are assigned injectively to the model's first `n_model_extremities`
//! by a depth-first search that keeps the `n_assignments` assignments of least stress among the
//! extremities (branches whose partial stress exceeds the worst kept are cut). Each kept
//! assignment places every probe point at the model sample whose distances to the assigned
//! extremities best match the point's own (geodesic "coordinates" in the extremities), and is
//! scored by the stress of all points. This ranks starts by the whole shape, not by a handful
//! of long distances between extremities, which near-isometric poses distort as much as a
//! wrong limb does. Mirror-image assignments score alike and are both kept.

use ndarray::ArrayView2;

use crate::model::Model;

/// Residual costs and weights of the stress (shared with the solver).
#[derive(Clone, Copy)]
pub(crate) struct Fit<'a> {
    /// The probe's distances.
    pub(crate) target: ArrayView2<'a, f64>,
    /// `w_ij`.
    pub(crate) weight: ArrayView2<'a, f64>,
    /// `|r|^p`.
    pub(crate) cost: Cost,
}

/// The cost of a residual: `|r|^p`, computed as `s² |r / s|^p` with s the probe's diameter so
/// that large p neither overflows nor underflows.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cost {
    pub(crate) p: f64,
    pub(crate) scale: f64,
}

impl Cost {
    #[inline]
    pub(crate) fn of(self, r: f64) -> f64 {
        if self.p == 2.0 {
            r * r
        } else {
            self.scale * self.scale * (r / self.scale).abs().powf(self.p)
        }
    }
}

/// Points in farthest-point order from `first` under `distance` (coarse to fine): `count` of
/// the `n` points, each the farthest from those before it.
pub(crate) fn farthest_order(
    n: usize,
    count: usize,
    first: usize,
    distance: impl Fn(usize, usize) -> f64,
    allowed: impl Fn(usize) -> bool,
) -> Vec<usize> {
    let mut order = vec![first];
    let mut gap: Vec<f64> = (0..n)
        .map(|i| if allowed(i) { distance(first, i) } else { -1.0 })
        .collect();
    gap[first] = -1.0;
    while order.len() < count.min(n) {
        let (next, &g) = gap
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .expect("points left");
        if g < 0.0 {
            break;
        }
        order.push(next);
        for (i, g) in gap.iter_mut().enumerate() {
            if *g >= 0.0 {
                *g = g.min(distance(next, i));
            }
        }
        gap[next] = -1.0;
    }
    order
}

/// The point of largest eccentricity (sum of distances), where farthest orders start.
pub(crate) fn most_eccentric(d: ArrayView2<f64>, allowed: impl Fn(usize) -> bool) -> usize {
    (0..d.nrows())
        .filter(|&i| allowed(i))
        .max_by(|&a, &b| d.row(a).sum().total_cmp(&d.row(b).sum()).then(b.cmp(&a)))
        .expect("a point")
}

/// What the search is asked for.
pub(crate) struct StartSearch<'a> {
    /// The probe's extremities.
    pub(crate) probe: &'a [usize],
    /// The model's extremities.
    pub(crate) model: &'a [usize],
    /// Assignments kept.
    pub(crate) n_assignments: usize,
    /// Placements returned.
    pub(crate) n_starts: usize,
}

/// Up to `n_starts` placements of every probe point on model samples (`result[k][i]`: the
/// sample of probe point i), best first, with their stress.
pub(crate) fn starts<'a>(
    model: &'a Model,
    fit: Fit<'a>,
    search: &StartSearch<'a>,
) -> Vec<(f64, Vec<usize>)> {
    let assignments = match_extremities(model, fit, search);
    let d = model.distances();
    let n = fit.target.nrows();
    let m = model.n_vertices();
    let mut placements: Vec<(f64, Vec<usize>)> = assignments
        .iter()
        .map(|(_, assignment)| {
            let mut costs = vec![0.0; m];
            let mut placed = vec![0usize; n];
            for (i, slot) in placed.iter_mut().enumerate() {
                if let Some(k) = search.probe.iter().position(|&p| p == i) {
                    *slot = assignment[k];
                    continue;
                }
                for (c, v) in costs.iter_mut().zip(0..m) {
                    *c = if model.is_in_triangle(v) {
                        0.0
                    } else {
                        f64::INFINITY
                    };
                }
                for (&p, &a) in search.probe.iter().zip(assignment) {
                    let (delta, w) = (fit.target[[i, p]], fit.weight[[i, p]]);
                    for (c, &dv) in costs.iter_mut().zip(d.row(a)) {
                        *c += w * fit.cost.of(dv - delta);
                    }
                }
                *slot = (0..m)
                    .min_by(|&a, &b| costs[a].total_cmp(&costs[b]))
                    .expect("samples");
            }
            let mut stress = 0.0;
            for i in 0..n {
                for j in i + 1..n {
                    let r = d[[placed[i], placed[j]]] - fit.target[[i, j]];
                    stress += fit.weight[[i, j]] * fit.cost.of(r);
                }
            }
            (stress, placed)
        })
        .collect();
    placements.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    placements.dedup_by(|a, b| a.1 == b.1);
    placements.truncate(search.n_starts);
    placements
}

/// The `n_assignments` injective assignments of the probe's extremities to model samples
/// among the model's extremities with the least stress among the extremities, best first.
fn match_extremities<'a>(
    model: &'a Model,
    fit: Fit<'a>,
    search: &StartSearch<'a>,
) -> Vec<(f64, Vec<usize>)> {
    struct Dfs<'a> {
        d: ArrayView2<'a, f64>,
        fit: Fit<'a>,
        probe: &'a [usize],
        model: &'a [usize],
        keep: usize,
        kept: Vec<(f64, Vec<usize>)>,
        assignment: Vec<usize>,
        used: Vec<bool>,
    }
    impl Dfs<'_> {
        fn bound(&self) -> f64 {
            if self.kept.len() < self.keep {
                f64::INFINITY
            } else {
                self.kept.last().expect("kept").0
            }
        }
        fn go(&mut self, cost: f64) {
            let level = self.assignment.len();
            if level == self.probe.len() {
                let entry = (cost, self.assignment.clone());
                let at = self.kept.partition_point(|k| k.0 <= cost);
                self.kept.insert(at, entry);
                self.kept.truncate(self.keep);
                return;
            }
            let i = self.probe[level];
            for k in 0..self.model.len() {
                if self.used[k] {
                    continue;
                }
                let v = self.model[k];
                let mut c = cost;
                for (l, &a) in self.assignment.iter().enumerate() {
                    let j = self.probe[l];
                    let r = self.d[[v, a]] - self.fit.target[[i, j]];
                    c += self.fit.weight[[i, j]] * self.fit.cost.of(r);
                }
                if c < self.bound() {
                    self.used[k] = true;
                    self.assignment.push(v);
                    self.go(c);
                    self.assignment.pop();
                    self.used[k] = false;
                }
            }
        }
    }
    let mut dfs = Dfs {
        d: model.distances(),
        fit,
        probe: search.probe,
        model: search.model,
        keep: search.n_assignments,
        kept: Vec::new(),
        assignment: Vec::new(),
        used: vec![false; search.model.len()],
    };
    dfs.go(0.0);
    dfs.kept
}
