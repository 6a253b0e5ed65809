//! Sample meshes (farthest-point samples with the triangles of their Voronoi dual) on spheres
//! and on every TOSCA class, and sample distance matrices.

use std::collections::{BTreeMap, BTreeSet};

use geodesic::{
    Connectivity, Dijkstra, DistanceSolver, FastMarching, FirstSample, NO_SAMPLE, SampleMesh, Stop,
    sample_distance_matrix,
};
use mesh::primitives::icosphere;
use mesh::{Mesh, RepairOptions, read_mesh};

/// The checks every sample mesh must pass, whatever its input: exactly the asked samples, a
/// cell for every vertex, the graph holding every triangle edge, and a topology report that
/// agrees with a recount.
fn check_invariants(full: &Mesh, samples: &SampleMesh, n: usize) {
    assert_eq!(samples.n_samples(), n);
    assert_eq!(samples.positions.len(), n);
    assert_eq!(samples.nearest_sample.len(), full.n_vertices());
    for (k, &s) in samples.samples.iter().enumerate() {
        assert_eq!(
            samples.positions[k],
            full.position(s),
            "sample {k} sits on its full-mesh vertex {s}"
        );
    }
    let distinct: BTreeSet<usize> = samples.samples.iter().copied().collect();
    assert_eq!(distinct.len(), n, "samples are distinct vertices");
    for (k, &s) in samples.samples.iter().enumerate() {
        assert_eq!(
            samples.nearest_sample[s], k as u32,
            "a sample is in its own cell"
        );
        assert_eq!(samples.distance_to_samples[s], 0.0);
    }
    assert!(samples.nearest_sample.iter().all(|&c| c != NO_SAMPLE));
    let radius = samples
        .distance_to_samples
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert_eq!(samples.covering_radius, radius);
    let graph: BTreeSet<[u32; 2]> = samples.edges.iter().copied().collect();
    let mut undirected: BTreeMap<[u32; 2], usize> = BTreeMap::new();
    for t in &samples.triangles {
        for i in 0..3 {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            *undirected.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
    }
    for e in undirected.keys() {
        assert!(graph.contains(e), "triangle edge {e:?} is in the graph");
    }
    let topology = samples.topology;
    let boundary = undirected.values().filter(|&&c| c == 1).count();
    assert_eq!(topology.boundary_edges, boundary);
    assert_eq!(
        topology.euler_characteristic,
        n as i64 - undirected.len() as i64 + samples.triangles.len() as i64
    );
}

#[test]
fn icosphere_samples_make_a_closed_sphere() {
    let sphere = icosphere(4, 1.0);
    for n in [1000, 100, 12] {
        let samples = SampleMesh::new(
            &sphere,
            &FastMarching::new(&sphere),
            n,
            FirstSample::Vertex(0),
        );
        check_invariants(&sphere, &samples, n);
        let t = samples.topology;
        assert_eq!(t.connectivity, Connectivity::Collapsed, "{n}: {t:?}");
        assert!(t.is_closed_manifold(), "{n}: {t:?}");
        assert_eq!(t.euler_characteristic, 2, "{n}: {t:?}");
        assert_eq!(t.misoriented_edges, 0, "{n}: {t:?}");
        assert_eq!(t.graph_components, 1);
        assert_eq!(samples.triangles.len(), 2 * n - 4);
        let mesh = samples.to_mesh().unwrap();
        // Outward orientation, as the icosphere's.
        let volume = mesh.signed_volume();
        assert!(volume > 0.0, "{n}: volume {volume}");
    }
}

/// How many undirected edges two triangles run along in the same direction.
fn misoriented_edges(mesh: &Mesh) -> usize {
    let mut directed = BTreeMap::new();
    for t in mesh.triangles() {
        for i in 0..3 {
            *directed.entry((t[i], t[(i + 1) % 3])).or_insert(0usize) += 1;
        }
    }
    directed.values().filter(|&&c| c > 1).count()
}

#[test]
fn tosca_sample_meshes_are_manifolds_of_the_input_topology() {
    // The first pose of each class. Several TOSCA files have holes (cat, dog, gorilla, david,
    // michael, victoria) and two are not consistently oriented (david0, michael0): the sample
    // mesh keeps the holes it can and caps those smaller than the sample spacing, which adds
    // one to the Euler characteristic per cap; its orientation is as consistent as the input's.
    let names = [
        "cat0",
        "centaur0",
        "david0",
        "dog0",
        "gorilla1",
        "horse0",
        "michael0",
        "victoria0",
        "wolf0",
    ];
    for name in names {
        let Some(path) = testdata::tosca("tosca_sample_meshes", name) else {
            return;
        };
        let (full, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
        let solver = FastMarching::new(&full);
        let closed = full.edge_counts().n_boundary == 0;
        for n in [1000, 100] {
            let samples = SampleMesh::new(&full, &solver, n, FirstSample::Vertex(0));
            check_invariants(&full, &samples, n);
            let t = samples.topology;
            assert_eq!(t.connectivity, Connectivity::Collapsed, "{name} {n}: {t:?}");
            assert!(t.is_manifold(), "{name} {n}: {t:?}");
            assert_eq!(t.graph_components, 1, "{name} {n}");
            assert_eq!(
                t.euler_characteristic,
                full.euler_characteristic() + t.capped_holes as i64,
                "{name} {n}: {t:?}"
            );
            if closed {
                assert!(t.is_closed_manifold(), "{name} {n}: {t:?}");
                assert_eq!(t.euler_characteristic, 2, "{name} {n}");
            }
            if misoriented_edges(&full) == 0 {
                assert_eq!(t.misoriented_edges, 0, "{name} {n}: {t:?}");
            }
        }
    }
}

#[test]
fn sample_distance_matrices_are_symmetric_rows_of_distance_fields() {
    let sphere = icosphere(4, 1.0);
    let fast = FastMarching::new(&sphere);
    let dijkstra = Dijkstra::new(&sphere);
    let samples = SampleMesh::new(&sphere, &fast, 50, FirstSample::Vertex(3)).samples;
    for (solver, tolerance) in [
        (&fast as &dyn DistanceSolver, 0.02),
        (&dijkstra as &dyn DistanceSolver, 1e-12),
    ] {
        let matrix = sample_distance_matrix(solver, &samples);
        assert_eq!(matrix.n_samples(), 50);
        assert!(
            matrix.max_relative_asymmetry <= tolerance,
            "{}",
            matrix.max_relative_asymmetry
        );
        for i in 0..50 {
            assert_eq!(matrix.get(i, i), 0.0);
            let field = solver.distances(&[samples[i]], &Stop::NEVER);
            for j in 0..50 {
                assert_eq!(matrix.get(i, j), matrix.get(j, i));
                let raw = field[samples[j]];
                assert!(
                    (matrix.get(i, j) - raw).abs() <= tolerance * raw,
                    "({i}, {j}): {} vs {raw}",
                    matrix.get(i, j)
                );
            }
            assert_eq!(matrix.row(i).len(), 50);
        }
    }
}

#[test]
fn distances_between_components_are_infinite() {
    // Two spheres apart: samples only ever fall on the first sample's component.
    let a = icosphere(2, 1.0);
    let mut positions = a.positions().to_vec();
    positions.extend(a.positions().iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    let offset = a.n_vertices() as u32;
    let mut triangles = a.triangles().to_vec();
    triangles.extend(a.triangles().iter().map(|t| t.map(|x| x + offset)));
    let two = Mesh::new(positions, triangles).unwrap();
    let solver = FastMarching::new(&two);
    let matrix = sample_distance_matrix(&solver, &[0, 1, offset as usize]);
    assert!(matrix.get(0, 2).is_infinite() && matrix.get(2, 1).is_infinite());
    assert!(matrix.get(0, 1).is_finite());
    let samples = SampleMesh::new(&two, &solver, 20, FirstSample::Vertex(0));
    assert!(samples.samples.iter().all(|&s| s < offset as usize));
    assert!(
        samples.nearest_sample[offset as usize..]
            .iter()
            .all(|&c| c == NO_SAMPLE)
    );
}

#[test]
fn a_fin_outside_the_manifold_core_still_gets_a_cell() {
    // A sphere with a fin: one triangle on an edge that already has two, to a new vertex. The
    // manifold core leaves the fin out, so its tip is joined to the rest only outside the core.
    let sphere = icosphere(2, 1.0);
    let [a, b, _] = sphere.triangles()[0];
    let (pa, pb) = (sphere.position(a as usize), sphere.position(b as usize));
    let mut positions = sphere.positions().to_vec();
    positions.push(mesh::vec3::scale(mesh::vec3::add(pa, pb), 0.52));
    let tip = (positions.len() - 1) as u32;
    let mut triangles = sphere.triangles().to_vec();
    triangles.push([a, b, tip]);
    let finned = Mesh::new(positions, triangles).unwrap();
    let solver = FastMarching::new(&finned);
    let samples = SampleMesh::new(&finned, &solver, 40, FirstSample::Vertex(0));
    assert_eq!(samples.n_samples(), 40);
    assert_eq!(
        samples.topology.left_out_triangles, 1,
        "{:?}",
        samples.topology
    );
    assert!(samples.nearest_sample.iter().all(|&c| c != NO_SAMPLE));
    assert_eq!(samples.topology.graph_components, 1);
}
