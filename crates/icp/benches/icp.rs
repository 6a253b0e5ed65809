//! ICP timing: 1000 against 1000 points, one start and all starts.
//! `cargo bench -p icp` prints the median of repeated runs.
#![allow(clippy::print_stdout)]

use std::time::Instant;

use icp::{IcpParams, IcpTarget, IcpVariant, align, align_from};
use mesh::RigidMotion;

fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

fn main() {
    let shapes = datasets::generate(&datasets::SyntheticParams {
        n_poses: 2,
        ..datasets::SyntheticParams::default()
    });
    let take = |k: usize| -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let m = &shapes[k].mesh;
        let step = m.n_vertices() / 1000;
        let normals = m.vertex_normals();
        (0..1000)
            .map(|i| (m.position(i * step), normals[i * step]))
            .unzip()
    };
    let (source, _) = take(0);
    let (target_points, target_normals) = take(1);
    let target = IcpTarget::new(target_points, Some(target_normals));
    for variant in [IcpVariant::PointToPoint, IcpVariant::PointToPlane] {
        let params = IcpParams {
            variant,
            ..IcpParams::default()
        };
        let one = median_ms(21, || {
            align_from(&source, &target, RigidMotion::IDENTITY, &params).unwrap();
        });
        let all = median_ms(11, || {
            align(&source, &target, &params).unwrap();
        });
        let a = align_from(&source, &target, RigidMotion::IDENTITY, &params).unwrap();
        println!(
            "{variant:?}: 1000 vs 1000 points, one start {one:.2} ms ({} iterations), all 4 starts {all:.2} ms",
            a.iterations
        );
    }
}
