//! Distances measured on the sample mesh itself (the paper's discretisation) against great
//! circles on a sphere, against Dijkstra on the same sample graph, and across a welded bridge.

#![allow(clippy::print_stderr)]

use geodesic::{
    FastMarching, FirstSample, GeodesicMethod, SampleMesh, sample_distance_matrix,
    sample_mesh_distances,
};
use mesh::primitives::icosphere;
use mesh::{Mesh, vec3};

/// Mean and largest relative error of `d` against the great-circle distances between the
/// samples of a unit sphere.
fn great_circle_errors(samples: &SampleMesh, d: &ndarray::Array2<f64>) -> (f64, f64) {
    let n = samples.n_samples();
    let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
    for i in 0..n {
        for j in i + 1..n {
            let (p, q) = (samples.positions[i], samples.positions[j]);
            let exact = vec3::dot(p, q).clamp(-1.0, 1.0).acos();
            let error = (d[(i, j)] - exact).abs() / exact;
            sum += error;
            worst = worst.max(error);
            count += 1;
        }
    }
    (sum / count as f64, worst)
}

#[test]
fn on_a_sphere_the_sample_mesh_is_an_inscribed_polyhedron() {
    let sphere = icosphere(4, 1.0);
    let solver = FastMarching::new(&sphere);
    let samples = SampleMesh::new(&sphere, &solver, 300, FirstSample::Vertex(0));
    let on_mesh = sample_mesh_distances(&samples, GeodesicMethod::FastMarching).unwrap();
    let d = &on_mesh.values;
    for i in 0..300 {
        assert_eq!(d[(i, i)], 0.0);
        for j in 0..300 {
            assert_eq!(d[(i, j)], d[(j, i)], "symmetric to the bit");
        }
    }
    let (mean, worst) = great_circle_errors(&samples, d);
    // Chords and flat triangles inside the sphere: shorter than great circles, by about the
    // squared edge length (edges of about 0.2 here, against 0.06 on the full icosphere).
    let shorter = (0..300)
        .flat_map(|i| (i + 1..300).map(move |j| (i, j)))
        .filter(|&(i, j)| d[(i, j)] < vec3::dot(samples.positions[i], samples.positions[j]).acos())
        .count();
    assert!(
        shorter as f64 > 0.95 * (300.0 * 299.0 / 2.0),
        "{shorter} shorter"
    );
    assert!(mean < 0.02 && worst < 0.06, "mean {mean}, worst {worst}");
    // The full surface is the finer polyhedron, so its distances are nearer the truth: the
    // reason tisim measures them there by default.
    let on_surface = sample_distance_matrix(&solver, &samples.samples);
    let (surface_mean, _) = great_circle_errors(&samples, &on_surface.values);
    eprintln!(
        "mean relative error against great circles: sample mesh {mean:.4}, full surface {surface_mean:.4}"
    );
    assert!(surface_mean < mean / 2.0, "{surface_mean} against {mean}");
    // Dijkstra's paths follow the same triangulation's edges: never shorter than its
    // geodesics (fast marching's small error apart).
    let dijkstra = sample_mesh_distances(&samples, GeodesicMethod::Dijkstra).unwrap();
    for i in 0..300 {
        for j in i + 1..300 {
            assert!(
                dijkstra.values[(i, j)] >= d[(i, j)] * (1.0 - 1e-3),
                "({i}, {j})"
            );
        }
    }
    let (dijkstra_mean, _) = great_circle_errors(&samples, &dijkstra.values);
    assert!(dijkstra_mean > mean, "{dijkstra_mean} against {mean}");
}

/// Two unit spheres 2.2 apart along x, joined by one triangle on an edge of the first that
/// reaches a vertex of the second: a weld whose bridge the sample mesh's triangles leave out.
fn bridged_spheres() -> (Mesh, [usize; 2]) {
    let a = icosphere(3, 1.0);
    let n = a.n_vertices();
    let right = |m: &Mesh| {
        (0..m.n_vertices())
            .max_by(|&u, &v| m.position(u)[0].total_cmp(&m.position(v)[0]))
            .unwrap()
    };
    let tip = right(&a);
    let edge = a
        .triangles()
        .iter()
        .find(|t| t.contains(&(tip as u32)))
        .map(|t| [t[0], t[1], t[2]])
        .unwrap();
    let mut positions = a.positions().to_vec();
    positions.extend(a.positions().iter().map(|p| [p[0] + 2.2, p[1], p[2]]));
    let far_left = (0..n)
        .min_by(|&u, &v| a.position(u)[0].total_cmp(&a.position(v)[0]))
        .unwrap();
    let mut triangles = a.triangles().to_vec();
    triangles.extend(a.triangles().iter().map(|t| t.map(|x| x + n as u32)));
    let (u, v) = if edge[0] == tip as u32 {
        (edge[0], edge[1])
    } else {
        (edge[1], edge[0])
    };
    triangles.push([u, v, (far_left + n) as u32]);
    (
        Mesh::new(positions, triangles).unwrap(),
        [tip, far_left + n],
    )
}

#[test]
fn paths_cross_a_weld_that_the_triangles_leave_out() {
    let (welded, [tip, _]) = bridged_spheres();
    let solver = FastMarching::new(&welded);
    let samples = SampleMesh::new(&welded, &solver, 200, FirstSample::Vertex(tip));
    assert!(
        samples.topology.left_out_triangles >= 1,
        "{:?}",
        samples.topology
    );
    let n_left = samples.positions.iter().filter(|p| p[0] < 1.1).count();
    assert!(
        n_left > 50 && n_left < 150,
        "{n_left} samples on the first sphere"
    );
    // Paths along the edges of a triangulation are up to 2/√3 longer than on its faces (across
    // equilateral triangles); fast marching's own error is far below the sampling's.
    for (method, stretch) in [
        (GeodesicMethod::FastMarching, 0.0),
        (GeodesicMethod::Dijkstra, 2.0 / 3f64.sqrt() - 1.0),
    ] {
        let d = sample_mesh_distances(&samples, method).unwrap().values;
        let on_surface = sample_distance_matrix(&solver, &samples.samples).values;
        // Every pair is joined, and a pair on two spheres is at least the gap's length apart
        // and within the sampling's error of the path on the full surface: the sample graph
        // crosses the weld between the samples of the two cells it joins, a detour of at most
        // a covering radius on either side.
        for i in 0..200 {
            for j in 0..200 {
                assert!(d[(i, j)].is_finite(), "{method:?} ({i}, {j})");
                let across = (samples.positions[i][0] < 1.1) != (samples.positions[j][0] < 1.1);
                if across {
                    assert!(d[(i, j)] >= 0.2, "{method:?} ({i}, {j}): {}", d[(i, j)]);
                    let error = (d[(i, j)] - on_surface[(i, j)]).abs();
                    assert!(
                        error <= 2.0 * samples.covering_radius + stretch * on_surface[(i, j)],
                        "{method:?} ({i}, {j}): {error} (covering radius {})",
                        samples.covering_radius
                    );
                }
            }
        }
    }
}

#[test]
fn a_sample_mesh_in_two_pieces_is_an_error() {
    let (welded, [tip, _]) = bridged_spheres();
    let solver = FastMarching::new(&welded);
    let mut samples = SampleMesh::new(&welded, &solver, 200, FirstSample::Vertex(tip));
    // Without the bridge's edges, nothing joins the two spheres.
    let left: Vec<bool> = samples.positions.iter().map(|p| p[0] < 1.1).collect();
    samples
        .edges
        .retain(|e| left[e[0] as usize] == left[e[1] as usize]);
    for method in [GeodesicMethod::FastMarching, GeodesicMethod::Dijkstra] {
        let error = sample_mesh_distances(&samples, method).unwrap_err();
        let unreachable = left.iter().filter(|&&l| l != left[0]).count();
        assert_eq!(
            error.to_string(),
            format!(
                "{unreachable} of the sample mesh's 200 samples cannot be reached from its first along its triangles and edges"
            )
        );
    }
}
