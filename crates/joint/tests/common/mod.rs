//! Shared by the TOSCA tests and the benchmark: a shape's probe (100 farthest-point samples and
//! their sample mesh) and model (1000 samples and theirs), as the runner makes them.
#![allow(dead_code)]

use std::path::Path;

use geodesic::FarthestPointParams;
use joint::{Model, Probe, Reference};
use mesh::{RepairOptions, read_mesh};

/// A shape as both probe and model.
pub struct Prepared {
    pub name: String,
    pub mesh: mesh::Mesh,
    pub probe: Probe,
    pub model: Model,
}

/// Reads `path` and samples it: a probe of `n_probe` points, a model of `n_samples`.
pub fn prepare(path: &Path, n_probe: usize, n_samples: usize) -> Prepared {
    let (mesh, _) = read_mesh(path, &RepairOptions::default()).expect("readable mesh");
    let sampling = |n| FarthestPointParams {
        n_samples: n,
        ..FarthestPointParams::default()
    };
    let probe = sampling(n_probe).sample_mesh(&mesh);
    let model = sampling(n_samples).sample_mesh(&mesh);
    assert_eq!(probe.samples[..], model.samples[..n_probe], "a prefix");
    Prepared {
        name: path.file_stem().unwrap().to_string_lossy().into_owned(),
        mesh,
        probe: Probe::new(
            probe.positions,
            &probe.edges,
            probe.triangles,
            Reference::Graph,
        )
        .expect("a connected probe"),
        model: Model::new(model.positions, model.triangles).expect("a model"),
    }
}

impl Prepared {
    /// The probe's first `n` points as a coarse level, with their own sample mesh's edges.
    pub fn levels(&self, n: usize) -> joint::Multiresolution {
        let coarse = FarthestPointParams {
            n_samples: n,
            ..FarthestPointParams::default()
        }
        .sample_mesh(&self.mesh);
        joint::Multiresolution::new(&self.probe, n, &coarse.edges).expect("a coarse level")
    }
}

/// The TOSCA shape `name` (`michael0`, ...).
pub fn tosca(data: &Path, name: &str) -> Prepared {
    prepare(&data.join("tosca").join(format!("{name}.off")), 100, 1000)
}
