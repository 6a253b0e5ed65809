//! Shared by the TOSCA tests and the benchmark: shapes with their models, the known
//! correspondence between poses of a class, and the geodesic error of an embedding against it.
#![allow(dead_code)]

use std::path::Path;

use geodesic::{DistanceSolver, FarthestPointParams, FastMarching, Stop, sample_distance_matrix};
use gmds::{Embedding, GmdsParams, Interpolation, Model, intrinsic_distance};
use mesh::{Mesh, RepairOptions, read_mesh};
use rayon::prelude::*;

/// A shape prepared for GMDS, with what the scoring needs.
pub struct Prepared {
    pub name: String,
    pub mesh: Mesh,
    /// Full-mesh vertex of each model sample.
    pub samples: Vec<usize>,
    pub model: Model,
    /// File vertex of each mesh vertex (the numbering shared by the poses of a class).
    pub file_vertex: Vec<u32>,
    /// Mesh vertex of each file vertex.
    pub mesh_vertex: Vec<Option<u32>>,
    /// Each full-mesh vertex's model sample (its Voronoi cell).
    pub nearest_sample: Vec<u32>,
}

/// Reads a mesh and builds its model: `n_samples` farthest-point samples, their sample mesh
/// and their fast-marching distances on the full surface.
pub fn prepare(path: &Path, n_samples: usize, first_vertex: usize) -> Prepared {
    let (mesh, report) = read_mesh(path, &RepairOptions::default()).expect("readable mesh");
    prepare_mesh(
        path.file_stem().unwrap().to_string_lossy().into_owned(),
        mesh,
        report.vertex_map,
        n_samples,
        first_vertex,
    )
}

pub fn prepare_mesh(
    name: String,
    mesh: Mesh,
    vertex_map: Vec<Option<u32>>,
    n_samples: usize,
    first_vertex: usize,
) -> Prepared {
    let params = FarthestPointParams {
        n_samples,
        first: geodesic::FirstSample::Vertex(first_vertex),
        ..FarthestPointParams::default()
    };
    let sample_mesh = params.sample_mesh(&mesh);
    // The bench's `GMDS_BENCH_DISTANCES=sample-mesh`: the samples' distances on their sample
    // mesh (the paper's D_X̂, a thousand fields on a thousand vertices) in place of the full
    // surface's.
    let distances = if std::env::var("GMDS_BENCH_DISTANCES").as_deref() == Ok("sample-mesh") {
        geodesic::sample_mesh_distances(&sample_mesh, geodesic::GeodesicMethod::default())
            .expect("a connected sample mesh")
    } else {
        sample_distance_matrix(&FastMarching::new(&mesh), &sample_mesh.samples)
    };
    let model = Model::from_sample_mesh(&sample_mesh, distances.values).expect("a model");
    let mut file_vertex = vec![u32::MAX; mesh.n_vertices()];
    for (f, m) in vertex_map.iter().enumerate() {
        if let Some(m) = m {
            file_vertex[*m as usize] = f as u32;
        }
    }
    Prepared {
        name,
        samples: sample_mesh.samples.clone(),
        nearest_sample: sample_mesh.nearest_sample.clone(),
        mesh,
        model,
        file_vertex,
        mesh_vertex: vertex_map,
    }
}

/// The mirror image of each probe vertex of `reference` (a pose of the class that is
/// mirror-symmetric in space): the nearest vertex to its reflection in the coordinate plane
/// through the centroid that maps the probe onto the mesh best. Returned as file vertices,
/// with the mean mismatch of the reflection as a share of the bounding-box diagonal.
pub fn mirror_file_vertices(reference: &Prepared, file_vertices: &[u32]) -> (Vec<u32>, f64) {
    let mesh = &reference.mesh;
    let c = mesh.bounding_box().center();
    let mut best: Option<(f64, Vec<u32>)> = None;
    for axis in 0..3 {
        let mut total = 0.0;
        let mut images = Vec::new();
        for &f in file_vertices {
            let v = reference.mesh_vertex[f as usize].expect("vertex kept") as usize;
            let mut p = mesh.position(v);
            p[axis] = 2.0 * c[axis] - p[axis];
            let (w, d) = (0..mesh.n_vertices())
                .map(|w| (w, mesh::vec3::norm(mesh::vec3::sub(mesh.position(w), p))))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            total += d;
            images.push(reference.file_vertex[w]);
        }
        let mean = total / file_vertices.len() as f64 / mesh.bounding_box().diagonal();
        if best.as_ref().is_none_or(|b| mean < b.0) {
            best = Some((mean, images));
        }
    }
    let (mismatch, images) = best.unwrap();
    (images, mismatch)
}

/// The geodesic distance on `model_shape`'s full surface from each embedded probe point to the
/// true image of its probe vertex (`truth`, file vertices), interpolated from the distances to
/// the corners of the point's triangle; mean over the points, as a share of the model's
/// diameter.
pub fn mean_error(model_shape: &Prepared, embedding: &Embedding, truth: &[u32]) -> f64 {
    let errors = point_errors(model_shape, embedding, truth);
    errors.iter().sum::<f64>() / errors.len() as f64
}

/// The mean error of an embedding against the truth or its mirror image, the better of the two
/// (the intrinsic left–right symmetry), as a share of the model's diameter.
pub fn symmetric_error(
    model_shape: &Prepared,
    embedding: &Embedding,
    truth: &[u32],
    mirror: &[u32],
) -> f64 {
    mean_error(model_shape, embedding, truth).min(mean_error(model_shape, embedding, mirror))
}

/// Each embedded point's geodesic error as a share of the model's diameter.
pub fn point_errors(model_shape: &Prepared, embedding: &Embedding, truth: &[u32]) -> Vec<f64> {
    let solver = FastMarching::new(&model_shape.mesh);
    let mut errors = Vec::new();
    for (point, &f) in embedding.points.iter().zip(truth) {
        let source = model_shape.mesh_vertex[f as usize].expect("vertex kept") as usize;
        let corners = model_shape.model.triangles()[point.triangle as usize]
            .map(|c| model_shape.samples[c as usize]);
        let field = solver.distances(&[source], &Stop::at_targets(&corners));
        let d = corners.map(|v| field[v]);
        errors.push(
            model_shape
                .model
                .interpolate(*point, d, Interpolation::ThreePoint)
                / model_shape.model.diameter(),
        );
    }
    errors
}

/// The file vertices of the probe (the model's first `n_probe` samples).
pub fn probe_file_vertices(probe: &Prepared, n_probe: usize) -> Vec<u32> {
    probe.samples[..n_probe]
        .iter()
        .map(|&v| probe.file_vertex[v])
        .collect()
}

/// The true images of the probe vertices (file vertices) as model points: each at the sample of
/// its Voronoi cell.
pub fn truth_points(model_shape: &Prepared, truth: &[u32]) -> Vec<gmds::SurfacePoint> {
    truth
        .iter()
        .map(|&f| {
            let v = model_shape.mesh_vertex[f as usize].expect("vertex kept") as usize;
            let sample = model_shape.nearest_sample[v] as usize;
            model_shape.model.sample_point(sample)
        })
        .collect()
}

/// The symmetric matrix of GMDS distances between `shapes`, pairs in parallel.
pub fn distance_matrix(shapes: &[Prepared], params: &GmdsParams) -> Vec<Vec<f64>> {
    let n = shapes.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect();
    let values: Vec<f64> = pairs
        .par_iter()
        .map(|&(i, j)| {
            intrinsic_distance(&shapes[i].model, &shapes[j].model, params)
                .unwrap()
                .distance
        })
        .collect();
    let mut d = vec![vec![0.0; n]; n];
    for (&(i, j), &v) in pairs.iter().zip(&values) {
        d[i][j] = v;
        d[j][i] = v;
    }
    d
}
