//! The intrinsic distance of eq. 12, from both directions and the cross term of eq. 13.
//!
//! `d_GH(X, Y) = ½ max{dis φ, dis ψ, dis(φ, ψ)}` with φ: X̂ → Y and ψ: Ŷ → X the two GMDS
//! embeddings. Each sup of the paper is replaced by the chosen Lp mean (p = 2 by default):
//! `dis φ = (mean_{i<j} |d_Y(φ(x_i), φ(x_j)) − d_X(x_i, x_j)|^p)^(1/p)`, and likewise the cross
//! term over all N² pairs, `dis(φ, ψ) = (mean_{i,j} |d_X(x_i, ψ(y_j)) − d_Y(y_j, φ(x_i))|^p)^(1/p)`,
//! where `x_i` and `y_j` are the probe points (samples of their own models, so `d_X(x_i, ψ(y_j))`
//! is the interpolated distance from a sample to a surface point of X's model). The cross term
//! needs φ and ψ to be near inverses: see [`intrinsic_distance`].

use crate::embed::{Embedding, GmdsParams, embed, embed_from};
use crate::error::GmdsError;
use crate::model::{Model, SurfacePoint};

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
    if !params.cross_term {
        return Ok(GmdsDistance {
            distance: 0.5 * forward.distortion.max(backward.distortion),
            forward,
            backward,
            cross: None,
        });
    }
    // Eq. 12 takes the inf over the pair (φ, ψ): two embeddings found on their own may be
    // different symmetries of a symmetric shape (left–right, or one arm of a starfish for
    // another), each of low distortion but far apart in dis(φ, ψ). So each one's inverse also
    // starts a refinement of the other direction, and the most consistent pair is kept.
    let backward_from_forward =
        embed_from(y.distances(), x, params, &inverse(y, x, &forward, params))?;
    let forward_from_backward =
        embed_from(x.distances(), y, params, &inverse(x, y, &backward, params))?;
    // The pair (Y, X) meets the same three candidates, the last two in the other order; a tie
    // in the distance is broken by the summed stress, which is the same either way round, so
    // that the result does not depend on which shape came first.
    let mut best: Option<GmdsDistance> = None;
    for (phi, psi) in [
        (&forward, &backward),
        (&forward, &backward_from_forward),
        (&forward_from_backward, &backward),
    ] {
        let cross = cross_distortion(x, y, phi, psi, params);
        let distance = 0.5 * phi.distortion.max(psi.distortion).max(cross);
        let better = best.as_ref().is_none_or(|b| {
            distance < b.distance
                || (distance == b.distance
                    && phi.stress + psi.stress < b.forward.stress + b.backward.stress)
        });
        if better {
            best = Some(GmdsDistance {
                distance,
                forward: phi.clone(),
                backward: psi.clone(),
                cross: Some(cross),
            });
        }
    }
    Ok(best.expect("three candidates"))
}

/// A start for the embedding of `to`'s probe into `from`'s model that inverts `embedding`
/// (`from`'s probe into `to`'s model): each of `to`'s probe points goes to the probe point of
/// `from` whose image is nearest it.
fn inverse(
    to: &Model,
    from: &Model,
    embedding: &Embedding,
    params: &GmdsParams,
) -> Vec<SurfacePoint> {
    (0..params.n_probe)
        .map(|j| {
            let nearest = embedding
                .points
                .iter()
                .enumerate()
                .map(|(i, &p)| (i, to.distance_to_sample(j, p, params.interpolation)))
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .expect("probe points")
                .0;
            from.sample_point(nearest)
        })
        .collect()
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
    let mut terms = Vec::with_capacity(nx * ny);
    for (i, &phi_x) in forward.points.iter().enumerate() {
        for (j, &psi_y) in backward.points.iter().enumerate() {
            let r = x.distance_to_sample(i, psi_y, rule) - y.distance_to_sample(j, phi_x, rule);
            terms.push((r / scale).abs().powf(params.norm));
        }
    }
    // Summed in ascending order: (Y, X) has the same terms in another order, and a fixed
    // order makes its sum the same to the bit.
    terms.sort_unstable_by(f64::total_cmp);
    let sum: f64 = terms.iter().sum();
    scale * (sum / (nx * ny) as f64).powf(1.0 / params.norm)
}
