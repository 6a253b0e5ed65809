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
