//! Every mesh in the shared data directory loads, with the counts its header (OFF) or its
//! vertex and face lines (OBJ) announce. Skips, saying so, where the data is absent; fails in CI.

use std::path::Path;

use mesh::{RepairOptions, read_mesh};

fn header_counts(path: &Path) -> (usize, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    if path.extension().unwrap() == "off" {
        let counts: Vec<usize> = text
            .lines()
            .nth(1)
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        (counts[0], counts[1])
    } else {
        let count = |key: &str| {
            text.lines()
                .filter(|l| l.split_whitespace().next() == Some(key))
                .count()
        };
        (count("v"), count("f"))
    }
}

#[test]
fn every_shared_mesh_loads_with_its_header_counts() {
    let Some(dir) = testdata::data_dir("every_shared_mesh_loads_with_its_header_counts") else {
        return;
    };
    let mut files = Vec::new();
    for sub in ["tosca", "sumner/lion-poses", "sumner/cat-poses"] {
        for entry in std::fs::read_dir(dir.join(sub)).unwrap() {
            let path = entry.unwrap().path();
            if matches!(
                path.extension().and_then(|e| e.to_str()),
                Some("off" | "obj")
            ) {
                files.push(path);
            }
        }
    }
    files.sort();
    assert_eq!(files.len(), 100, "80 TOSCA meshes and 20 Sumner poses");
    for path in &files {
        let (n_vertices, n_faces) = header_counts(path);
        let (raw, report) =
            read_mesh(path, &RepairOptions::none()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(report.n_faces_read, n_faces, "{}", path.display());
        assert_eq!(
            raw.n_triangles(),
            n_faces,
            "{}: all faces are triangles",
            path.display()
        );
        assert_eq!(raw.n_vertices(), n_vertices, "{}", path.display());

        let (repaired, report) = read_mesh(path, &RepairOptions::default()).unwrap();
        assert!(repaired.n_vertices() <= n_vertices);
        assert_eq!(
            repaired.n_vertices()
                + report.duplicate_vertices_merged
                + report.unreferenced_vertices_removed,
            n_vertices,
            "{}: every vertex is kept or accounted for",
            path.display()
        );
        assert_eq!(
            repaired.n_triangles()
                + report.degenerate_faces_dropped
                + report.duplicate_faces_dropped,
            n_faces,
            "{}: every face is kept or accounted for",
            path.display()
        );
        assert!(repaired.total_area() > 0.0);
    }
}

#[test]
fn tosca_sizes_match_the_data_readme() {
    let Some(path) = testdata::tosca("tosca_sizes_match_the_data_readme", "michael0") else {
        return;
    };
    let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
    // The data README gives sqrt(area) of about 143 for michael.
    let size = mesh.total_area().sqrt();
    assert!((size - 143.0).abs() < 2.0, "sqrt(area) = {size}");
    assert_eq!(mesh.connected_components().len(), 1);
}

/// Decimation makes another meshing of the same shape: on TOSCA bodies of 25,000 to 52,000
/// vertices, at 5,000 and 2,000 vertices the surface keeps its topology (Euler
/// characteristic, components), its area to 2%, and no triangle is thinner than the worst of
/// the input or the decimation's own floor.
#[test]
fn decimated_tosca_bodies_keep_their_topology_and_area() {
    let Some(dir) = testdata::data_dir("decimated_tosca_bodies_keep_their_topology_and_area")
    else {
        return;
    };
    for name in ["michael0", "cat0", "gorilla1"] {
        let path = dir.join("tosca").join(format!("{name}.off"));
        let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
        for target in [5000, 2000] {
            let small = mesh::decimate(&mesh, target).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(small.n_vertices(), target);
            assert_eq!(
                small.euler_characteristic(),
                mesh.euler_characteristic(),
                "{name} at {target}"
            );
            assert_eq!(
                small.connected_components().len(),
                mesh.connected_components().len(),
                "{name} at {target}"
            );
            let thinnest = |m: &mesh::Mesh| {
                let areas = m.face_areas();
                (0..m.n_triangles())
                    .map(|t| {
                        let [a, b, c] = m.triangle_corners(t);
                        let squared = |u: [f64; 3], v: [f64; 3]| {
                            (0..3).map(|k| (u[k] - v[k]).powi(2)).sum::<f64>()
                        };
                        let edges = squared(a, b) + squared(b, c) + squared(c, a);
                        4.0 * 3f64.sqrt() * areas[t] / edges
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let floor = thinnest(&mesh).min(0.1);
            assert!(
                thinnest(&small) >= floor * (1.0 - 1e-9),
                "{name} at {target}"
            );
            let ratio = small.total_area() / mesh.total_area();
            assert!(
                (ratio - 1.0).abs() < 0.02,
                "{name} at {target}: area ratio {ratio}"
            );
        }
    }
}
