//! Distance matrices with their labels.

use ndarray::Array2;

use crate::error::EvalError;

/// How an asymmetric distance `d(i, j) != d(j, i)` is made symmetric.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Symmetrization {
    /// `max(d(i, j), d(j, i))`: the usual choice for Hausdorff-type distances.
    #[default]
    Max,
    /// The mean of the two.
    Mean,
    /// The smaller of the two.
    Min,
}

/// An `n × n` matrix of distances between named shapes (row `i`, column `j`: from shape `i` to
/// shape `j`), with each shape's class and whether it is a welded variant. A welded variant belongs to its original's class.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceMatrix {
    names: Vec<String>,
    classes: Vec<String>,
    welded: Vec<bool>,
    values: Array2<f64>,
}

impl DistanceMatrix {
    /// Checks sizes and values (finite, non-negative) and builds the matrix.
    pub fn new(
        names: Vec<String>,
        classes: Vec<String>,
        welded: Vec<bool>,
        values: Array2<f64>,
    ) -> Result<Self, EvalError> {
        let n = names.len();
        for (what, found) in [("classes", classes.len()), ("welded flags", welded.len())] {
            if found != n {
                return Err(EvalError::SizeMismatch {
                    what,
                    expected: n,
                    found,
                });
            }
        }
        for (what, found) in [
            ("distance matrix rows", values.nrows()),
            ("distance matrix columns", values.ncols()),
        ] {
            if found != n {
                return Err(EvalError::SizeMismatch {
                    what,
                    expected: n,
                    found,
                });
            }
        }
        if let Some(((i, j), &value)) = values
            .indexed_iter()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(EvalError::BadDistance {
                row: names[i].clone(),
                column: names[j].clone(),
                value,
            });
        }
        Ok(Self {
            names,
            classes,
            welded,
            values,
        })
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no shapes.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The distance from shape `i` to shape `j`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.values[[i, j]]
    }

    /// All values.
    pub fn values(&self) -> &Array2<f64> {
        &self.values
    }

    /// Shape names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Class labels.
    pub fn classes(&self) -> &[String] {
        &self.classes
    }

    /// Welded flags.
    pub fn welded(&self) -> &[bool] {
        &self.welded
    }

    /// Whether shapes `i` and `j` are of the same class.
    pub fn same_class(&self, i: usize, j: usize) -> bool {
        self.classes[i] == self.classes[j]
    }

    /// The largest `|d(i, j) - d(j, i)|`.
    pub fn asymmetry(&self) -> f64 {
        let n = self.len();
        let mut worst = 0.0f64;
        for i in 0..n {
            for j in i + 1..n {
                worst = worst.max((self.get(i, j) - self.get(j, i)).abs());
            }
        }
        worst
    }

    /// The symmetric matrix made by `policy`; the diagonal is kept as it is.
    pub fn symmetrized(&self, policy: Symmetrization) -> DistanceMatrix {
        let n = self.len();
        let mut values = self.values.clone();
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (self.get(i, j), self.get(j, i));
                let v = match policy {
                    Symmetrization::Max => a.max(b),
                    Symmetrization::Mean => 0.5 * (a + b),
                    Symmetrization::Min => a.min(b),
                };
                values[[i, j]] = v;
                values[[j, i]] = v;
            }
        }
        DistanceMatrix {
            values,
            ..self.clone()
        }
    }

    /// The sub-matrix of the shapes for which `keep` is true, in their order.
    pub fn subset(&self, keep: impl Fn(usize) -> bool) -> DistanceMatrix {
        let rows: Vec<usize> = (0..self.len()).filter(|&i| keep(i)).collect();
        let pick = |v: &[String]| rows.iter().map(|&i| v[i].clone()).collect::<Vec<_>>();
        DistanceMatrix {
            names: pick(&self.names),
            classes: pick(&self.classes),
            welded: rows.iter().map(|&i| self.welded[i]).collect(),
            values: Array2::from_shape_fn((rows.len(), rows.len()), |(i, j)| {
                self.get(rows[i], rows[j])
            }),
        }
    }
}
