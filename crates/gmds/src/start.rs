//! Starts from intrinsic information only: the extremities of the two shapes matched by an
//! exhaustive, pruned search, then every probe point placed from the matched extremities.
//!
//! The first farthest-point samples of a surface are its extremities (tips of limbs, tail,
//! head), in any pose. The probe's first `n_extremities` (farthest-point order from its point
//! of largest eccentricity) are assigned injectively to the model's first `n_model_extremities`
//! by a depth-first search that keeps the `n_searched` assignments of least cost (branches
//! whose partial cost exceeds the worst kept are cut). The cost is the stress among the
//! extremities plus, weighted by `histogram_weight`, each extremity's distribution cost
//! ([`distribution_cost`]: its sorted distances to all probe points against the quantiles of its
//! image's distances to all model samples). The stress among six points ties the permutations
//! of four legs; the distributions tell a leg's tip from a tail's or a nose's.
//!
//! If the search keeps more than `n_assignments`, each kept assignment's first `n_prefix` probe
//! points are placed in sequence (below), and the `n_assignments` of least stress among those
//! points go on. With the search's cost alone choosing the 32, dog1 → dog2 ended in a wrong
//! basin; a few points near the tips already tell how each limb is turned, and placing 15
//! points costs about 2% of placing 100 (the cost grows with the square of the points placed).
//! Each assignment that goes on places the other probe points, by [`Placement`]: each at the
//! model sample whose distances to the assigned extremities best match the point's own
//! (geodesic "coordinates" in the extremities), or one by one in farthest-point order, each at
//! the sample of least stress against all placed before it (near points decide how a limb is
//! turned, which distances to far tips barely tell). Placements are scored by the stress of all
//! points: this ranks starts by the whole shape, not by a handful of long distances between
//! extremities, which near-isometric poses distort as much as a wrong limb does. Mirror-image
//! assignments score alike and are both kept.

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

/// The first `count` extremities of a shape of distance matrix `d`: farthest-point order from
/// its point of largest eccentricity (how [`crate::embed`] picks the probe's).
pub fn extremities(d: ArrayView2<f64>, count: usize) -> Vec<usize> {
    farthest_order(
        d.nrows(),
        count,
        most_eccentric(d, |_| true),
        |a, b| d[[a, b]],
        |_| true,
    )
}

impl Model {
    /// The model's first `count` extremities among the samples in a triangle (those the
    /// search may assign the probe's to).
    pub fn extremities(&self, count: usize) -> Vec<usize> {
        let d = self.distances();
        farthest_order(
            self.n_vertices(),
            count,
            most_eccentric(d, |v| self.is_in_triangle(v)),
            |a, b| d[[a, b]],
            |v| self.is_in_triangle(v),
        )
    }
}

/// What the search is asked for.
pub(crate) struct StartSearch<'a> {
    /// The probe's extremities.
    pub(crate) probe: &'a [usize],
    /// The model's extremities.
    pub(crate) model: &'a [usize],
    /// Assignments the search keeps.
    pub(crate) n_searched: usize,
    /// Placements returned.
    pub(crate) n_starts: usize,
    /// Assignments placed in full: if the search keeps more, the best by the stress of their
    /// first `n_prefix` points placed in sequence.
    pub(crate) n_placed: usize,
    /// Probe points placed in sequence to rank the kept assignments.
    pub(crate) n_prefix: usize,
    /// Weight of each assigned extremity's distribution cost ([`distribution_cost`], halved: a
    /// point's row counts each pair once of the two times the stress does) in the search's
    /// cost (0: the stress among the extremities alone).
    pub(crate) histogram_weight: f64,
    /// How the probe's points are placed from an assignment.
    pub(crate) placement: Placement,
    /// Placed points (besides the extremities) that sequential placement fits each point
    /// against: its nearest in the probe (0: all).
    pub(crate) n_anchors: usize,
    /// The probe's points in farthest-point order from its first extremity (the order of
    /// sequential placement).
    pub(crate) sequence: &'a [usize],
}

/// How a start places the probe's points from an assignment of its extremities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Placement {
    /// Each point at the sample whose distances to the assigned extremities best match its
    /// own (the first search's rule).
    Extremities,
    /// One by one in farthest-point order, each at the sample of least stress against all
    /// placed before it: near points decide how a limb is turned, which distances to the
    /// far extremities barely tell.
    #[default]
    Sequential,
    /// Both: `n_starts` of each.
    Both,
}

impl Placement {
    /// The name in configs.
    pub fn name(self) -> &'static str {
        match self {
            Self::Extremities => "extremities",
            Self::Sequential => "sequential",
            Self::Both => "both",
        }
    }

    /// Parses [`Placement::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Extremities, Self::Sequential, Self::Both]
            .into_iter()
            .find(|p| p.name() == name)
    }
}

/// Up to `n_starts` placements of every probe point on model samples (`result[k][i]`: the
/// sample of probe point i) of each kind asked for, best first within each kind, with their
/// stress.
pub(crate) fn starts<'a>(
    model: &'a Model,
    fit: Fit<'a>,
    search: &StartSearch<'a>,
) -> Vec<(f64, Vec<usize>)> {
    let mut assignments = match_extremities(model, fit, search);
    let n = fit.target.nrows();
    let mut placer = Placer {
        model,
        fit,
        search,
        costs: vec![0.0; model.n_vertices()],
    };
    if assignments.len() > search.n_placed {
        // Ranked by their first points placed in sequence: a handful of points per limb tell
        // how it is turned, at a small share of a full placement's cost.
        let mut placed = vec![0usize; n];
        let mut ranked: Vec<(f64, Vec<usize>)> = assignments
            .into_iter()
            .map(|(_, assignment)| {
                let prefix =
                    placer.in_sequence(&assignment, &mut placed, search.n_prefix, f64::INFINITY);
                // Without a limit no placement is abandoned.
                let stress = prefix.map_or(f64::INFINITY, |prefix| {
                    subset_stress(model, fit, &placed, &prefix)
                });
                (stress, assignment)
            })
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        ranked.truncate(search.n_placed);
        assignments = ranked;
    }
    let kinds = [Placement::Extremities, Placement::Sequential]
        .into_iter()
        .filter(|&kind| search.placement == kind || search.placement == Placement::Both);
    let mut all = Vec::new();
    for kind in kinds {
        let mut placements: Vec<(f64, Vec<usize>)> = Vec::with_capacity(assignments.len());
        for (_, assignment) in &assignments {
            // A sequential placement whose stress among the points placed so far passes that
            // of the `n_starts` best kept so far (with a margin far above the rounding of
            // either sum) could not be kept: it is abandoned, and the starts are the same.
            let limit = match kind {
                Placement::Sequential => {
                    kept_bound(&placements, &all, search.n_starts) * (1.0 + 1e-9)
                }
                _ => f64::INFINITY,
            };
            let mut placed = vec![0usize; n];
            if placer.place(kind, assignment, &mut placed, limit) {
                placements.push((sample_stress(model, fit, &placed), placed));
            }
        }
        placements.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        placements.dedup_by(|a, b| a.1 == b.1);
        placements.retain(|p| !all.iter().any(|q: &(f64, Vec<usize>)| q.1 == p.1));
        placements.truncate(search.n_starts);
        all.extend(placements);
    }
    all
}

/// The stress a placement must stay below to be among the `n_starts` best of `placements`
/// that are distinct and not in `kept` (as [`starts`] keeps them); infinite while fewer.
fn kept_bound(
    placements: &[(f64, Vec<usize>)],
    kept: &[(f64, Vec<usize>)],
    n_starts: usize,
) -> f64 {
    let mut candidates: Vec<&(f64, Vec<usize>)> = placements
        .iter()
        .filter(|p| !kept.iter().any(|q| q.1 == p.1))
        .collect();
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    candidates.dedup_by(|a, b| a.1 == b.1);
    match n_starts.checked_sub(1).and_then(|k| candidates.get(k)) {
        Some(p) => p.0,
        None => f64::INFINITY,
    }
}

/// What the placement rules share: the problem, the search's settings, and a cost per sample
/// as scratch.
struct Placer<'a, 's> {
    model: &'a Model,
    fit: Fit<'a>,
    search: &'s StartSearch<'a>,
    costs: Vec<f64>,
}

/// The stress of probe points placed on samples (exact distances, no interpolation).
fn sample_stress(model: &Model, fit: Fit, placed: &[usize]) -> f64 {
    let all: Vec<usize> = (0..placed.len()).collect();
    subset_stress(model, fit, placed, &all)
}

/// Sets `costs` to zero at samples in a triangle and to infinity elsewhere.
fn clear_costs(model: &Model, costs: &mut [f64]) {
    for (v, c) in costs.iter_mut().enumerate() {
        *c = if model.is_in_triangle(v) {
            0.0
        } else {
            f64::INFINITY
        };
    }
}

/// Adds to each sample's cost the stress of the pair (i, j) if probe point i were there and j
/// at sample `at`.
fn add_pair_costs(model: &Model, fit: Fit, i: usize, j: usize, at: usize, costs: &mut [f64]) {
    let (delta, w) = (fit.target[[i, j]], fit.weight[[i, j]]);
    for (c, &dv) in costs.iter_mut().zip(model.distance_row(at)) {
        *c += w * fit.cost.of(dv - delta);
    }
}

/// The sample of least cost.
fn least(costs: &[f64]) -> usize {
    (0..costs.len())
        .min_by(|&a, &b| costs[a].total_cmp(&costs[b]))
        .expect("samples")
}

/// Probe point i's distances to the other probe points with their weights, sorted: one side of
/// [`distribution_cost`].
fn sorted_probe_row(fit: Fit, i: usize) -> Vec<(f64, f64)> {
    let mut own: Vec<(f64, f64)> = (0..fit.target.nrows())
        .filter(|&j| j != i)
        .map(|j| (fit.target[[i, j]], fit.weight[[i, j]]))
        .collect();
    own.sort_by(|a, b| a.0.total_cmp(&b.0));
    own
}

/// Sample v's distances to the other samples in a triangle, sorted: the other side.
fn sorted_model_row(model: &Model, v: usize) -> Vec<f64> {
    let mut row: Vec<f64> = (0..model.n_vertices())
        .filter(|&u| u != v && model.is_in_triangle(u))
        .map(|u| model.distances()[[v, u]])
        .collect();
    row.sort_by(f64::total_cmp);
    row
}

/// The distribution cost of a probe point at a sample, from their sorted rows: the point's
/// distances to the other probe points against the same quantiles of the sample's distances to
/// all samples (the least-cost pairing of the two distributions). It is what the point's share
/// of the stress would be at least if the other points' images were spread over the model as
/// its samples are, which the images of farthest-point samples under a near-isometry nearly
/// are; tips of legs, tails and heads differ in it where the few distances among extremities
/// do not.
fn distribution_cost(cost: Cost, own: &[(f64, f64)], row: &[f64]) -> f64 {
    let k = own.len() as f64;
    own.iter()
        .enumerate()
        .map(|(q, &(delta, w))| {
            let at = ((q as f64 + 0.5) / k * row.len() as f64) as usize;
            w * cost.of(row[at.min(row.len() - 1)] - delta)
        })
        .sum()
}

/// The stress among the probe points `which` placed on samples (exact distances).
fn subset_stress(model: &Model, fit: Fit, placed: &[usize], which: &[usize]) -> f64 {
    let d = model.distances();
    let mut stress = 0.0;
    for (a, &i) in which.iter().enumerate() {
        for &j in &which[a + 1..] {
            let r = d[[placed[i], placed[j]]] - fit.target[[i, j]];
            stress += fit.weight[[i, j]] * fit.cost.of(r);
        }
    }
    stress
}

impl Placer<'_, '_> {
    /// Sets `placed` (the sample of each probe point) from an assignment of the extremities by
    /// the rule `kind` (one of the two); `false` if a sequential placement was abandoned at
    /// `limit` (see [`Placer::in_sequence`]).
    fn place(
        &mut self,
        kind: Placement,
        assignment: &[usize],
        placed: &mut [usize],
        limit: f64,
    ) -> bool {
        if kind == Placement::Extremities {
            self.by_extremities(assignment, placed);
            true
        } else {
            self.in_sequence(assignment, placed, usize::MAX, limit)
                .is_some()
        }
    }

    /// Places the extremities where `assignment` puts them and every other probe point at the
    /// sample whose distances to them best match its own.
    fn by_extremities(&mut self, assignment: &[usize], placed: &mut [usize]) {
        let (model, fit, search) = (self.model, self.fit, self.search);
        for (i, slot) in placed.iter_mut().enumerate() {
            if let Some(k) = search.probe.iter().position(|&p| p == i) {
                *slot = assignment[k];
                continue;
            }
            clear_costs(model, &mut self.costs);
            for (&p, &a) in search.probe.iter().zip(assignment) {
                add_pair_costs(model, fit, i, p, a, &mut self.costs);
            }
            *slot = least(&self.costs);
        }
    }

    /// Places the first `count` probe points (all with `usize::MAX`) in `search.sequence`
    /// order: the extremities first, where `assignment` puts them, then every other point at
    /// the sample of least stress against all points placed before it. Returns the points in
    /// the order placed; the other entries of `placed` are left as they were. `None` as soon
    /// as the stress of the pairs placed so far (among the extremities, then each point's
    /// cost where it went: a part of the stress of the points placed, so never above it)
    /// passes `limit`.
    fn in_sequence(
        &mut self,
        assignment: &[usize],
        placed: &mut [usize],
        count: usize,
        limit: f64,
    ) -> Option<Vec<usize>> {
        let (model, fit, search) = (self.model, self.fit, self.search);
        let n_ext = search.probe.len();
        let mut done: Vec<usize> = Vec::with_capacity(placed.len());
        for (&p, &a) in search.probe.iter().zip(assignment) {
            placed[p] = a;
            done.push(p);
        }
        let mut near: Vec<usize> = Vec::new();
        let mut stress_so_far = subset_stress(model, fit, placed, &done);
        for &i in search.sequence {
            if done.len() >= count {
                break;
            }
            if done.contains(&i) {
                continue;
            }
            near.clear();
            near.extend_from_slice(&done[n_ext..]);
            if search.n_anchors > 0 && near.len() > search.n_anchors {
                near.select_nth_unstable_by(search.n_anchors, |&a, &b| {
                    fit.target[[i, a]].total_cmp(&fit.target[[i, b]])
                });
                near.truncate(search.n_anchors);
            }
            clear_costs(model, &mut self.costs);
            for &j in done[..n_ext].iter().chain(&near) {
                add_pair_costs(model, fit, i, j, placed[j], &mut self.costs);
            }
            placed[i] = least(&self.costs);
            done.push(i);
            stress_so_far += self.costs[placed[i]];
            if stress_so_far > limit {
                return None;
            }
        }
        Some(done)
    }
}

/// The `n_searched` injective assignments of the probe's extremities to model samples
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
        unary: Vec<Vec<f64>>,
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
                let mut c = cost + self.unary[level][k];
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
        keep: search.n_searched,
        kept: Vec::new(),
        assignment: Vec::new(),
        used: vec![false; search.model.len()],
        unary: unary_costs(model, fit, search),
    };
    dfs.go(0.0);
    dfs.kept
}

/// Each probe extremity's weighted distribution cost at each model extremity (`[level][k]`),
/// every row sorted once; zero without the cost.
fn unary_costs(model: &Model, fit: Fit, search: &StartSearch) -> Vec<Vec<f64>> {
    if search.histogram_weight == 0.0 {
        return vec![vec![0.0; search.model.len()]; search.probe.len()];
    }
    let rows: Vec<Vec<f64>> = search
        .model
        .iter()
        .map(|&v| sorted_model_row(model, v))
        .collect();
    search
        .probe
        .iter()
        .map(|&i| {
            let own = sorted_probe_row(fit, i);
            rows.iter()
                .map(|row| search.histogram_weight * 0.5 * distribution_cost(fit.cost, &own, row))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mesh::SplitMix64;
    use ndarray::Array2;

    #[test]
    fn the_distribution_cost_vanishes_at_a_points_own_place_only() {
        // A bumpy grid with straight-line distances, and the whole of it as the probe.
        let model = crate::model::bumpy_grid(6, &mut SplitMix64::new(5));
        let d = model.distances();
        let weight = Array2::from_elem(d.dim(), 1.0);
        let fit = Fit {
            target: d,
            weight: weight.view(),
            cost: Cost { p: 2.0, scale: 1.0 },
        };
        let corner = 0;
        let centre = (0..d.nrows())
            .min_by(|&a, &b| d.row(a).sum().total_cmp(&d.row(b).sum()))
            .unwrap();
        let at = |i: usize, v: usize| {
            distribution_cost(
                fit.cost,
                &sorted_probe_row(fit, i),
                &sorted_model_row(&model, v),
            )
        };
        for i in 0..d.nrows() {
            assert!(at(i, i).abs() < 1e-12, "point {i}");
        }
        // A corner's distances are nothing like the centre's.
        assert!(at(corner, centre) > 1e-3);
        assert!(at(centre, corner) > 1e-3);
    }

    /// Abandoning a sequential placement once its partial stress passes the `n_starts` best
    /// leaves the starts as placing every assignment in full gives them (the slow oracle),
    /// on probes that are the model's own distances disturbed at random.
    #[test]
    fn abandoned_placements_change_no_start() {
        let mut rng = SplitMix64::new(21);
        let mut abandoned = 0;
        for trial in 0..12 {
            let model = crate::model::bumpy_grid(6, &mut rng);
            let d = model.distances();
            let n = d.nrows();
            let noise = 0.2 * (trial % 4) as f64;
            let mut target = d.to_owned();
            for i in 0..n {
                for j in 0..i {
                    let x = d[[i, j]] * (1.0 + noise * (rng.next_f64() - 0.5));
                    target[[i, j]] = x;
                    target[[j, i]] = x;
                }
            }
            let weight = Array2::from_elem(d.dim(), 1.0);
            let fit = Fit {
                target: target.view(),
                weight: weight.view(),
                cost: Cost { p: 2.0, scale: 1.0 },
            };
            let extremities = [0, 5, 30, 35];
            let sequence = farthest_order(n, n, 0, |a, b| target[[a, b]], |_| true);
            let search = StartSearch {
                probe: &extremities,
                model: &extremities,
                n_searched: 24,
                n_starts: 1 + trial % 3,
                n_placed: 24,
                n_prefix: 8,
                histogram_weight: 0.0,
                placement: Placement::Sequential,
                n_anchors: 0,
                sequence: &sequence,
            };
            let found = starts(&model, fit, &search);
            let mut placer = Placer {
                model: &model,
                fit,
                search: &search,
                costs: vec![0.0; n],
            };
            let mut oracle: Vec<(f64, Vec<usize>)> = match_extremities(&model, fit, &search)
                .iter()
                .map(|(_, assignment)| {
                    let mut placed = vec![0; n];
                    placer.in_sequence(assignment, &mut placed, usize::MAX, f64::INFINITY);
                    (sample_stress(&model, fit, &placed), placed)
                })
                .collect();
            oracle.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
            // Only a placement above the kept ones' bound is abandoned; one that is not is
            // placed as in full.
            let bound = kept_bound(&oracle, &[], search.n_starts);
            for (stress, placed) in &oracle {
                let assignment: Vec<usize> = extremities.iter().map(|&p| placed[p]).collect();
                let mut again = vec![0; n];
                let limit = bound * (1.0 + 1e-9);
                let whole = placer.in_sequence(&assignment, &mut again, usize::MAX, limit);
                match whole {
                    Some(_) => assert_eq!(&again, placed, "trial {trial}"),
                    None => {
                        assert!(*stress > bound, "trial {trial}");
                        abandoned += 1;
                    }
                }
            }
            oracle.dedup_by(|a, b| a.1 == b.1);
            oracle.truncate(search.n_starts);
            assert_eq!(found, oracle, "trial {trial}");
        }
        assert!(abandoned > 0, "no placement was above its bound");
    }
}
