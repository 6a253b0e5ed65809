//! Geometry and repairs on small meshes with known answers, and write/read round trips.

use mesh::io::{parse_off, write_obj, write_off};
use mesh::{
    ComponentPolicy, Location, Mesh, RepairOptions, ScaleNormalization, build_mesh, read_mesh,
};

/// The unit cube as 12 triangles, outward normals.
fn cube() -> Mesh {
    let positions = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::new(positions, triangles).unwrap()
}

#[test]
fn cube_geometry() {
    let cube = cube();
    assert!((cube.total_area() - 6.0).abs() < 1e-12);
    let bbox = cube.bounding_box();
    assert_eq!((bbox.min, bbox.max), ([0.0; 3], [1.0; 3]));
    assert!((bbox.diagonal() - 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(cube.edges().len(), 18);
    let counts = cube.edge_counts();
    assert_eq!((counts.n_boundary, counts.n_nonmanifold), (0, 0));
    assert_eq!(cube.euler_characteristic(), 2);
    // Outward normals: each face normal points away from the centre.
    for (f, n) in cube.face_normals().iter().enumerate() {
        let [a, b, c] = cube.triangle_corners(f);
        let centroid: Vec<f64> = (0..3).map(|k| (a[k] + b[k] + c[k]) / 3.0 - 0.5).collect();
        let outward: f64 = (0..3).map(|k| n[k] * centroid[k]).sum();
        assert!(outward > 0.0, "face {f} points inward");
    }
    let adjacency = cube.vertex_adjacency();
    let degrees: usize = (0..8).map(|v| adjacency.of(v).len()).sum();
    assert_eq!(degrees, 2 * 18);
    assert!(adjacency.of(0).windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn orientation_is_counted_and_signed() {
    let cube = cube();
    assert_eq!(cube.edge_counts().n_misoriented, 0);
    assert!((cube.signed_volume() - 1.0).abs() < 1e-12, "outward: +1");
    // Anywhere in space: the volume of a closed mesh does not depend on the origin.
    let moved: Vec<_> = cube
        .positions()
        .iter()
        .map(|p| [p[0] - 3.0, p[1] + 2.0, p[2] + 9.0])
        .collect();
    assert!((cube.with_positions(moved).unwrap().signed_volume() - 1.0).abs() < 1e-9);
    let flip = |t: &[u32; 3]| [t[0], t[2], t[1]];
    let inward = Mesh::new(
        cube.positions().to_vec(),
        cube.triangles().iter().map(flip).collect(),
    )
    .unwrap();
    assert_eq!(inward.edge_counts().n_misoriented, 0);
    assert!((inward.signed_volume() + 1.0).abs() < 1e-12, "inward: -1");
    // One triangle turned over: its three edges each run the same way as their neighbour's.
    let mut one = cube.triangles().to_vec();
    one[0] = flip(&one[0]);
    let counts = Mesh::new(cube.positions().to_vec(), one)
        .unwrap()
        .edge_counts();
    assert_eq!(
        (
            counts.n_edges,
            counts.n_boundary,
            counts.n_nonmanifold,
            counts.n_misoriented
        ),
        (18, 0, 0, 3)
    );
    let sphere = mesh::primitives::icosphere(2, 2.0);
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 8.0;
    assert!(
        (sphere.signed_volume() / exact - 1.0).abs() < 0.05,
        "{}",
        sphere.signed_volume()
    );
}

#[test]
fn normalisation_reaches_unit_area_and_diagonal() {
    let big = cube().scaled(7.5);
    let (unit_area, factor) = big.normalized(ScaleNormalization::UnitArea);
    assert!((unit_area.total_area() - 1.0).abs() < 1e-12);
    assert!((factor - 1.0 / (6.0f64.sqrt() * 7.5)).abs() < 1e-12);
    let (unit_diag, _) = big.normalized(ScaleNormalization::UnitDiagonal);
    assert!((unit_diag.bounding_box().diagonal() - 1.0).abs() < 1e-12);
    assert_eq!(big.normalized(ScaleNormalization::None).0, big);
}

#[test]
fn components_are_sorted_by_size() {
    let cube = cube();
    let mut positions = cube.positions().to_vec();
    positions.extend([[5.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0]]);
    let mut triangles = vec![[8, 9, 10]];
    triangles.extend_from_slice(cube.triangles());
    let two = Mesh::new(positions, triangles).unwrap();
    let components = two.connected_components();
    assert_eq!(components.sizes, vec![8, 3]);
    assert_eq!(components.vertex_component[0], 0);
    assert_eq!(components.vertex_component[9], 1);
}

fn soup_of(text: &str) -> mesh::PolygonSoup {
    parse_off(text, &Location::default()).unwrap()
}

#[test]
fn repairs_are_done_and_counted() {
    // Two triangles sharing an edge through duplicated vertices, a zero-area sliver, a repeat of
    // the first triangle, an unused vertex and a separate small triangle.
    let text = "OFF\n10 6 0\n0 0 0\n1 0 0\n0 1 0\n1 0 0\n0 1 0\n1 1 0\n9 9 9\n5 5 5\n6 5 5\n5 6 5\n\
                3 0 1 2\n3 3 5 4\n3 0 1 3\n3 2 1 0\n3 7 8 9\n3 0 1 5\n";
    let (mesh, report) = build_mesh(
        soup_of(text),
        &RepairOptions::default(),
        &Location::default(),
    )
    .unwrap();
    assert_eq!(report.duplicate_vertices_merged, 2);
    assert_eq!(
        report.degenerate_faces_dropped, 1,
        "0 1 3 collapses to 0 1 1"
    );
    assert_eq!(report.duplicate_faces_dropped, 1, "2 1 0 repeats 0 1 2");
    assert_eq!(
        report.unreferenced_vertices_removed, 1,
        "vertex 6 is unused"
    );
    assert_eq!(report.components_found, 2);
    assert_eq!(mesh.n_vertices(), 7);
    assert_eq!(mesh.n_triangles(), 4);
    assert_eq!(report.vertex_map[3], report.vertex_map[1]);
    assert_eq!(report.vertex_map[6], None);
    assert!(!report.is_clean());
    assert!(report.summary().contains("2 duplicate vertices merged"));

    let keep_largest = RepairOptions {
        components: ComponentPolicy::KeepLargest,
        ..RepairOptions::default()
    };
    let (largest, report) = build_mesh(soup_of(text), &keep_largest, &Location::default()).unwrap();
    assert_eq!(report.components_dropped, 1);
    assert_eq!(largest.n_vertices(), 4);
    assert_eq!(largest.n_triangles(), 3);
    assert_eq!(report.vertex_map[8], None);

    let (raw, report) =
        build_mesh(soup_of(text), &RepairOptions::none(), &Location::default()).unwrap();
    assert!(report.is_clean());
    assert_eq!((raw.n_vertices(), raw.n_triangles()), (10, 6));
}

#[test]
fn a_mesh_of_only_degenerate_faces_is_empty() {
    let text = "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n";
    let err = build_mesh(
        soup_of(text),
        &RepairOptions::default(),
        &Location::file("flat.off"),
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("flat.off: the mesh is empty"),
        "{err}"
    );
}

#[test]
fn invariants_are_checked_at_construction() {
    assert!(Mesh::new(vec![], vec![]).is_err());
    assert!(Mesh::new(vec![[0.0; 3]; 3], vec![]).is_err());
    assert!(Mesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 3]]).is_err());
    assert!(Mesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 1]]).is_err());
    assert!(
        Mesh::new(
            vec![[0.0, f64::NAN, 0.0], [1.0; 3], [2.0; 3]],
            vec![[0, 1, 2]]
        )
        .is_err()
    );
}

#[test]
fn writers_round_trip_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("tisim-mesh-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let positions = cube()
        .positions()
        .iter()
        .map(|p| p.map(|c| c * 0.1 + 1e-9))
        .collect();
    let mesh = cube().with_positions(positions).unwrap();
    for (name, write) in [
        (
            "cube.off",
            write_off as fn(&Mesh, std::fs::File) -> std::io::Result<()>,
        ),
        ("cube.obj", write_obj),
    ] {
        let path = dir.join(name);
        write(&mesh, std::fs::File::create(&path).unwrap()).unwrap();
        let (back, report) = read_mesh(&path, &RepairOptions::default()).unwrap();
        assert!(report.is_clean(), "{name}: {}", report.summary());
        assert_eq!(back, mesh, "{name}");
    }
    mesh::write_mesh(&mesh, &dir.join("again.off")).unwrap();
    assert!(mesh::write_mesh(&mesh, &dir.join("cube.ply")).is_err());
}

fn random_motion(rng: &mut mesh::SplitMix64) -> mesh::RigidMotion {
    let q = [rng.normal(), rng.normal(), rng.normal(), rng.normal()];
    let mut m = mesh::RigidMotion::from_quaternion(q);
    m.translation = [rng.normal() * 5.0, rng.normal(), rng.normal() * 2.0];
    m
}

#[test]
fn best_rigid_motion_recovers_a_known_motion() {
    let mut rng = mesh::SplitMix64::new(17);
    for _ in 0..50 {
        let points: Vec<[f64; 3]> = (0..30)
            .map(|_| [rng.normal(), rng.normal() * 2.0, rng.normal() * 0.5])
            .collect();
        let truth = random_motion(&mut rng);
        let moved: Vec<[f64; 3]> = points.iter().map(|&p| truth.apply(p)).collect();
        let found = mesh::best_rigid_motion(&points, &moved, None);
        for i in 0..3 {
            for j in 0..3 {
                assert!((found.rotation[i][j] - truth.rotation[i][j]).abs() < 1e-10);
            }
            assert!((found.translation[i] - truth.translation[i]).abs() < 1e-10);
        }
        // Composition: `second.after(first)` applies `first`, then `second` (motions that do
        // not commute, so the order is checked); the inverse undoes a motion.
        let second = random_motion(&mut rng);
        let both = second.after(&truth);
        let swapped = truth.after(&second);
        let mut order_matters = false;
        for &p in &points {
            let expected = second.apply(truth.apply(p));
            let got = both.apply(p);
            for k in 0..3 {
                assert!((got[k] - expected[k]).abs() < 1e-10 * (1.0 + expected[k].abs()));
            }
            let other = swapped.apply(p);
            order_matters |= (0..3).any(|k| (other[k] - expected[k]).abs() > 1e-6);
            let back = truth.inverse().apply(truth.apply(p));
            for k in 0..3 {
                assert!((back[k] - p[k]).abs() < 1e-10 * (1.0 + p[k].abs()));
            }
        }
        assert!(order_matters, "random motions do not commute");
        let identity = truth.inverse().after(&truth);
        assert!(identity.rotation_angle() < 1e-7);
        assert!(identity.translation.iter().all(|c| c.abs() < 1e-10));
    }
    // A mirrored point set is matched by a rotation, never a reflection.
    let points: Vec<[f64; 3]> = (0..20)
        .map(|_| [rng.normal(), rng.normal(), rng.normal()])
        .collect();
    let mirrored: Vec<[f64; 3]> = points.iter().map(|p| [-p[0], p[1], p[2]]).collect();
    let r = mesh::best_rigid_motion(&points, &mirrored, None).rotation;
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    assert!((det - 1.0).abs() < 1e-10);
}

#[test]
fn symmetric_eigen_decomposes() {
    let mut rng = mesh::SplitMix64::new(23);
    let mut cases = vec![
        [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1.0]],
        // A repeated eigenvalue (2, 2, 5).
        [[3.0, 1.0, 1.0], [1.0, 3.0, 1.0], [1.0, 1.0, 3.0]],
    ];
    for _ in 0..20 {
        let [d0, d1, d2, o01, o02, o12] = [0; 6].map(|_| rng.normal());
        cases.push([[d0, o01, o02], [o01, d1, o12], [o02, o12, d2]]);
    }
    for a in cases {
        let (values, v) = mesh::symmetric_eigen(a);
        // Orthonormal eigenvectors (columns of v): V = 0 or repeated columns fail here.
        for k in 0..3 {
            for l in 0..3 {
                let dot: f64 = (0..3).map(|i| v[i][k] * v[i][l]).sum();
                let expected = if k == l { 1.0 } else { 0.0 };
                assert!((dot - expected).abs() < 1e-12, "columns {k}, {l}: {dot}");
            }
        }
        // A V = V diag(values), and the eigenvalues sum to the trace.
        for k in 0..3 {
            for i in 0..3 {
                let av: f64 = (0..3).map(|j| a[i][j] * v[j][k]).sum();
                assert!((av - values[k] * v[i][k]).abs() < 1e-12);
            }
        }
        let trace = a[0][0] + a[1][1] + a[2][2];
        assert!((values.iter().sum::<f64>() - trace).abs() < 1e-12);
    }
}
