//! `kind = "echo"` (tests only): a method that consumes another method's per-pair records, as
//! the joint distance will consume ICP's or GMDS's. Its distance is twice the other method's
//! for the same pair, so a test can check that the records arrived, in the right pairs.

use anyhow::Result;
use serde::{Deserialize, Serialize};

use super::icp::IcpRecord;
use super::{Configured, Inputs, Method, Need, Registration, keys_table, parse_keys};
use crate::codec::{Decoder, Encoder};
use crate::dataset::Shape;
use crate::pairwise::{Record, Scalar};
use crate::store::Cache;

pub const REGISTRATION: Registration = Registration {
    kind: "echo",
    parse,
};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Keys {
    /// The method whose records are echoed.
    of: String,
}

struct Echo {
    name: String,
    of: String,
}

fn parse(name: &str, keys: &toml::Table, _seed: u64) -> Result<Box<dyn Configured>> {
    let keys: Keys = parse_keys(keys, &[])?;
    Ok(Box::new(Echo {
        name: name.to_string(),
        of: keys.of,
    }))
}

impl Method for Echo {
    type Description = ();
    type Record = Scalar;

    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "echo"
    }
    fn resolved(&self) -> toml::Table {
        keys_table(&Keys {
            of: self.of.clone(),
        })
    }
    fn cache_kind(&self) -> &'static str {
        "echo"
    }
    fn describe_key(&self) -> String {
        "echo v1".into()
    }
    fn compare_key(&self) -> String {
        String::new()
    }
    fn is_symmetric(&self) -> bool {
        false
    }
    fn symmetrization(&self) -> eval::Symmetrization {
        eval::Symmetrization::Max
    }
    fn needs(&self) -> Vec<Need> {
        vec![Need {
            key: "of",
            method: self.of.clone(),
            kinds: &["icp", "echo"],
        }]
    }
    fn describe(&self, _shape: &Shape, _cache: &Cache) -> Result<()> {
        Ok(())
    }
    fn encode_description(&self, _description: &(), _out: &mut Encoder) {}
    fn decode_description(&self, _input: &mut Decoder) -> Option<()> {
        Some(())
    }
    fn compare(&self, _a: &(), _b: &(), (i, j): (usize, usize), inputs: &Inputs) -> Result<Scalar> {
        let other = match inputs.records::<IcpRecord>(&self.of) {
            Ok(records) => records.get(i, j).map(|r| r.distance()),
            Err(_) => inputs
                .records::<Scalar>(&self.of)?
                .get(i, j)
                .map(|r| r.distance()),
        };
        Ok(Scalar::exact(
            2.0 * other.ok_or_else(|| anyhow::anyhow!("no record for ({i}, {j})"))?,
        ))
    }
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use crate::run::{RunOptions, run};

    const CONFIG: &str = r#"
name = "needs"
[dataset]
kind = "generated"
n_poses = 2
grid_step = 0.08
[[methods]]
kind = "echo"
name = "twice-icp"
of = "icp"
[[methods]]
kind = "icp"
n_samples = 60
[output]
plots = false
"#;

    fn setup(name: &str, config: &str) -> (PathBuf, RunOptions) {
        let dir = std::env::temp_dir().join(format!("tisim-echo-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("needs.toml");
        std::fs::write(&path, config).unwrap();
        let options = RunOptions {
            results_root: dir.join("out"),
            data_dir: None,
            quiet: true,
            merge_of: None,
        };
        (path, options)
    }

    fn pairs(folder: &Path) -> Vec<(String, u64, u64, u64)> {
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(folder.join("manifest.json")).unwrap()).unwrap();
        manifest["methods"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                let p = &m["pairs"];
                (
                    m["name"].as_str().unwrap().to_string(),
                    p["total"].as_u64().unwrap(),
                    p["computed"].as_u64().unwrap(),
                    p["from_cache"].as_u64().unwrap(),
                )
            })
            .collect()
    }

    fn directed(folder: &Path, name: &str) -> Vec<f64> {
        let csv =
            std::fs::read_to_string(folder.join(format!("distances/{name}.directed.csv"))).unwrap();
        csv.lines()
            .skip(1)
            .flat_map(|l| {
                l.split(',')
                    .skip(1)
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    #[test]
    fn a_method_reads_another_methods_records_computed_once_and_cached() {
        let (config, options) = setup("once", CONFIG);
        let folder = run(&config, &options).unwrap();
        let first = pairs(&folder);
        // Listed first, the consumer still runs after ICP; each pair of each method once.
        assert_eq!(first.len(), 2);
        for (name, total, computed, cached) in &first {
            assert_eq!((computed, cached), (total, &0), "{name}");
        }
        let icp = directed(&folder, "icp");
        let echo = directed(&folder, "twice-icp");
        assert!(icp.iter().any(|&d| d > 0.0));
        for (e, i) in echo.iter().zip(&icp) {
            assert_eq!(*e, 2.0 * i, "the record of the same pair arrived");
        }
        // A rerun takes both from the cache.
        run(&config, &options).unwrap();
        for (name, total, computed, cached) in pairs(&folder) {
            assert_eq!((computed, cached), (0, total), "{name}");
        }
        // Other ICP parameters change ICP's records, so the consumer's too.
        std::fs::write(&config, CONFIG.replace("n_samples = 60", "n_samples = 61")).unwrap();
        run(&config, &options).unwrap();
        for (name, total, computed, _) in pairs(&folder) {
            assert_eq!(computed, total, "{name} is recomputed");
        }
    }

    #[test]
    fn unknown_cyclic_and_unfit_needs_are_errors_naming_the_key() {
        let error = |config: &str| {
            let (path, options) = setup("bad", config);
            format!("{:#}", run(&path, &options).unwrap_err())
        };
        let unknown = error(&CONFIG.replace("of = \"icp\"", "of = \"icpp\""));
        assert!(
            unknown.contains("twice-icp") && unknown.contains("of = \"icpp\""),
            "{unknown}"
        );
        let cycle = error(&CONFIG.replace(
            "[[methods]]\nkind = \"icp\"",
            "[[methods]]\nkind = \"echo\"\nname = \"b\"\nof = \"twice-icp\"\n[[methods]]\nkind = \"icp\"",
        ).replace("of = \"icp\"", "of = \"b\""));
        assert!(
            cycle.contains("cycle") && cycle.contains("twice-icp -> b -> twice-icp"),
            "{cycle}"
        );
        let unfit = error(&CONFIG.replace(
            "kind = \"icp\"\nn_samples = 60",
            "kind = \"d2\"\nname = \"icp\"",
        ));
        assert!(unfit.contains("is a d2 method"), "{unfit}");
    }
}
