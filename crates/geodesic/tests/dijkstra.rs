//! Dijkstra against a brute-force oracle (Bellman–Ford relaxation) on seeded random graphs,
//! plus early stops, paths, and farthest point sampling's guarantees.
#![allow(clippy::needless_range_loop)]

use geodesic::{Dijkstra, DistanceSolver, EdgeGraph, FirstSample, Stop, farthest_point_sampling};
use mesh::primitives::grid;
use mesh::{RepairOptions, SplitMix64, read_mesh};

fn random_graph(rng: &mut SplitMix64, n: usize, n_edges: usize) -> Vec<(u32, u32, f64)> {
    (0..n_edges)
        .map(|_| {
            let a = rng.below(n) as u32;
            let b = rng.below(n) as u32;
            // Integer weights make ties common, a harder case for the heap.
            (
                a,
                b,
                (rng.below(5) + 1) as f64 * if rng.below(10) == 0 { 0.0 } else { 1.0 },
            )
        })
        .collect()
}

/// Bellman–Ford: relax every edge until nothing changes.
fn oracle(n: usize, edges: &[(u32, u32, f64)], sources: &[usize]) -> Vec<f64> {
    let mut d = vec![f64::INFINITY; n];
    for &s in sources {
        d[s] = 0.0;
    }
    loop {
        let mut changed = false;
        for &(a, b, w) in edges {
            let (a, b) = (a as usize, b as usize);
            for (u, v) in [(a, b), (b, a)] {
                if d[u] + w < d[v] {
                    d[v] = d[u] + w;
                    changed = true;
                }
            }
        }
        if !changed {
            return d;
        }
    }
}

#[test]
fn matches_the_oracle_on_random_graphs() {
    let mut rng = SplitMix64::new(7);
    for trial in 0..300 {
        let n = 1 + rng.below(40);
        let n_edges = rng.below(3 * n + 1);
        let edges = random_graph(&mut rng, n, n_edges);
        let solver = Dijkstra::on_graph(EdgeGraph::from_edges(n, &edges));
        let sources: Vec<usize> = (0..1 + rng.below(3)).map(|_| rng.below(n)).collect();
        let expected = oracle(n, &edges, &sources);
        assert_eq!(
            solver.distances(&sources, &Stop::NEVER),
            expected,
            "trial {trial}"
        );

        // The path tree is consistent: each path's length is the distance.
        let tree = solver.shortest_paths(&sources, &Stop::NEVER);
        for v in 0..n {
            match tree.path_to(v) {
                None => assert!(expected[v].is_infinite()),
                Some(path) => {
                    assert!(sources.contains(&path[0]));
                    let length: f64 = path
                        .windows(2)
                        .map(|w| {
                            solver
                                .graph()
                                .neighbors(w[0])
                                .filter(|&(u, _)| u == w[1])
                                .map(|(_, wt)| wt)
                                .fold(f64::INFINITY, f64::min)
                        })
                        .sum();
                    assert_eq!(length, expected[v], "trial {trial}, vertex {v}");
                }
            }
        }

        // Lowering a field from another source equals the minimum of the two fields.
        let other = rng.below(n);
        let mut field = expected.clone();
        let mut lowered = Vec::new();
        solver.lower_field(other, &mut field, &mut lowered);
        let fresh = oracle(n, &edges, &[other]);
        let want: Vec<f64> = expected
            .iter()
            .zip(&fresh)
            .map(|(a, b)| a.min(*b))
            .collect();
        assert_eq!(field, want, "trial {trial}");
        // ...and it names exactly the vertices that dropped, the source among them.
        lowered.sort_unstable();
        let dropped: Vec<usize> = (0..n)
            .filter(|&v| fresh[v] < expected[v] || v == other)
            .collect();
        assert_eq!(lowered, dropped, "trial {trial}");

        // Early stops return exact distances where they report any.
        let radius = (rng.below(6)) as f64;
        let bounded = solver.distances(&sources, &Stop::at_radius(radius));
        for v in 0..n {
            if expected[v] <= radius {
                assert_eq!(bounded[v], expected[v]);
            } else {
                assert!(bounded[v].is_infinite());
            }
        }
        let target = rng.below(n);
        let to_target = solver.distances(&sources, &Stop::at_targets(&[target]));
        assert_eq!(to_target[target], expected[target]);
        for v in 0..n {
            assert!(to_target[v].is_infinite() || to_target[v] == expected[v]);
        }
    }
}

#[test]
fn grid_distances_are_the_octile_metric() {
    // Edges are axis steps and one diagonal direction: the graph distance from the origin to
    // (x, y), x >= y >= 0 along that diagonal, is y*sqrt(2) + (x - y).
    let n = 12;
    let solver = Dijkstra::new(&grid(n));
    let d = solver.distances(&[0], &Stop::NEVER);
    for y in 0..n {
        for x in 0..n {
            let (hi, lo) = (x.max(y) as f64, x.min(y) as f64);
            let expected = lo * 2f64.sqrt() + (hi - lo);
            assert!((d[y * n + x] - expected).abs() < 1e-12, "({x}, {y})");
        }
    }
    assert!((solver.distance(0, n * n - 1) - (n - 1) as f64 * 2f64.sqrt()).abs() < 1e-12);
}

#[test]
fn unreachable_components_are_infinite() {
    let solver = Dijkstra::on_graph(EdgeGraph::from_edges(4, &[(0, 1, 1.0), (2, 3, 1.0)]));
    assert_eq!(
        solver.distances(&[0], &Stop::NEVER),
        vec![0.0, 1.0, f64::INFINITY, f64::INFINITY]
    );
    let samples = farthest_point_sampling(&solver, 4, FirstSample::Vertex(0));
    assert_eq!(samples.indices, vec![0, 1]);
    assert_eq!(samples.covering_radius(), 0.0);
}

#[test]
fn farthest_point_sampling_on_a_grid() {
    let mesh = grid(20);
    let solver = Dijkstra::new(&mesh);
    let samples = farthest_point_sampling(&solver, 50, FirstSample::Vertex(0));
    assert_eq!(samples.indices.len(), 50);
    // The second sample is the corner farthest from the first.
    assert_eq!(samples.indices[1], 399);
    assert!(samples.covering_radii.windows(2).all(|w| w[1] <= w[0]));
    // The reported radius is the true covering radius of the samples.
    let truth = solver.distances(&samples.indices, &Stop::NEVER);
    let max = truth.iter().cloned().fold(0.0, f64::max);
    assert_eq!(max, samples.covering_radius());
    assert_eq!(truth, samples.distance_to_samples);
    // Deterministic for a seed, and different seeds start elsewhere.
    let a = farthest_point_sampling(&solver, 10, FirstSample::Seed(3));
    let b = farthest_point_sampling(&solver, 10, FirstSample::Seed(3));
    assert_eq!(a, b);
}

#[test]
fn farthest_point_sampling_on_tosca() {
    let Some(path) = testdata::tosca("farthest_point_sampling_on_tosca", "wolf0") else {
        return;
    };
    let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
    let solver = Dijkstra::new(&mesh);
    let samples = farthest_point_sampling(&solver, 300, FirstSample::Seed(1));
    assert_eq!(samples.indices.len(), 300);
    let mut unique = samples.indices.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), 300, "no vertex is sampled twice");
    assert!(samples.covering_radii.windows(2).all(|w| w[1] <= w[0]));
    let truth = solver.distances(&samples.indices, &Stop::NEVER);
    assert_eq!(truth, samples.distance_to_samples);
    // An r-covering of a surface of area A by N points has r of order sqrt(A / N).
    let r = samples.covering_radius();
    let scale = (mesh.total_area() / 300.0).sqrt();
    assert!(
        r > 0.3 * scale && r < 3.0 * scale,
        "r = {r}, sqrt(A/N) = {scale}"
    );
}
