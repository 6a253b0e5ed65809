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

/// Which data set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DatasetKind {
    /// The synthetic world of `datasets::synthetic`, made in code.
    Generated,
    /// Mesh files under the data directory.
    Files,
}

/// The shapes of the experiment. The keys after `kind` belong to one kind each: `n_poses`,
/// `grid_step`, `bend_scale` to `generated`; `sources` to `files`. (A flat table rather than a
/// tagged enum, so that a bad value's error names its key.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetConfig {
    /// `generated` or `files`.
    pub kind: DatasetKind,
    /// Generated: poses per class.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_poses: Option<usize>,
    /// Generated: surface extraction grid step (model units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid_step: Option<f64>,
    /// Generated: joint bend range multiplier.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bend_scale: Option<f64>,
    /// Files: groups of files, each with its class rule.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sources: Vec<SourceConfig>,
}

impl DatasetConfig {
    /// The generator's parameters (defaults filled in), for `kind = "generated"`.
    pub fn synthetic_params(&self, seed: u64) -> datasets::SyntheticParams {
        let defaults = datasets::SyntheticParams::default();
        datasets::SyntheticParams {
            n_poses: self.n_poses.unwrap_or(defaults.n_poses),
            seed,
            grid_step: self.grid_step.unwrap_or(defaults.grid_step),
            bend_scale: self.bend_scale.unwrap_or(defaults.bend_scale),
        }
    }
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
    /// Factor applied to this group's coordinates when read, before `preprocess.scale`: brings
    /// sources in different units to one (with `preprocess.scale = "none"`). Default 1.
    #[serde(default = "unit_factor")]
    pub scale: f64,
}

fn unit_factor() -> f64 {
    1.0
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
    /// Another meshing of each shape: decimated to this many vertices by quadric error
    /// metrics (`mesh::decimate`), after the repairs and before the scaling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decimate: Option<usize>,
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
    /// The geodesic distances of the weld search.
    #[serde(default)]
    pub geodesic: geodesic::GeodesicMethod,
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
            geodesic: self.geodesic,
        }
    }
}

/// One `[[methods]]` entry: its `kind`, its `name`, and the kind's own keys, which the kind's
/// module in `methods/` reads and checks (so each method owns its keys).
///
/// An entry with `sweep = "KEY"` and a list for `KEY` is a sweep: [`Config::load`] expands it
/// into one method per value, named `NAME-VALUE`, each with `sweep` recording the group.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodConfig {
    /// Which method (`d2`, `icp`, `shape-dna`, ...).
    pub kind: String,
    /// Label in outputs; default: the kind.
    pub name: Option<String>,
    /// Every other key of the entry.
    pub keys: toml::Table,
    /// The sweep this entry belongs to: `key` is the swept key and `of` the sweep's name (empty
    /// before expansion).
    pub sweep: Option<SweepMember>,
}

/// One method of a sweep (`sweep_of` and `sweep` in the resolved config).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMember {
    /// The sweep's name: the entry's `name` (or kind) before expansion.
    pub of: String,
    /// The swept key.
    pub key: String,
}

impl MethodConfig {
    /// The label used in file names and tables.
    pub fn name(&self) -> String {
        self.name.clone().unwrap_or_else(|| self.kind.clone())
    }

    /// The value of the swept key, for a member of a sweep.
    pub fn swept_value(&self) -> Option<&toml::Value> {
        self.sweep.as_ref().and_then(|s| self.keys.get(&s.key))
    }
}

/// A swept value as it appears in a method's name: `0.01`, `10`, `min`.
pub fn value_label(value: &toml::Value) -> Option<String> {
    match value {
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(x) => Some(format!("{x}")),
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    }
}

/// Checks that every method's name (its `kind` where it has none, a sweep member's
/// `NAME-VALUE`) and every sweep's name are plain names: they name the method's matrices,
/// plots and checkpoints.
pub fn check_method_names(methods: &[MethodConfig]) -> Result<()> {
    for (k, entry) in methods.iter().enumerate() {
        let key = match (&entry.name, &entry.sweep) {
            (_, Some(sweep)) if !sweep.of.is_empty() => {
                check_plain_name(&format!("methods[{k}].sweep_of"), &sweep.of)?;
                format!("methods[{k}].name (the sweep of '{}')", sweep.of)
            }
            (Some(_), _) => format!("methods[{k}].name"),
            (None, _) => format!("methods[{k}].kind (its name, as it has no `name`)"),
        };
        check_plain_name(&key, &entry.name())?;
    }
    Ok(())
}

/// Expands every sweep entry (`sweep = "KEY"` with a list for KEY) into one entry per value.
fn expand_sweeps(methods: Vec<MethodConfig>) -> Result<Vec<MethodConfig>> {
    let mut expanded = Vec::with_capacity(methods.len());
    for (k, entry) in methods.into_iter().enumerate() {
        let Some(sweep) = entry.sweep.clone().filter(|s| s.of.is_empty()) else {
            expanded.push(entry);
            continue;
        };
        let base = entry.name();
        let values = match entry.keys.get(&sweep.key) {
            Some(toml::Value::Array(values)) if !values.is_empty() => values.clone(),
            other => bail!(
                "methods[{k}] ('{base}'): sweep = \"{key}\" needs {key} = [value, value, ...]; it is {}",
                other.map_or("not set".to_string(), |v| v.to_string()),
                key = sweep.key
            ),
        };
        for value in values {
            let label = value_label(&value).ok_or_else(|| {
                anyhow::anyhow!(
                    "methods[{k}] ('{base}'): {} = {value} cannot be swept: the values must be numbers, strings or booleans",
                    sweep.key
                )
            })?;
            let name = format!("{base}-{label}");
            check_plain_name(
                &format!("methods[{k}].{} = {value} (as in '{name}')", sweep.key),
                &name,
            )?;
            let mut keys = entry.keys.clone();
            keys.insert(sweep.key.clone(), value);
            expanded.push(MethodConfig {
                kind: entry.kind.clone(),
                name: Some(name),
                keys,
                sweep: Some(SweepMember {
                    of: base.clone(),
                    key: sweep.key.clone(),
                }),
            });
        }
    }
    Ok(expanded)
}

impl<'de> Deserialize<'de> for MethodConfig {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut keys = toml::Table::deserialize(deserializer)?;
        let mut string = |key: &str, what: &str| match keys.remove(key) {
            Some(toml::Value::String(value)) => Ok(Some(value)),
            Some(other) => Err(D::Error::custom(format!(
                "{key} = {other}: expected {what}, as a string"
            ))),
            None => Ok(None),
        };
        let kind = string("kind", "the name of a method")?
            .ok_or_else(|| D::Error::missing_field("kind"))?;
        let name = string("name", "a name")?;
        let swept = string("sweep", "the name of the key to sweep")?;
        let of = string("sweep_of", "the name of a sweep")?;
        let sweep = match (swept, of) {
            (Some(key), of) => Some(SweepMember {
                of: of.unwrap_or_default(),
                key,
            }),
            (None, Some(_)) => return Err(D::Error::custom("sweep_of needs sweep")),
            (None, None) => None,
        };
        Ok(Self {
            kind,
            name,
            keys,
            sweep,
        })
    }
}

impl Serialize for MethodConfig {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.keys.len() + 4))?;
        map.serialize_entry("kind", &self.kind)?;
        if let Some(name) = &self.name {
            map.serialize_entry("name", name)?;
        }
        if let Some(sweep) = &self.sweep {
            map.serialize_entry("sweep", &sweep.key)?;
            if !sweep.of.is_empty() {
                map.serialize_entry("sweep_of", &sweep.of)?;
            }
        }
        for (key, value) in &self.keys {
            map.serialize_entry(key, value)?;
        }
        map.end()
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
    /// Also draw the ROC curves with FAR on a log axis (`roc-log.*`), where the low-FAR end that
    /// separates good methods is visible.
    #[serde(default)]
    pub roc_log_far: bool,
    /// Draw each method's MDS map and heat map (off for a config of many sweep members, whose
    /// sweep plots and ROC curves say what it measures).
    #[serde(default = "yes")]
    pub method_plots: bool,
    /// Distance matrix files: `csv` (text with the shape names, which `scripts/` read) and
    /// `npy` (NumPy float64). A config of many sweep members may keep `npy` only.
    #[serde(default = "default_matrices")]
    pub matrices: Vec<String>,
}

fn yes() -> bool {
    true
}
fn default_formats() -> Vec<String> {
    vec!["png".into(), "svg".into()]
}
fn default_matrices() -> Vec<String> {
    vec!["csv".into(), "npy".into()]
}

impl OutputConfig {
    /// The methods (of `results`) that get their own MDS map and heat map: all of them, or
    /// none with `method_plots = false`.
    pub fn mapped<'a, T>(&self, results: &'a [T]) -> &'a [T] {
        if self.method_plots { results } else { &[] }
    }
}

impl Default for OutputConfig {
    fn default() -> Self {
        Self {
            plots: true,
            formats: default_formats(),
            roc_log_far: false,
            method_plots: true,
            matrices: default_matrices(),
        }
    }
}

impl Config {
    /// The config with the dataset's defaults written out (`methods::Plan::resolved` writes
    /// the methods').
    pub fn with_dataset_defaults(&self) -> Config {
        let mut resolved = self.clone();
        if self.dataset.kind == DatasetKind::Generated {
            let p = self.dataset.synthetic_params(self.seed);
            resolved.dataset.n_poses = Some(p.n_poses);
            resolved.dataset.grid_step = Some(p.grid_step);
            resolved.dataset.bend_scale = Some(p.bend_scale);
        }
        resolved
    }

    /// Reads a config file and checks what the config alone decides (the methods' own keys are
    /// checked when `methods::build` makes them).
    pub fn load(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read config {}", path.display()))?;
        let mut config: Config =
            toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        config.methods = expand_sweeps(std::mem::take(&mut config.methods))
            .with_context(|| format!("{}: invalid config", path.display()))?;
        config
            .check()
            .with_context(|| format!("{}: invalid config", path.display()))?;
        Ok(config)
    }

    /// Checks values that the types alone do not.
    pub fn check(&self) -> Result<()> {
        check_plain_name("name", &self.name)?;
        if self.methods.is_empty() {
            bail!("methods: at least one [[methods]] entry is needed");
        }
        let d = &self.dataset;
        match d.kind {
            DatasetKind::Generated => {
                if !d.sources.is_empty() {
                    bail!("dataset.sources: only for kind = \"files\"");
                }
                let p = d.synthetic_params(self.seed);
                if p.n_poses == 0 {
                    bail!("dataset.n_poses = 0: at least one pose is needed");
                }
                if !(p.grid_step.is_finite() && p.grid_step >= 0.01 && p.grid_step <= 0.2) {
                    bail!(
                        "dataset.grid_step = {}: expected a step between 0.01 and 0.2",
                        p.grid_step
                    );
                }
                if !(p.bend_scale.is_finite() && p.bend_scale >= 0.0) {
                    bail!(
                        "dataset.bend_scale = {}: expected a number >= 0",
                        p.bend_scale
                    );
                }
            }
            DatasetKind::Files => {
                for (key, set) in [
                    ("n_poses", d.n_poses.is_some()),
                    ("grid_step", d.grid_step.is_some()),
                    ("bend_scale", d.bend_scale.is_some()),
                ] {
                    if set {
                        bail!("dataset.{key}: only for kind = \"generated\"");
                    }
                }
                if d.sources.is_empty() {
                    bail!(
                        "dataset.sources: kind = \"files\" needs at least one [[dataset.sources]]"
                    );
                }
                for (k, source) in d.sources.iter().enumerate() {
                    // A prefix is part of each shape's name, which names `tisim pareto`'s files.
                    if !source.name_prefix.is_empty() {
                        check_plain_name(
                            &format!("dataset.sources[{k}].name_prefix"),
                            &source.name_prefix,
                        )?;
                    }
                    if !(source.scale.is_finite() && source.scale > 0.0) {
                        bail!(
                            "dataset.sources[{k}].scale = {}: expected a factor > 0",
                            source.scale
                        );
                    }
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
        for f in &self.output.formats {
            if f != "png" && f != "svg" {
                bail!("output.formats: unknown format '{f}' (expected \"png\" or \"svg\")");
            }
        }
        if self.output.matrices.is_empty() {
            bail!(
                "output.matrices = []: give \"csv\", \"npy\" or both (the distances are the results)"
            );
        }
        for f in &self.output.matrices {
            if f != "csv" && f != "npy" {
                bail!("output.matrices: unknown format '{f}' (expected \"csv\" or \"npy\")");
            }
        }
        Ok(())
    }

    /// Whether the dataset reads files (and so needs a data directory).
    pub fn needs_data_dir(&self) -> bool {
        self.dataset.kind == DatasetKind::Files
    }
}

/// The longest plain name, in bytes: outputs add to a name (`heatmap-NAME.png`,
/// `partial/NAME[START].pairs` with a start's name inside), and most file systems cap one path
/// component at 255 bytes.
pub const MAX_NAME_BYTES: usize = 100;

/// Checks that `value`, given for `key` (a config key or a command-line option), is a plain
/// name: one path component that names the same file on Linux, macOS and Windows. Every name
/// that becomes part of an output's path passes here, so that no output lands outside its
/// results folder and the folder can be copied to any machine as it is.
pub fn check_plain_name(key: &str, value: &str) -> Result<()> {
    const WINDOWS_RESERVED: [&str; 4] = ["con", "prn", "aux", "nul"];
    let stem = value
        .split('.')
        .next()
        .unwrap_or_default()
        .to_ascii_lowercase();
    let device = WINDOWS_RESERVED.contains(&stem.as_str())
        || ((stem.starts_with("com") || stem.starts_with("lpt"))
            && stem.len() == 4
            && stem.as_bytes()[3].is_ascii_digit());
    let problem = if value.is_empty() {
        Some("it is empty".to_string())
    } else if let Some(c) = value.chars().find(|&c| {
        c.is_control() || matches!(c, '/' | '\\' | '<' | '>' | ':' | '"' | '|' | '?' | '*')
    }) {
        Some(format!("it holds {c:?}"))
    } else if value.starts_with('.') {
        Some("it starts with '.'".into())
    } else if value.ends_with(['.', ' ']) {
        Some("it ends with '.' or a space".into())
    } else if value.len() > MAX_NAME_BYTES {
        Some(format!("it is {} bytes long", value.len()))
    } else if device {
        Some("it is a device name on Windows".into())
    } else {
        None
    };
    match problem {
        None => Ok(()),
        Some(problem) => bail!(
            "{key} = {value:?}: must be a plain name, since it names files and folders ({problem}; a plain name is at most {MAX_NAME_BYTES} bytes, without '/', '\\', '<', '>', ':', '\"', '|', '?', '*' or control characters, and neither starts with '.' nor ends with '.' or a space)"
        ),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_are_one_portable_path_component() {
        for name in [
            "gmds",
            "joint-from-icp",
            "gh-v3",
            "d2-0.01",
            "joint[icp]",
            "δ-1",
        ] {
            assert!(check_plain_name("name", name).is_ok(), "{name}");
        }
        let too_long = "x".repeat(MAX_NAME_BYTES + 1);
        for (name, problem) in [
            ("", "empty"),
            ("..", "starts with '.'"),
            (".hidden", "starts with '.'"),
            ("../../x", "'/'"),
            ("a\\b", "'\\\\'"),
            ("c:", "':'"),
            ("a\nb", "'\\n'"),
            ("trailing.", "ends with"),
            ("trailing ", "ends with"),
            ("NUL", "device"),
            ("com1.csv", "device"),
            (too_long.as_str(), "bytes long"),
        ] {
            let error = check_plain_name("methods[2].name", name)
                .unwrap_err()
                .to_string();
            assert!(
                error.starts_with("methods[2].name = ") && error.contains(problem),
                "{name:?}: {error}"
            );
        }
        assert!(check_plain_name("name", "common").is_ok(), "not a device");
    }
}
