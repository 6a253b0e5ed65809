//! Caches that follow the code: every method's records on a tiny fixed input, digested, against
//! a table of the digest each cache key must give.
//!
//! A cached record is served whenever its key matches, so a change to a method's output that
//! leaves its key alone makes a warm run serve the old output as if it were the new. The
//! table pins, for each method of `tests/fixtures/golden.toml` (every kind, on the four meshes
//! of `tests/fixtures/golden/`), its run key (the method's parameters and key versions, the
//! shapes, the keys of what it needs) and a digest of its records (every number rounded to
//! eight significant digits, so that the last bits of another machine's arithmetic do not
//! count). A new output under an old key fails and says which version to bump; a new key
//! fails and prints the table's new line.

use std::fmt::Debug;
use std::path::Path;

use crate::config::Config;
use crate::methods::{self, Computed, RunContext};
use crate::pairwise::{PairRecords, Record, Scalar};
use crate::progress::Progress;
use crate::store::{Cache, sha256_hex};

/// (method, first 16 hex digits of its run key, first 16 of its records' digest).
const GOLDEN: &[(&str, &str, &str)] = &[
    ("d2", "e1902f125ce3b1ac", "16a63f7c2be9b0b8"),
    ("d2-fps", "5f7bc829cee49ff5", "4283d4e0a049a38f"),
    ("icp", "728a87eca72641f3", "5d6dfce2f46b8b4f"),
    ("shape-dna", "831e44ac4895314c", "27882adf9a45f7c6"),
    ("shape-dna-sampled", "16d3457ac3386f9a", "0e94f0e88832360f"),
    ("gmds", "f7cc5a26277e1215", "c00ea87f68a02bc2"),
    ("gmds-sample-mesh", "e8e3e30cb387517a", "de9d40ef6e16e20b"),
    ("joint", "129dc3addbf9406b", "f17fa4892d113c04"),
    ("joint-one-sided", "4cb9e202ec8adbc4", "1956df1e277610a6"),
    ("joint-surface", "9bd8d7ccea465b98", "4f067c86f6fad165"),
];

/// Where each method kind's key version is.
fn version_of(kind: &str) -> &'static str {
    match kind {
        "d2" => "\"d2 vN\" in experiments/src/methods/d2.rs (describe_key)",
        "icp" => "\"icp vN\" in experiments/src/methods/icp.rs (compare_key)",
        "shape-dna" => "\"shape-dna vN\" in experiments/src/methods/shape_dna.rs (describe_key)",
        "gmds" => "GMDS_KEY_VERSION in experiments/src/methods/gmds.rs",
        "joint" => "\"joint vN\" in experiments/src/methods/joint.rs (compare_key)",
        _ => "the method's key",
    }
}

/// Every number in `text` rounded to eight significant digits.
fn rounded(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut k = 0;
    while k < chars.len() {
        let starts_number = chars[k].is_ascii_digit()
            || (chars[k] == '-' && chars.get(k + 1).is_some_and(|c| c.is_ascii_digit()));
        let after_word = k > 0 && (chars[k - 1].is_alphanumeric() || chars[k - 1] == '_');
        if !starts_number || after_word {
            out.push(chars[k]);
            k += 1;
            continue;
        }
        let start = k;
        k += 1;
        while k < chars.len() {
            let c = chars[k];
            let sign_of_exponent = (c == '-' || c == '+') && matches!(chars[k - 1], 'e' | 'E');
            if c.is_ascii_digit() || c == '.' || c == 'e' || c == 'E' || sign_of_exponent {
                k += 1;
            } else {
                break;
            }
        }
        let token: String = chars[start..k].iter().collect();
        match token.parse::<f64>() {
            Ok(v) if token.contains(['.', 'e', 'E']) => out.push_str(&format!("{v:.7e}")),
            _ => out.push_str(&token),
        }
    }
    out
}

/// The records of a finished method as text, pair by pair, if they are of type `R`.
fn records_text<R: Record + Debug>(
    computed: &Computed,
    n: usize,
    symmetric: bool,
) -> Option<String> {
    let records = computed.records_of::<R>()?;
    let mut text = String::new();
    for (i, j) in PairRecords::<R>::pairs(n, symmetric) {
        text.push_str(&format!("{i} {j} {:?}\n", records.get(i, j)?));
    }
    Some(text)
}

#[test]
fn every_method_keeps_its_records_under_its_cache_key() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let config = Config::load(&root.join("golden.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("tisim-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = Cache::new(dir.join("cache"));
    let progress = Progress::new(true);
    let shapes = crate::dataset::build(&config, Some(&root), &cache, &progress).unwrap();
    let plan = methods::build(&config.methods, config.seed).unwrap();
    let context = RunContext {
        shapes: &shapes,
        cache: &cache,
        out: &dir,
        progress: &progress,
        work: methods::Work::Whole,
    };
    let (outcomes, _) = methods::run_all(&plan, &context);
    let n = shapes.len();
    let mut problems = Vec::new();
    let mut table = String::new();
    for (method, outcome) in plan.methods.iter().zip(outcomes) {
        let computed = outcome.unwrap_or_else(|e| panic!("{}: {e:#}", method.name()));
        let symmetric = method.is_symmetric();
        let text = records_text::<Scalar>(&computed, n, symmetric)
            .or_else(|| records_text::<methods::IcpRecord>(&computed, n, symmetric))
            .or_else(|| records_text::<methods::GmdsRecord>(&computed, n, symmetric))
            .or_else(|| records_text::<methods::JointRecord>(&computed, n, symmetric))
            .unwrap_or_else(|| panic!("{}: records of an unknown type", method.name()));
        let key = &computed.run_key[..16];
        let digest = &sha256_hex(rounded(&text).as_bytes())[..16];
        table.push_str(&format!(
            "    (\"{}\", \"{key}\", \"{digest}\"),\n",
            method.name()
        ));
        match GOLDEN.iter().find(|g| g.0 == method.name()) {
            Some(&(_, k, d)) if k == key && d != digest => problems.push(format!(
                "{}: its records changed but its cache key did not, so a warm cache would serve the old ones: bump {} and then update the table",
                method.name(),
                version_of(method.kind())
            )),
            Some(&(_, k, _)) if k == key => {}
            _ => problems.push(format!(
                "{}: its cache key is new (a version bumped, a parameter or the input changed)",
                method.name()
            )),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        problems.is_empty(),
        "{}\nThe table for experiments/src/golden.rs, once every change of output has its version bumped:\nconst GOLDEN: &[(&str, &str, &str)] = &[\n{table}];",
        problems.join("\n")
    );
}

#[test]
fn numbers_are_rounded_and_names_kept() {
    assert_eq!(
        rounded("P { x1: 0.123456789012, n: 12, y: -3e-7, v2: [1.0, 2] }"),
        "P { x1: 1.2345679e-1, n: 12, y: -3.0000000e-7, v2: [1.0000000e0, 2] }"
    );
}
