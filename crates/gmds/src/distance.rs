//! The intrinsic distance of eq. 12, from both directions and the cross term of eq. 13.
//!
//! `d_GH(X, Y) = ½ max{dis φ, dis ψ, dis(φ, ψ)}` with φ: X̂ → Y and ψ: Ŷ → X the two GMDS
//! embeddings. Each sup of the paper is replaced by the chosen Lp mean (p = 2 by default):
//! `dis φ = (mean_{i<j} |d_Y(φ(x_i), φ(x_j)) − d_X(x_i, x_j)|^p)^(1/p)`, and likewise the cross
//! term over all N² pairs, `dis(φ, ψ) = (mean_{i,j} |d_X(x_i, ψ(y_j)) − d_Y(y_j, φ(x_i))|^p)^(1/p)`,
//! where `x_i` and `y_j` are the probe points (samples of their own models, so `d_X(x_i, ψ(y_j))`
//! is the interpolated distance from a sample to a surface point of X's model).

use crate::embed::{Embedding, GmdsParams, embed};
use crate::error::GmdsError;
use crate::model::Model;

/// The intrinsic distance between two shapes and what it was made of.
#[derive(Debug, Clone, PartialEq)]
pub struct GmdsDistance {
    /// `½ max{dis φ, dis ψ, dis(φ, ψ)}` (mesh units); without the cross term when it is off.
    pub distance: f64,
    /// φ: X's probe into Y's model.
    pub forward: Embedding,
    /// ψ: Y's probe into X's model.
    pub backward: Embedding,
    /// dis(φ, ψ), when asked for.
    pub cross: Option<f64>,
}

/// The intrinsic distance between the shapes of models `x` and `y`, each shape's probe being
/// its model's first `params.n_probe` samples.
pub fn intrinsic_distance(
    x: &Model,
    y: &Model,
    params: &GmdsParams,
) -> Result<GmdsDistance, GmdsError> {
    let n = params.n_probe;
    for model in [x, y] {
        if model.n_vertices() < n {
            return Err(GmdsError::Parameter {
                name: "n_probe",
                value: n.to_string(),
                expected: "at most the model's sample count",
            });
        }
    }
    let forward = embed(x.distances(), y, params)?;
    let backward = embed(y.distances(), x, params)?;
    let cross = params
        .cross_term
        .then(|| cross_distortion(x, y, &forward, &backward, params));
    let distance = 0.5
        * forward
            .distortion
            .max(backward.distortion)
            .max(cross.unwrap_or(0.0));
    Ok(GmdsDistance {
        distance,
        forward,
        backward,
        cross,
    })
}

/// dis(φ, ψ) in the Lp mean over all pairs of probe points.
fn cross_distortion(
    x: &Model,
    y: &Model,
    forward: &Embedding,
    backward: &Embedding,
    params: &GmdsParams,
) -> f64 {
    let rule = params.interpolation;
    let (nx, ny) = (forward.points.len(), backward.points.len());
    let scale = x.diameter().max(y.diameter()).max(f64::MIN_POSITIVE);
    let mut sum = 0.0;
    for (i, &phi_x) in forward.points.iter().enumerate() {
        for (j, &psi_y) in backward.points.iter().enumerate() {
            let r = x.distance_to_sample(i, psi_y, rule) - y.distance_to_sample(j, phi_x, rule);
            sum += (r / scale).abs().powf(params.norm);
        }
    }
    scale * (sum / (nx * ny) as f64).powf(1.0 / params.norm)
}
