//! The smallest eigenvalues of the generalized problem `L φ = λ M φ` (`L` symmetric positive
//! semi-definite, `M` symmetric positive definite) by shift-invert: the operator
//! `A = (L − σM)⁻¹ M` with a small negative shift σ is self-adjoint in the M-inner product and
//! its largest eigenvalues `θ = 1 / (λ − σ)` are the smallest `λ`. A block Krylov basis of `A`
//! (fully re-orthogonalised in the M-inner product, so repeated eigenvalues such as the
//! sphere's are found) is grown until the Rayleigh–Ritz pairs' residuals are small. `L − σM` is
//! factored once by faer's sparse Cholesky.

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatMut, MatRef, Side};
use mesh::SplitMix64;

use crate::laplace_beltrami::VertexMatrix;

/// Parameters of the eigensolver.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenParams {
    /// How many of the smallest eigenvalues (the zero one of a closed surface included).
    pub n_eigenvalues: usize,
    /// The shift as a share of `4π / area` (the first nonzero eigenvalue of a sphere of that
    /// area is 2 × 4π / area): σ = −shift × 4π / area.
    pub shift: f64,
    /// Krylov block size.
    pub block_size: usize,
    /// Relative residual ‖Ax − θx‖_M / θ below which a pair has converged.
    pub tolerance: f64,
    /// Largest basis before giving up (reported as not converged).
    pub max_basis: usize,
    /// Seed of the starting block.
    pub seed: u64,
}

impl Default for EigenParams {
    fn default() -> Self {
        Self {
            n_eigenvalues: 21,
            shift: 0.01,
            block_size: 8,
            tolerance: 1e-8,
            max_basis: 400,
            seed: 0,
        }
    }
}

/// The eigenvalues found.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// The smallest eigenvalues, increasing.
    pub eigenvalues: Vec<f64>,
    /// Whether every requested pair met the tolerance.
    pub converged: bool,
    /// The final basis size.
    pub basis_size: usize,
}

/// Why the eigensolver failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EigenError {
    /// `L − σM` could not be factored (not positive definite: a degenerate mesh).
    #[error(
        "the shifted stiffness matrix is not positive definite: the mesh may have zero-area or inverted elements"
    )]
    Factorization,
    /// Fewer vertices than eigenvalues asked for.
    #[error("{requested} eigenvalues asked for a mesh of {n} vertices")]
    TooFewVertices {
        /// Asked for.
        requested: usize,
        /// Vertices.
        n: usize,
    },
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The `n_eigenvalues` smallest eigenvalues of `L φ = λ M φ`; `area` is the surface area.
pub fn smallest_eigenvalues(
    l: &VertexMatrix,
    m: &VertexMatrix,
    area: f64,
    params: &EigenParams,
) -> Result<Spectrum, EigenError> {
    let n = l.n();
    let k = params.n_eigenvalues;
    if k + 1 > n {
        return Err(EigenError::TooFewVertices { requested: k, n });
    }
    let sigma = -params.shift * 4.0 * std::f64::consts::PI / area.max(f64::MIN_POSITIVE);
    let triplets: Vec<Triplet<usize, usize, f64>> = l
        .lower_triplets_of_combination(1.0, m, -sigma)
        .into_iter()
        .map(|(r, c, v)| Triplet::new(r, c, v))
        .collect();
    let shifted = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|_| EigenError::Factorization)?;
    let llt = shifted
        .sp_cholesky(Side::Lower)
        .map_err(|_| EigenError::Factorization)?;

    let mut rng = SplitMix64::new(params.seed);
    let b = params.block_size.max(1);
    let capacity = params.max_basis.min(n);
    // Column-major n × size blocks: the M-orthonormal basis V, M V, and A V.
    let mut basis: Vec<f64> = Vec::with_capacity(n * capacity);
    let mut m_basis: Vec<f64> = Vec::with_capacity(n * capacity);
    let mut images: Vec<f64> = Vec::with_capacity(n * capacity);
    let mut block: Vec<f64> = (0..n * b).map(|_| rng.normal()).collect();
    // H = Vᵀ M A V, grown by the new columns.
    let mut h = Mat::<f64>::zeros(0, 0);
    let mut next_check = 2 * k + b;
    let mut result = Spectrum {
        eigenvalues: Vec::new(),
        converged: false,
        basis_size: 0,
    };
    let mut mx = vec![0.0; n];
    loop {
        let size = basis.len() / n;
        let width = block.len() / n;
        // Euclidean norms before orthogonalisation: a column that loses all but 1e-10 of its
        // norm is dependent.
        let original_norms: Vec<f64> = (0..width)
            .map(|j| dot(&block[j * n..(j + 1) * n], &block[j * n..(j + 1) * n]).sqrt())
            .collect();
        // Block Gram–Schmidt: X -= V (Vᵀ M X) = V ((M V)ᵀ X), first against the newest blocks
        // only (A is M-self-adjoint, so in exact arithmetic A V_k is M-orthogonal to all but the
        // last two blocks: the Lanczos recurrence), then once against the whole basis, which
        // removes what rounding left ("twice is enough").
        if size > 0 {
            let recent = size.min(2 * b);
            for start in [size - recent, 0] {
                let v = MatRef::from_column_major_slice(&basis[start * n..], n, size - start);
                let mv = MatRef::from_column_major_slice(&m_basis[start * n..], n, size - start);
                let mut x = MatMut::from_column_major_slice_mut(&mut block, n, width);
                let c = mv.transpose() * x.as_ref();
                x -= v * &c;
            }
        }
        // Then within the block, column by column, keeping those that are not dependent.
        let mut added = 0;
        for j in 0..width {
            if size + added >= capacity {
                break;
            }
            let mut x = block[j * n..(j + 1) * n].to_vec();
            for _ in 0..2 {
                for q in size..size + added {
                    let c = dot(&x, &m_basis[q * n..(q + 1) * n]);
                    x.iter_mut()
                        .zip(&basis[q * n..(q + 1) * n])
                        .for_each(|(xi, vi)| *xi -= c * vi);
                }
            }
            let left = dot(&x, &x).sqrt();
            if !left.is_finite() || left <= 1e-10 * original_norms[j] {
                continue;
            }
            m.mul(&x, &mut mx);
            let norm = dot(&x, &mx).sqrt();
            if !norm.is_finite() || norm == 0.0 {
                continue;
            }
            basis.extend(x.iter().map(|xi| xi / norm));
            m_basis.extend(mx.iter().map(|v| v / norm));
            added += 1;
        }
        if added == 0 {
            break;
        }
        let new_size = size + added;
        // A v = (L − σM)⁻¹ (M v) for the new columns, in one multi-column solve.
        let mut rhs = m_basis[size * n..new_size * n].to_vec();
        llt.solve_in_place(MatMut::from_column_major_slice_mut(&mut rhs, n, added));
        images.extend_from_slice(&rhs);
        block = rhs;
        // Grow H by the new columns: H[:, new] = (M V)ᵀ (A V_new), kept symmetric.
        let mv = MatRef::from_column_major_slice(&m_basis, n, new_size);
        let new_images = MatRef::from_column_major_slice(&images[size * n..], n, added);
        let columns = mv.transpose() * new_images;
        let mut grown = Mat::<f64>::zeros(new_size, new_size);
        grown
            .as_mut()
            .submatrix_mut(0, 0, size, size)
            .copy_from(h.as_ref());
        for j in 0..added {
            for i in 0..new_size {
                grown[(i, size + j)] = columns[(i, j)];
                grown[(size + j, i)] = columns[(i, j)];
            }
        }
        h = grown;
        if new_size < next_check && new_size < capacity {
            continue;
        }
        next_check = new_size + 2 * b;
        // Rayleigh–Ritz: the top k pairs of H, and their residuals ‖A x − θ x‖_M.
        let Ok(eigen) = h.self_adjoint_eigen(Side::Lower) else {
            break;
        };
        let thetas = eigen.S().column_vector();
        let vectors = eigen.U();
        let top = vectors.subcols(new_size - k, k);
        let v = MatRef::from_column_major_slice(&basis, n, new_size);
        let w = MatRef::from_column_major_slice(&images, n, new_size);
        let ritz = v * top;
        let residuals = w * top;
        let mut all_converged = true;
        let mut eigenvalues = Vec::with_capacity(k);
        for r in 0..k {
            let theta = thetas[new_size - k + r];
            let residual: Vec<f64> = (0..n)
                .map(|i| residuals[(i, r)] - theta * ritz[(i, r)])
                .collect();
            m.mul(&residual, &mut mx);
            if dot(&residual, &mx).sqrt() > params.tolerance * theta.abs() {
                all_converged = false;
            }
            eigenvalues.push(sigma + 1.0 / theta);
        }
        eigenvalues.sort_by(f64::total_cmp);
        result = Spectrum {
            eigenvalues,
            converged: all_converged,
            basis_size: new_size,
        };
        if all_converged || new_size >= capacity {
            break;
        }
    }
    Ok(result)
}
