//! Building the experiment's shapes: files found by glob (or the generated world), repaired and
//! normalised, plus their welded variants.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::codec::{Decoder, Encoder};
use crate::config::{
    ComponentsConfig, Config, DatasetKind, PreprocessConfig, ScaleConfig, WeldingConfig,
    class_from_stem, glob_match,
};
use crate::progress::Progress;
use crate::store::{Cache, mesh_from_bytes, mesh_hash, mesh_to_bytes, sha256_hex};

/// One shape of the experiment, ready for every method.
#[derive(Debug, Clone)]
pub struct Shape {
    /// Unique name.
    pub name: String,
    /// Class label (a welded variant has its original's class).
    pub class: String,
    /// Whether this is a welded variant.
    pub welded: bool,
    /// The preprocessed (and for variants, welded) mesh.
    pub mesh: mesh::Mesh,
    /// Its connected components (`shapes.csv`, the report; methods on a sample mesh refuse
    /// more than one).
    pub n_components: usize,
    /// Hash of `mesh`: the key of everything computed from it.
    pub hash: String,
    /// Where it came from: a file's path relative to the data directory, `generated`, or
    /// `weld of NAME`.
    pub source: String,
    /// Hash of the input file's bytes (or of the generated mesh).
    pub input_hash: String,
    /// The repairs done when reading.
    pub repairs: String,
    /// The scale factor applied.
    pub scale_factor: f64,
    /// The welds, for a welded variant.
    pub welds: Option<WeldRecord>,
    /// How much the welds shortened the original's geodesics, for a welded variant.
    pub shortening: Option<datasets::GeodesicShortening>,
}

impl Shape {
    /// An error unless the shape is one connected surface, for methods whose geodesics cannot
    /// cross between components (farthest-point sampling and the sample mesh would cover the
    /// component of the first sample only): it names the components' area shares and the
    /// setting that keeps the largest.
    pub fn require_one_component(&self) -> Result<()> {
        if self.n_components == 1 {
            return Ok(());
        }
        let components = self.mesh.connected_components();
        let areas = self.mesh.component_areas(&components);
        let total: f64 = areas.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        let shares: Vec<String> = areas
            .iter()
            .map(|a| format!("{:.1}%", 100.0 * a / total))
            .collect();
        bail!(
            "it has {} components (area shares {}) and geodesics do not cross between them, so this method would see one of them only: set [preprocess] components = \"keep-largest\" to compare the largest",
            components.len(),
            shares.join(", ")
        )
    }
}

/// Sources of the shortening report: 16 farthest-point sources reach every part of a shape
/// (their covering radius is about a quarter of its diameter), so a weld that shortens paths
/// anywhere shortens some of theirs; each costs two geodesic fields on the full mesh.
const SHORTENING_SOURCES: usize = 16;

/// A weld summary as it appears in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeldRecord {
    /// Welded vertex pairs.
    pub pairs: Vec<(usize, usize)>,
    /// Euclidean gaps (units after preprocessing).
    pub gaps: Vec<f64>,
    /// Geodesic distances before welding.
    pub geodesic_before: Vec<f64>,
    /// Geodesic distances after welding.
    pub geodesic_after: Vec<f64>,
    /// Welds asked for.
    pub requested: usize,
}

impl WeldRecord {
    /// The record as bytes, for the cache (exact, infinite distances included: a weld may join
    /// parts that were not connected before).
    fn encode(&self) -> Vec<u8> {
        let mut out = Encoder::new();
        let ends: Vec<usize> = self.pairs.iter().flat_map(|&(a, b)| [a, b]).collect();
        out.usizes(&ends)
            .f64s(&self.gaps)
            .f64s(&self.geodesic_before)
            .f64s(&self.geodesic_after)
            .usize(self.requested);
        out.finish()
    }

    /// The inverse of [`WeldRecord::encode`].
    fn decode(bytes: &[u8]) -> Option<Self> {
        let mut input = Decoder::new(bytes);
        let ends = input.usizes()?;
        let record = WeldRecord {
            pairs: ends.chunks_exact(2).map(|c| (c[0], c[1])).collect(),
            gaps: input.f64s()?,
            geodesic_before: input.f64s()?,
            geodesic_after: input.f64s()?,
            requested: input.usize()?,
        };
        let n = record.pairs.len();
        let sound = ends.len() == 2 * n
            && record.gaps.len() == n
            && record.geodesic_before.len() == n
            && record.geodesic_after.len() == n;
        input.finish(record).filter(|_| sound)
    }
}

/// A shape waiting to be loaded.
struct Pending {
    name: String,
    class: String,
    source: Source,
    /// The source's `scale`, applied before the normalisation.
    scale: f64,
}

enum Source {
    /// A file: where it is on this machine, and its path relative to the data directory (with
    /// `/` between folders), the one that `shapes.csv` and the manifest record, so that a
    /// results folder names its inputs the same way wherever it was computed.
    File {
        path: PathBuf,
        relative: String,
    },
    Generated(mesh::Mesh),
}

/// The shapes a config names, in a fixed order (by source, then file name), without loading them.
fn list(config: &Config, data_dir: Option<&Path>) -> Result<Vec<Pending>> {
    let mut pending = Vec::new();
    match config.dataset.kind {
        DatasetKind::Generated => {
            for shape in datasets::generate(&config.dataset.synthetic_params(config.seed)) {
                pending.push(Pending {
                    name: shape.name,
                    class: shape.class,
                    source: Source::Generated(shape.mesh),
                    scale: 1.0,
                });
            }
        }
        DatasetKind::Files => {
            let sources = &config.dataset.sources;
            let data_dir = data_dir.expect("checked by the caller");
            for (k, source) in sources.iter().enumerate() {
                if Path::new(&source.glob).has_root() || source.glob.contains('\\') {
                    bail!(
                        "dataset.sources[{k}].glob = {:?}: must be relative to the data directory, with '/' between folders (set data_dir or $TISIM_DATA_DIR to the folder the files are under)",
                        source.glob
                    );
                }
                let (folder, pattern) = match source.glob.rsplit_once('/') {
                    Some((folder, pattern)) => (Some(folder), pattern),
                    None => (None, source.glob.as_str()),
                };
                let relative = |file_name: &str| match folder {
                    Some(folder) => format!("{folder}/{file_name}"),
                    None => file_name.to_string(),
                };
                let folder = folder.map_or(data_dir.to_path_buf(), |f| data_dir.join(f));
                if folder.to_string_lossy().contains(['*', '?']) {
                    bail!(
                        "dataset.sources[{k}].glob = {:?}: wildcards are allowed in the file name only",
                        source.glob
                    );
                }
                let entries = std::fs::read_dir(&folder).with_context(|| {
                    format!("dataset.sources[{k}]: cannot list {}", folder.display())
                })?;
                let mut files: Vec<PathBuf> = entries
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.is_file())
                    .filter(|p| {
                        let file_name = p
                            .file_name()
                            .unwrap_or_default()
                            .to_string_lossy()
                            .to_string();
                        glob_match(pattern, &file_name) && !source.exclude.contains(&file_name)
                    })
                    .collect();
                files.sort();
                if files.is_empty() {
                    bail!(
                        "dataset.sources[{k}]: no file in {} matches '{pattern}'",
                        folder.display()
                    );
                }
                for path in files {
                    let stem = path
                        .file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .to_string();
                    let class = source
                        .class
                        .clone()
                        .unwrap_or_else(|| class_from_stem(&stem));
                    pending.push(Pending {
                        name: format!("{}{stem}", source.name_prefix),
                        class,
                        source: Source::File {
                            relative: relative(
                                &path.file_name().unwrap_or_default().to_string_lossy(),
                            ),
                            path,
                        },
                        scale: source.scale,
                    });
                }
            }
        }
    }
    let mut names: Vec<&str> = pending.iter().map(|p| p.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        bail!(
            "two shapes are named '{}': give one source a name_prefix",
            w[0]
        );
    }
    Ok(pending)
}

/// The largest component of a generated mesh, and the repair summary that says so.
fn largest_component(m: &mesh::Mesh, name: &str) -> Result<(mesh::Mesh, String)> {
    let mut soup = mesh::PolygonSoup::new();
    soup.positions = m.positions().to_vec();
    for t in m.triangles() {
        soup.push_face(t);
    }
    let options = mesh::RepairOptions {
        components: mesh::ComponentPolicy::KeepLargest,
        ..mesh::RepairOptions::none()
    };
    let (largest, report) = mesh::build_mesh(
        soup,
        &options,
        &mesh::Location::file(format!("generated {name}")),
    )?;
    Ok((largest, report.summary()))
}

/// A shape from a polygon soup given in memory (`tisim::api`), repaired and scaled as a file of
/// the data set is (but for a source's own scale factor, which only files have).
pub fn from_soup(
    name: &str,
    soup: mesh::PolygonSoup,
    preprocess: &PreprocessConfig,
    at: &mesh::Location,
) -> Result<Shape> {
    let (raw, report) = mesh::build_mesh(soup, &repair_options(preprocess), at)?;
    let input_hash = mesh_hash(&raw);
    let (raw, repairs) = decimated(raw, report.summary(), preprocess, name)?;
    let (mesh, scale_factor) = raw.normalized(normalization(preprocess));
    Ok(Shape {
        name: name.to_string(),
        class: String::new(),
        welded: false,
        hash: mesh_hash(&mesh),
        n_components: mesh.connected_components().len(),
        input_hash,
        mesh,
        source: "memory".to_string(),
        repairs,
        scale_factor,
        welds: None,
        shortening: None,
    })
}

/// `raw` decimated as `preprocess.decimate` asks (if it does), with the repair summary saying
/// so.
fn decimated(
    raw: mesh::Mesh,
    repairs: String,
    preprocess: &PreprocessConfig,
    name: &str,
) -> Result<(mesh::Mesh, String)> {
    let Some(target) = preprocess.decimate else {
        return Ok((raw, repairs));
    };
    let small = mesh::decimate(&raw, target)
        .with_context(|| format!("[preprocess] decimate = {target}: shape {name}"))?;
    let summary = format!("{repairs}; decimated from {} vertices", raw.n_vertices());
    Ok((small, summary))
}

fn repair_options(preprocess: &PreprocessConfig) -> mesh::RepairOptions {
    mesh::RepairOptions {
        components: match preprocess.components {
            ComponentsConfig::KeepAll => mesh::ComponentPolicy::KeepAll,
            ComponentsConfig::KeepLargest => mesh::ComponentPolicy::KeepLargest,
        },
        ..mesh::RepairOptions::default()
    }
}

fn normalization(preprocess: &PreprocessConfig) -> mesh::ScaleNormalization {
    match preprocess.scale {
        ScaleConfig::None => mesh::ScaleNormalization::None,
        ScaleConfig::UnitArea => mesh::ScaleNormalization::UnitArea,
        ScaleConfig::UnitDiagonal => mesh::ScaleNormalization::UnitDiagonal,
    }
}

/// Loads, repairs, normalises and welds every shape of the config.
pub fn build(
    config: &Config,
    data_dir: Option<&Path>,
    cache: &Cache,
    progress: &Progress,
) -> Result<Vec<Shape>> {
    let pending = list(config, data_dir)?;
    let repair = repair_options(&config.preprocess);
    let normalization = normalization(&config.preprocess);
    let bar = progress.stage(
        "load",
        "reading, repairing and scaling the meshes (or making them)",
        pending.len(),
    );
    let mut shapes: Vec<Shape> = pending
        .into_par_iter()
        .map(|p| -> Result<Shape> {
            // Whether the mesh was read back from the cache: left out of the stage's rate.
            let mut read_back = false;
            let (raw, source, input_hash, repairs) = match p.source {
                Source::File { path, relative } => {
                    let bytes = std::fs::read(&path)
                        .with_context(|| format!("cannot read {}", path.display()))?;
                    let input_hash = sha256_hex(&bytes);
                    let key = match config.preprocess.decimate {
                        None => sha256_hex(format!("{input_hash}|{repair:?}").as_bytes()),
                        Some(n) => sha256_hex(
                            format!("{input_hash}|{repair:?}|decimate v1 {n}").as_bytes(),
                        ),
                    };
                    let (m, summary) = match cache.get("mesh", &key, mesh_from_bytes) {
                        Some(cached) => {
                            read_back = true;
                            cached
                        }
                        None => {
                            let format = mesh::MeshFormat::from_path(&path)?;
                            let at = mesh::Location::file(&path);
                            let soup = mesh::io::parse_polygons(&bytes, format, &at)?;
                            let (m, report) = mesh::build_mesh(soup, &repair, &at)?;
                            let (m, summary) =
                                decimated(m, report.summary(), &config.preprocess, &p.name)?;
                            cache.put("mesh", &key, &mesh_to_bytes(&m, &summary))?;
                            (m, summary)
                        }
                    };
                    (m, relative, input_hash, summary)
                }
                Source::Generated(m) => {
                    let hash = mesh_hash(&m);
                    // A generated mesh needs no repair, but the component policy is the
                    // config's choice and holds for it as for a file.
                    let (m, repairs) = match repair.components {
                        mesh::ComponentPolicy::KeepLargest
                            if m.connected_components().len() > 1 =>
                        {
                            largest_component(&m, &p.name)?
                        }
                        _ => (m, "no repairs".to_string()),
                    };
                    let (m, repairs) = decimated(m, repairs, &config.preprocess, &p.name)?;
                    (m, "generated".to_string(), hash, repairs)
                }
            };
            let raw = if p.scale == 1.0 {
                raw
            } else {
                raw.scaled(p.scale)
            };
            let (mesh, normalization_factor) = raw.normalized(normalization);
            let scale_factor = p.scale * normalization_factor;
            if read_back {
                bar.inc_read_back(1);
            } else {
                bar.inc(1);
            }
            Ok(Shape {
                name: p.name,
                class: p.class,
                welded: false,
                hash: mesh_hash(&mesh),
                n_components: mesh.connected_components().len(),
                mesh,
                source,
                input_hash,
                repairs,
                scale_factor,
                welds: None,
                shortening: None,
            })
        })
        .collect::<Result<_>>()?;
    bar.finish();

    if let Some(welding) = &config.welding {
        // A name that matches nothing is a typo, not a request for no weld.
        if let Some(unmatched) = welding
            .shapes
            .iter()
            .find(|g| !shapes.iter().any(|s| glob_match(g, &s.name)))
        {
            bail!(
                "[welding] shapes: \"{unmatched}\" matches no shape of the data set ({} shapes, for example {})",
                shapes.len(),
                shapes
                    .iter()
                    .take(3)
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        let to_weld: Vec<&Shape> = shapes
            .iter()
            .filter(|s| welding.shapes.iter().any(|g| glob_match(g, &s.name)))
            .collect();
        let bar = progress.stage(
            "weld",
            "searching each shape for parts that nearly touch, and welding them",
            to_weld.len(),
        );
        let variants: Vec<Option<Shape>> = to_weld
            .par_iter()
            .map(|s| {
                let (variant, read_back) = welded_variant(s, welding, cache)?;
                if read_back {
                    bar.inc_read_back(1);
                } else {
                    bar.inc(1);
                }
                Ok(variant)
            })
            .collect::<Result<_>>()?;
        bar.finish();
        shapes.extend(variants.into_iter().flatten());
    }
    Ok(shapes)
}

/// The welded variant of a shape, or `None` when the search finds no pair to weld; and whether
/// its search and measurements were all read back from the cache.
fn welded_variant(
    shape: &Shape,
    welding: &WeldingConfig,
    cache: &Cache,
) -> Result<(Option<Shape>, bool)> {
    let params = welding.params();
    // The search and its measurements are cached; the welded mesh is rebuilt from the pairs.
    let key = sha256_hex(format!("{}|{:?}|record v3", shape.hash, params).as_bytes());
    let n_vertices = shape.mesh.n_vertices();
    let mut read_back = true;
    let record: WeldRecord = match cache.get("weld", &key, |bytes| {
        WeldRecord::decode(bytes).filter(|r| {
            r.pairs
                .iter()
                .all(|&(a, b)| a < n_vertices && b < n_vertices)
        })
    }) {
        Some(record) => record,
        None => {
            read_back = false;
            let (_, report) = datasets::weld(&shape.mesh, &params)
                .with_context(|| format!("welding {}", shape.name))?;
            let record = WeldRecord {
                pairs: report.pairs.iter().map(|p| (p.a, p.b)).collect(),
                gaps: report.pairs.iter().map(|p| p.gap).collect(),
                geodesic_before: report.pairs.iter().map(|p| p.geodesic_before).collect(),
                geodesic_after: report.pairs.iter().map(|p| p.geodesic_after).collect(),
                requested: report.requested,
            };
            cache.put("weld", &key, &record.encode())?;
            record
        }
    };
    if record.pairs.is_empty() {
        return Ok((None, read_back));
    }
    let mesh = datasets::weld_pairs(&shape.mesh, &record.pairs)
        .with_context(|| format!("welding {}", shape.name))?;
    let hash = mesh_hash(&mesh);
    let (shortening, shortening_read_back) =
        geodesic_shortening(shape, &mesh, &hash, welding, cache)?;
    let variant = Shape {
        name: format!("{}-welded", shape.name),
        class: shape.class.clone(),
        welded: true,
        hash,
        n_components: mesh.connected_components().len(),
        mesh,
        source: format!("weld of {}", shape.name),
        input_hash: shape.input_hash.clone(),
        repairs: shape.repairs.clone(),
        scale_factor: shape.scale_factor,
        welds: Some(record),
        shortening: Some(shortening),
    };
    Ok((Some(variant), read_back && shortening_read_back))
}

/// The shortening report of `welded` (hash `welded_hash`), a welded variant of `shape`, and
/// whether it was read back from the cache.
fn geodesic_shortening(
    shape: &Shape,
    welded: &mesh::Mesh,
    welded_hash: &str,
    welding: &WeldingConfig,
    cache: &Cache,
) -> Result<(datasets::GeodesicShortening, bool)> {
    let method = welding.geodesic;
    let key = sha256_hex(
        format!(
            "{}|{welded_hash}|{}|{SHORTENING_SOURCES}|shortening v1",
            shape.hash,
            method.name()
        )
        .as_bytes(),
    );
    if let Some(cached) = cache.get("weld-shortening", &key, decode_shortening) {
        return Ok((cached, true));
    }
    let shortening = datasets::geodesic_shortening(&shape.mesh, welded, SHORTENING_SOURCES, method)
        .with_context(|| format!("measuring the welds of {}", shape.name))?;
    cache.put("weld-shortening", &key, &encode_shortening(&shortening))?;
    Ok((shortening, false))
}

fn encode_shortening(s: &datasets::GeodesicShortening) -> Vec<u8> {
    let mut out = Encoder::new();
    out.usize(s.n_sources)
        .usize(s.n_pairs)
        .f64s(&[s.mean, s.share_shortened, s.max])
        .usize(s.newly_connected);
    out.finish()
}

fn decode_shortening(bytes: &[u8]) -> Option<datasets::GeodesicShortening> {
    let mut input = Decoder::new(bytes);
    let n_sources = input.usize()?;
    let n_pairs = input.usize()?;
    let figures = input.f64s()?;
    let newly_connected = input.usize()?;
    let [mean, share_shortened, max] = figures[..] else {
        return None;
    };
    input.finish(datasets::GeodesicShortening {
        n_sources,
        n_pairs,
        mean,
        share_shortened,
        max,
        newly_connected,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generated(components: &str) -> Vec<Shape> {
        let text = format!(
            "name = \"c\"\n[dataset]\nkind = \"generated\"\nn_poses = 2\ngrid_step = 0.08\n[preprocess]\ncomponents = \"{components}\"\n[[methods]]\nkind = \"d2\"\n"
        );
        let config: Config = toml::from_str(&text).unwrap();
        let dir =
            std::env::temp_dir().join(format!("tisim-dataset-{components}-{}", std::process::id()));
        let cache = Cache::new(dir.clone());
        let shapes = build(&config, None, &cache, &Progress::new(true)).unwrap();
        let _ = std::fs::remove_dir_all(dir);
        shapes
    }

    #[test]
    fn the_component_policy_holds_for_generated_shapes() {
        // At this step a quadruped's surface extraction leaves a speck beside it.
        let all = generated("keep-all");
        let several: Vec<&Shape> = all.iter().filter(|s| s.n_components > 1).collect();
        assert!(
            !several.is_empty(),
            "no generated shape of several components"
        );
        let largest = generated("keep-largest");
        for (kept, whole) in largest.iter().zip(&all) {
            assert_eq!(kept.n_components, 1, "{}", kept.name);
            assert_eq!(kept.mesh.connected_components().len(), 1, "{}", kept.name);
            assert_eq!(
                kept.input_hash, whole.input_hash,
                "{}: the same input",
                kept.name
            );
            if whole.n_components > 1 {
                assert!(kept.mesh.n_vertices() < whole.mesh.n_vertices());
                assert!(
                    kept.repairs.contains("component"),
                    "{}: {}",
                    kept.name,
                    kept.repairs
                );
            } else {
                assert_eq!(kept.hash, whole.hash, "{}: untouched", kept.name);
            }
        }
    }
}
