//! GMDS on the generated shapes of the datasets crate (no data needed): self-embedding, rigid
//! invariance, and classes.

mod common;

use gmds::{GmdsParams, Placement, intrinsic_distance};
use mesh::RigidMotion;

fn shapes(n_poses: usize) -> Vec<datasets::SyntheticShape> {
    datasets::generate(&datasets::SyntheticParams {
        n_poses,
        grid_step: 0.06,
        ..datasets::SyntheticParams::default()
    })
}

fn identity_map(n: usize) -> Vec<Option<u32>> {
    (0..n as u32).map(Some).collect()
}

fn params(n_probe: usize) -> GmdsParams {
    GmdsParams {
        n_probe,
        ..GmdsParams::default()
    }
}

#[test]
fn a_shape_embeds_into_another_sampling_of_itself_with_little_distortion() {
    for shape in shapes(1) {
        let n = shape.mesh.n_vertices();
        let model = common::prepare_mesh(
            shape.name.clone(),
            shape.mesh.clone(),
            identity_map(n),
            300,
            0,
        );
        // The probe: another farthest-point sampling of the same surface (another first point).
        let probe = common::prepare_mesh(
            shape.name.clone(),
            shape.mesh.clone(),
            identity_map(n),
            40,
            n / 2,
        );
        let radius = model.model.diameter() / 300f64.sqrt();
        // The default search, the first one (placement from the extremities alone, no
        // distribution cost, no ranking by the first points, with the Sammon weights of the
        // results made with it), both placements, and the coarse level with jumps.
        for params in [
            params(40),
            GmdsParams {
                placement: Placement::Extremities,
                histogram_weight: 0.0,
                n_model_extremities: 12,
                n_searched: 0,
                weighting: gmds::Weighting::Sammon,
                ..params(40)
            },
            GmdsParams {
                placement: Placement::Both,
                ..params(40)
            },
            GmdsParams {
                n_coarse: 20,
                jumps: true,
                ..params(40)
            },
        ] {
            let e = gmds::embed(probe.model.distances(), &model.model, &params).unwrap();
            assert!(
                e.distortion < 0.2 * radius,
                "{} ({} placement, n_coarse {}, jumps {}): distortion {} against a sampling radius of about {radius}",
                shape.name,
                params.placement.name(),
                params.n_coarse,
                params.jumps,
                e.distortion
            );
        }
    }
}

#[test]
fn a_rigid_motion_does_not_change_the_distance() {
    let all = shapes(2);
    let (a, b) = (&all[0], &all[1]);
    let motion = rotation_about([1.0, 2.0, 3.0], 0.7, [0.5, -2.0, 4.0]);
    let moved = a
        .mesh
        .with_positions(
            a.mesh
                .positions()
                .iter()
                .map(|&p| motion.apply(p))
                .collect(),
        )
        .unwrap();
    let m = |mesh: &mesh::Mesh| {
        common::prepare_mesh(
            String::new(),
            mesh.clone(),
            identity_map(mesh.n_vertices()),
            200,
            0,
        )
    };
    let (pa, pm, pb) = (m(&a.mesh), m(&moved), m(&b.mesh));
    let p = params(30);
    let d = intrinsic_distance(&pa.model, &pb.model, &p)
        .unwrap()
        .distance;
    let d_moved = intrinsic_distance(&pm.model, &pb.model, &p)
        .unwrap()
        .distance;
    assert!(
        (d - d_moved).abs() <= 1e-6 * d.max(1e-12),
        "{d} before the motion, {d_moved} after"
    );
}

#[test]
fn shapes_are_nearest_to_their_own_class() {
    let all = shapes(2);
    let prepared: Vec<common::Prepared> = all
        .iter()
        .map(|s| {
            common::prepare_mesh(
                s.name.clone(),
                s.mesh.clone(),
                identity_map(s.mesh.n_vertices()),
                200,
                0,
            )
        })
        .collect();
    let p = params(40);
    let n = all.len();
    let mut d = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in i + 1..n {
            let v = intrinsic_distance(&prepared[i].model, &prepared[j].model, &p)
                .unwrap()
                .distance;
            d[i][j] = v;
            d[j][i] = v;
        }
    }
    for i in 0..n {
        let within = (0..n)
            .filter(|&j| j != i && all[j].class == all[i].class)
            .map(|j| d[i][j])
            .fold(f64::INFINITY, f64::min);
        let between = (0..n)
            .filter(|&j| all[j].class != all[i].class)
            .map(|j| d[i][j])
            .fold(f64::INFINITY, f64::min);
        assert!(
            within < 0.5 * between,
            "{}: nearest of its class {within}, of another class {between}",
            all[i].name
        );
    }
}

/// The rotation by `angle` about `axis` (Rodrigues), then a translation.
fn rotation_about(axis: [f64; 3], angle: f64, translation: [f64; 3]) -> RigidMotion {
    let k = mesh::vec3::normalized(axis);
    let (s, c) = angle.sin_cos();
    let mut rotation = [[0.0; 3]; 3];
    for (i, row) in rotation.iter_mut().enumerate() {
        for (j, r) in row.iter_mut().enumerate() {
            let cross = match (i, j) {
                (0, 1) => -k[2],
                (0, 2) => k[1],
                (1, 0) => k[2],
                (1, 2) => -k[0],
                (2, 0) => -k[1],
                (2, 1) => k[0],
                _ => 0.0,
            };
            *r = if i == j { c } else { 0.0 } + s * cross + (1.0 - c) * k[i] * k[j];
        }
    }
    RigidMotion {
        rotation,
        translation,
    }
}
