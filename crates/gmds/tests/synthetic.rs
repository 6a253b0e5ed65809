//! GMDS on the generated shapes of the datasets crate (no data needed): self-embedding, the
//! same distance either way round, and classes.

mod common;

use gmds::{GmdsParams, Placement, intrinsic_distance};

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

/// d(Y, X) is d(X, Y) with the two embeddings swapped, to the bit: the runner keeps one record
/// per pair and reads it either way round, so a run that lists the shapes the other way must
/// find what it would have computed.
#[test]
fn the_distance_either_way_round_is_the_same_to_the_bit() {
    let all = shapes(2);
    let m = |mesh: &mesh::Mesh| {
        common::prepare_mesh(
            String::new(),
            mesh.clone(),
            identity_map(mesh.n_vertices()),
            200,
            0,
        )
    };
    // Two poses of a class and two shapes of different classes.
    for (a, b) in [(0, 1), (0, 2)] {
        let (pa, pb) = (m(&all[a].mesh), m(&all[b].mesh));
        let p = params(30);
        let ab = intrinsic_distance(&pa.model, &pb.model, &p).unwrap();
        let ba = intrinsic_distance(&pb.model, &pa.model, &p).unwrap();
        assert!(ab.cross.is_some(), "the default has the cross term");
        assert_eq!(ab.distance.to_bits(), ba.distance.to_bits(), "{a}, {b}");
        assert_eq!(ab.cross.map(f64::to_bits), ba.cross.map(f64::to_bits));
        assert_eq!(ab.forward, ba.backward);
        assert_eq!(ab.backward, ba.forward);
    }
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
