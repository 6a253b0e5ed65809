//! The experiment config: a TOML file that is the record of the experiment. Unknown keys and
//! bad values are errors that name the key.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// A whole experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The run's name: outputs go to `results/NAME/`.
    pub name: String,
    /// One-line description, copied into the report.
    #[serde(default)]
    pub description: String,
    /// Seed for everything random (sampling, generated shapes).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Folder that holds the real shapes (`tosca/`, `sumner/`); default `$TISIM_DATA_DIR`.
    #[serde(default)]
    pub data_dir: Option<PathBuf>,
    /// Where the shapes come from.
    pub dataset: DatasetConfig,
    /// Repairs and scale normalisation applied to every shape.
    #[serde(default)]
    pub preprocess: PreprocessConfig,
    /// Welded variants to add.
    #[serde(default)]
    pub welding: Option<WeldingConfig>,
    /// The methods to compare shapes with.
    pub methods: Vec<MethodConfig>,
    /// What to write besides the distance matrices and summaries.
    #[serde(default)]
    pub output: OutputConfig,
}

fn default_seed() -> u64 {
    1
}

/// The shapes of the experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DatasetConfig {
    /// The synthetic world of `datasets::synthetic`, made in code.
    Generated {
        /// Poses per class.
        #[serde(default = "default_poses")]
        n_poses: usize,
        /// Surface extraction grid step (model units).
        #[serde(default = "default_grid_step")]
        grid_step: f64,
        /// Joint bend range multiplier.
        #[serde(default = "default_bend_scale")]
        bend_scale: f64,
    },
    /// Mesh files under the data directory.
    Files {
        /// Groups of files, each with its class rule.
        sources: Vec<SourceConfig>,
    },
}

fn default_poses() -> usize {
    datasets::SyntheticParams::default().n_poses
}
fn default_grid_step() -> f64 {
    datasets::SyntheticParams::default().grid_step
}
fn default_bend_scale() -> f64 {
    datasets::SyntheticParams::default().bend_scale
}

/// A group of files: a glob relative to the data directory (`*` and `?` in the file name).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceConfig {
    /// For example `tosca/cat*.off`.
    pub glob: String,
    /// The class of every file in the group; default: the file name without its extension and
    /// trailing digits, dashes and underscores (`cat10` -> `cat`, `lion-03` -> `lion`).
    #[serde(default)]
    pub class: Option<String>,
    /// File names (without folder) to leave out.
    #[serde(default)]
    pub exclude: Vec<String>,
    /// Prefix for the shape names of this group (to keep names unique across groups).
    #[serde(default)]
    pub name_prefix: String,
}

/// Scale normalisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ScaleConfig {
    /// Keep the file's units.
    #[default]
    None,
    /// Unit surface area.
    UnitArea,
    /// Unit bounding-box diagonal.
    UnitDiagonal,
}

/// What to do with several connected components.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ComponentsConfig {
    /// Keep every component.
    #[default]
    KeepAll,
    /// Keep only the largest.
    KeepLargest,
}

/// Preprocessing of every shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct PreprocessConfig {
    /// Scale normalisation.
    #[serde(default)]
    pub scale: ScaleConfig,
    /// Component policy of the repairs.
    #[serde(default)]
    pub components: ComponentsConfig,
}

/// Welded variants: for every shape whose name matches one of `shapes`, a variant
/// `NAME-welded` of the same class, if the search finds at least one weld.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeldingConfig {
    /// Name globs (`*`, `?`) of the shapes to weld.
    #[serde(default = "all_shapes")]
    pub shapes: Vec<String>,
    /// Welds per shape.
    #[serde(default = "default_n_welds")]
    pub n_welds: usize,
    /// Largest gap, relative to sqrt(area).
    #[serde(default = "default_max_gap")]
    pub max_gap: f64,
    /// Smallest geodesic distance before welding, relative to sqrt(area).
    #[serde(default = "default_min_geodesic")]
    pub min_geodesic: f64,
    /// Smallest distance between two welds, relative to sqrt(area).
    #[serde(default = "default_min_separation")]
    pub min_separation: f64,
}

fn all_shapes() -> Vec<String> {
    vec!["*".into()]
}
fn default_n_welds() -> usize {
    datasets::WeldParams::default().n_welds
}
fn default_max_gap() -> f64 {
    datasets::WeldParams::default().max_gap
}
fn default_min_geodesic() -> f64 {
    datasets::WeldParams::default().min_geodesic
}
fn default_min_separation() -> f64 {
    datasets::WeldParams::default().min_separation
}

impl WeldingConfig {
    /// The library parameters.
    pub fn params(&self) -> datasets::WeldParams {
        datasets::WeldParams {
            n_welds: self.n_welds,
            max_gap: self.max_gap,
            min_geodesic: self.min_geodesic,
            min_separation: self.min_separation,
            pairs: Vec::new(),
        }
    }
}

/// A D2 histogram range: `"per-pair"` or a number (in the units after preprocessing).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RangeConfig {
    /// A fixed upper end.
    Fixed(f64),
    /// `"per-pair"`.
    Named(RangeName),
}

/// The named ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RangeName {
    /// The larger of the two shapes' largest distances.
    PerPair,
}

/// One method and its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MethodConfig {
    /// The D2 shape distribution (Osada et al. 2002) with the earth mover's distance.
    D2 {
        /// Label in outputs; default `d2`.
        #[serde(default)]
        name: Option<String>,
        /// Points drawn on each surface.
        #[serde(default = "d2_points")]
        n_points: usize,
        /// Random pairs of points.
        #[serde(default = "d2_pairs")]
        n_pairs: usize,
        /// Histogram bins (the paper: 125).
        #[serde(default = "d2_bins")]
        n_bins: usize,
        /// Histogram range.
        #[serde(default = "d2_range")]
        range: RangeConfig,
    },
}

fn d2_points() -> usize {
    descriptors::D2Params::default().n_points
}
fn d2_pairs() -> usize {
    descriptors::D2Params::default().n_pairs
}
fn d2_bins() -> usize {
    descriptors::D2Params::default().n_bins
}
fn d2_range() -> RangeConfig {
    RangeConfig::Named(RangeName::PerPair)
}

impl MethodConfig {
    /// The label used in file names and tables.
    pub fn name(&self) -> String {
        match self {
            MethodConfig::D2 { name, .. } => name.clone().unwrap_or_else(|| "d2".into()),
        }
    }
}

/// Output options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Write MDS maps, ROC curves and heat maps.
    #[serde(default = "yes")]
    pub plots: bool,
    /// Plot formats: `png`, `svg`.
    #[serde(default = "default_formats")]
    pub formats: Vec<String>,
}

fn yes() -> bool {
    true
}
fn default_formats() -> Vec<String> {
    vec!["png".into(), "svg".into()]
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            plots: true,
            formats: default_formats(),
        }
    }
}

impl Config {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config {}", path.display()))?;
        let config: Config =
            toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        config
            .check()
            .with_context(|| format!("{}: invalid config", path.display()))?;
        Ok(config)
    }

    /// Checks values that the types alone do not.
    pub fn check(&self) -> Result<()> {
        if self.name.is_empty() || self.name.contains(['/', '\\']) || self.name.starts_with('.') {
            bail!("name = {:?}: must be a plain folder name", self.name);
        }
        if self.methods.is_empty() {
            bail!("methods: at least one [[methods]] entry is needed");
        }
        let mut names: Vec<String> = self.methods.iter().map(|m| m.name()).collect();
        names.sort();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            bail!(
                "methods: two methods are named '{}'; give one a `name`",
                w[0]
            );
        }
        match &self.dataset {
            DatasetConfig::Generated {
                n_poses,
                grid_step,
                bend_scale,
            } => {
                if *n_poses == 0 {
                    bail!("dataset.n_poses = 0: at least one pose is needed");
                }
                if !(grid_step.is_finite() && *grid_step >= 0.01 && *grid_step <= 0.2) {
                    bail!("dataset.grid_step = {grid_step}: expected a step between 0.01 and 0.2");
                }
                if !(bend_scale.is_finite() && *bend_scale >= 0.0) {
                    bail!("dataset.bend_scale = {bend_scale}: expected a number >= 0");
                }
            }
            DatasetConfig::Files { sources } => {
                if sources.is_empty() {
                    bail!("dataset.sources: at least one source is needed");
                }
            }
        }
        if let Some(w) = &self.welding {
            for (key, v) in [
                ("welding.max_gap", w.max_gap),
                ("welding.min_geodesic", w.min_geodesic),
                ("welding.min_separation", w.min_separation),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("{key} = {v}: expected a number >= 0");
                }
            }
        }
        for m in &self.methods {
            match m {
                MethodConfig::D2 {
                    n_points,
                    n_pairs,
                    n_bins,
                    range,
                    ..
                } => {
                    if *n_points < 2 || *n_pairs == 0 || *n_bins == 0 {
                        bail!(
                            "methods '{}': n_points must be >= 2, n_pairs and n_bins >= 1",
                            m.name()
                        );
                    }
                    if let RangeConfig::Fixed(r) = range
                        && !(r.is_finite() && *r > 0.0)
                    {
                        bail!(
                            "methods '{}': range = {r}: expected \"per-pair\" or a number > 0",
                            m.name()
                        );
                    }
                }
            }
        }
        for f in &self.output.formats {
            if f != "png" && f != "svg" {
                bail!("output.formats: unknown format '{f}' (expected \"png\" or \"svg\")");
            }
        }
        Ok(())
    }

    /// Whether the dataset reads files (and so needs a data directory).
    pub fn needs_data_dir(&self) -> bool {
        matches!(self.dataset, DatasetConfig::Files { .. })
    }
}

/// Shell-style matching of `*` and `?` against a whole name.
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    // Iterative matcher with backtracking to the last star.
    let (mut pi, mut ni, mut star, mut mark) = (0, 0, None, 0);
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ni;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ni = mark;
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

/// The default class of a file: its stem without trailing digits, dashes and underscores.
pub fn class_from_stem(stem: &str) -> String {
    let trimmed = stem.trim_end_matches(|c: char| c.is_ascii_digit() || c == '-' || c == '_');
    if trimmed.is_empty() {
        stem.to_string()
    } else {
        trimmed.to_string()
    }
}
