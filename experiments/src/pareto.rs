//! `tisim pareto CONFIG --pairs PROBE:MODEL,...`: the Pareto frontiers of named pairs by a
//! joint method of the config, with the deformed probe at every λ (the paper's Figs. 7–8).
//!
//! Writes to `RESULTS/NAME/pareto/` (or `pareto-LABEL/`): `frontier.csv` (every λ of every pair), `frontier.png`
//! (the frontiers on one plot, log-log), `morph-PROBE-MODEL.png` (the probe, deformed, at five
//! λ values over the model's samples) and `morphs/PROBE-MODEL/` (the model's sample mesh and
//! the deformed probe at every λ as OFF meshes). The methods the joint method starts from run
//! first on the named shapes only (cached like any run).

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};

use crate::config::Config;
use crate::dataset::{self, Shape};
use crate::methods::{self, Morph, RunContext};
use crate::outputs::write_text;
use crate::plots;
use crate::progress::Progress;
use crate::run::{RunOptions, resolve_data_dir};
use crate::store::Cache;

/// Runs `tisim pareto`; returns the folder written.
pub fn pareto(
    config_path: &std::path::Path,
    options: &RunOptions,
    pairs: &[String],
    method: Option<&str>,
    label: Option<&str>,
    morphs_too: bool,
) -> Result<PathBuf> {
    let config = Config::load(config_path)?;
    // The methods are made (their keys checked) before any work.
    let plan = methods::build(&config.methods, config.seed)?;
    let folder = match label {
        Some(label) => {
            crate::config::check_plain_name("--label", label)?;
            format!("pareto-{label}")
        }
        None => "pareto".to_string(),
    };
    let data_dir = resolve_data_dir(&config, options)?;
    let cache = Cache::new(options.results_root.join("cache"));
    let out = options.results_root.join(&config.name).join(folder);
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let progress = Progress::new(options.quiet);
    let shapes = dataset::build(&config, data_dir.as_deref(), &cache, &progress)?;
    let named = parse_pairs(pairs, &shapes)?;
    if morphs_too {
        // A pair's label (PROBE-MODEL) names its morph files: checked before any work.
        for &(i, j) in &named {
            let label = format!("{}-{}", shapes[i].name, shapes[j].name);
            crate::config::check_plain_name("--pairs (as the pair's files)", &label)?;
        }
    }

    // The frontier method, then the methods it starts from.
    let joints: Vec<&str> = plan
        .methods
        .iter()
        .filter(|m| m.frontiers().is_some())
        .map(|m| m.name())
        .collect();
    let chosen = match method {
        Some(name) if joints.contains(&name) => name,
        Some(name) => bail!(
            "--method {name}: the config has no method of that name that sweeps frontiers (it has {})",
            list(&joints)
        ),
        None => *joints.first().ok_or_else(|| {
            anyhow!("the config has no method that sweeps frontiers (kind \"joint\")")
        })?,
    };
    let joint_entry = plan
        .methods
        .iter()
        .find(|m| m.name() == chosen)
        .expect("listed above");
    let needs: Vec<String> = joint_entry.needs().into_iter().map(|n| n.method).collect();
    let entries = |names: &[&str]| {
        config
            .methods
            .iter()
            .filter(|m| names.contains(&m.name().as_str()))
            .cloned()
            .collect::<Vec<_>>()
    };
    let need_names: Vec<&str> = needs.iter().map(String::as_str).collect();
    let needs_plan = methods::build(&entries(&need_names), config.seed)?;
    // The joint method is built with the methods it names, which its checks require.
    let joint_plan = methods::build(
        &entries(&[&[chosen], &need_names[..]].concat()),
        config.seed,
    )?;

    // Only the named shapes take part.
    let mut used: Vec<usize> = named.iter().flat_map(|&(i, j)| [i, j]).collect();
    used.sort_unstable();
    used.dedup();
    let subset: Vec<Shape> = used.iter().map(|&k| shapes[k].clone()).collect();
    let local = |k: usize| used.binary_search(&k).expect("a used shape");
    let local_pairs: Vec<(usize, usize)> =
        named.iter().map(|&(i, j)| (local(i), local(j))).collect();
    let context = RunContext {
        shapes: &subset,
        cache: &cache,
        out: &out,
        progress: &progress,
        work: methods::Work::Whole,
    };
    let (outcomes, inputs) = methods::run_all(&needs_plan, &context);
    for (m, outcome) in needs_plan.methods.iter().zip(outcomes) {
        outcome.with_context(|| format!("{} (a start of {chosen})", m.name()))?;
    }
    let joint = joint_plan
        .methods
        .iter()
        .find(|m| m.name() == chosen)
        .and_then(|m| m.frontiers())
        .expect("a method with frontiers, as listed above");
    let stage = progress.stage(
        &format!("{chosen} frontiers"),
        "sweeping λ for each named pair, keeping the deformed probe",
        local_pairs.len(),
    );
    let morphs = joint.frontiers(&context, &inputs, &local_pairs)?;
    stage.inc(local_pairs.len() as u64);
    stage.finish();

    let labels: Vec<String> = local_pairs
        .iter()
        .map(|&(i, j)| format!("{}-{}", subset[i].name, subset[j].name))
        .collect();
    let probe_classes: Vec<&str> = local_pairs
        .iter()
        .map(|&(i, _)| subset[i].class.as_str())
        .collect();
    write_text(&out.join("frontier.csv"), &frontier_csv(&labels, &morphs))?;
    write_text(
        &out.join("pareto.md"),
        &pareto_md(&config.name, chosen, &labels, &probe_classes, &morphs),
    )?;
    let curves: Vec<(String, Vec<(f64, f64)>)> = labels
        .iter()
        .zip(&morphs)
        .map(|(l, m)| (l.clone(), m.frontier.normalized()))
        .collect();
    plots::frontier_plot(
        &out.join("frontier"),
        &config.output.formats,
        chosen,
        &curves,
    )?;
    if morphs_too {
        for (label, morph) in labels.iter().zip(&morphs) {
            write_morph_meshes(&out.join("morphs").join(label), morph)?;
            plots::morph_picture(
                &out.join(format!("morph-{label}")),
                &config.output.formats,
                label,
                morph,
            )?;
        }
    }
    Ok(out)
}

fn list(names: &[&str]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// `PROBE:MODEL` names as shape indices.
fn parse_pairs(pairs: &[String], shapes: &[Shape]) -> Result<Vec<(usize, usize)>> {
    if pairs.is_empty() {
        bail!("--pairs: name at least one pair, as PROBE:MODEL");
    }
    let find = |name: &str| {
        shapes.iter().position(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = shapes.iter().map(|s| s.name.as_str()).collect();
            anyhow!(
                "--pairs: the data set has no shape named '{name}' (it has {})",
                names.join(", ")
            )
        })
    };
    pairs
        .iter()
        .map(|pair| {
            let (probe, model) = pair
                .split_once(':')
                .ok_or_else(|| anyhow!("--pairs: '{pair}' is not PROBE:MODEL"))?;
            let (i, j) = (find(probe)?, find(model)?);
            if i == j {
                bail!("--pairs: '{pair}' compares a shape with itself");
            }
            Ok((i, j))
        })
        .collect()
}

/// The pairs' scalar distances; for a few pairs, for each two at how many λ one frontier lies
/// below the other (d_int + λ d_ext smaller: each point minimises that sum at its λ, so this
/// compares the frontiers' lower envelopes there); for many, the scalars by probe class.
fn pareto_md(
    config: &str,
    method: &str,
    labels: &[String],
    probe_classes: &[&str],
    morphs: &[Morph],
) -> String {
    use joint::Scalarization;
    let mut text = format!(
        "# Pareto frontiers: {config}, method {method}\n\nTerms divided by the probe's squared geodesic diameter; the configured scalar is the run's distance of the pair, divided as the method's `normalize` says. Written by `tisim pareto`; the points are in `frontier.csv`.\n\n| pair (probe-model) | configured scalar | λ-norm at λ = 1 | area | utopia |\n|---|---:|---:|---:|---:|\n"
    );
    for (label, morph) in labels.iter().zip(morphs) {
        // Only where λ = 1 was fitted: elsewhere the λ-norm reads points of other λ.
        let fitted = morph.frontier.points.iter().any(|p| p.lambda == 1.0);
        let at_one = if fitted {
            format!(
                "{:.3e}",
                Scalarization::LambdaNorm(1.0).value(&morph.frontier)
            )
        } else {
            "– (λ = 1 not swept)".to_string()
        };
        text.push_str(&format!(
            "| {label} | {:.3e} | {at_one} | {:.3e} | {:.3e} |\n",
            morph.value,
            Scalarization::Area.value(&morph.frontier),
            Scalarization::Utopia.value(&morph.frontier),
        ));
    }
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by(|&a, &b| morphs[a].value.total_cmp(&morphs[b].value));
    let ordered: Vec<&str> = order.iter().map(|&k| labels[k].as_str()).collect();
    text.push_str(&format!(
        "\nBy the configured scalar, lowest first: {}.\n",
        ordered.join(" < ")
    ));
    if labels.len() > 6 {
        let mut classes: Vec<&str> = probe_classes.to_vec();
        classes.sort_unstable();
        classes.dedup();
        text.push_str(
            "\n| probe class | pairs | median | lowest | highest |\n|---|---:|---:|---:|---:|\n",
        );
        for class in classes {
            let mut values: Vec<f64> = morphs
                .iter()
                .zip(probe_classes)
                .filter(|(_, c)| **c == class)
                .map(|(m, _)| m.value)
                .collect();
            values.sort_by(f64::total_cmp);
            let k = values.len();
            let median = if k % 2 == 1 {
                values[k / 2]
            } else {
                0.5 * (values[k / 2 - 1] + values[k / 2])
            };
            text.push_str(&format!(
                "| {class} | {k} | {median:.3e} | {:.3e} | {:.3e} |\n",
                values[0],
                values[k - 1]
            ));
        }
    } else if labels.len() > 1 {
        text.push_str("\n| frontier | lies below | at λ values |\n|---|---|---:|\n");
        let sums = |m: &Morph| -> Vec<f64> {
            m.frontier
                .points
                .iter()
                .zip(m.frontier.normalized())
                .map(|(p, (d_int, d_ext))| d_int + p.lambda * d_ext)
                .collect()
        };
        for (a, b) in order
            .iter()
            .flat_map(|&a| order.iter().map(move |&b| (a, b)))
        {
            if a == b {
                continue;
            }
            let (sa, sb) = (sums(&morphs[a]), sums(&morphs[b]));
            let below = sa.iter().zip(&sb).filter(|(x, y)| x < y).count();
            text.push_str(&format!(
                "| {} | {} | {below} of {} |\n",
                labels[a],
                labels[b],
                sa.len().min(sb.len())
            ));
        }
    }
    text
}

fn frontier_csv(labels: &[String], morphs: &[Morph]) -> String {
    let mut text = String::from(
        "pair,lambda,d_int,d_ext,non_dominated,start,outer_iterations,converged,scalar\n",
    );
    for (label, morph) in labels.iter().zip(morphs) {
        let kept = morph.frontier.non_dominated();
        for (p, (d_int, d_ext)) in morph
            .frontier
            .points
            .iter()
            .zip(morph.frontier.normalized())
        {
            text.push_str(&format!(
                "{label},{},{d_int:e},{d_ext:e},{},{},{},{},{:e}\n",
                p.lambda,
                kept.contains(&(d_int, d_ext)),
                p.start,
                p.outer_iterations,
                p.converged,
                morph.value
            ));
        }
    }
    text
}

fn write_morph_meshes(folder: &std::path::Path, morph: &Morph) -> Result<()> {
    std::fs::create_dir_all(folder)
        .with_context(|| format!("cannot create {}", folder.display()))?;
    let write = |name: String, points: &[[f64; 3]], triangles: &[[u32; 3]]| -> Result<()> {
        let path = folder.join(name);
        let mesh = mesh::Mesh::new(points.to_vec(), triangles.to_vec())
            .with_context(|| format!("{}", path.display()))?;
        mesh::write_mesh(&mesh, &path).with_context(|| format!("cannot write {}", path.display()))
    };
    write(
        "model.off".into(),
        &morph.model_points,
        &morph.model_triangles,
    )?;
    for (k, p) in morph.frontier.points.iter().enumerate() {
        write(format!("lambda-{k:02}.off"), &p.z, &morph.probe_triangles)?;
    }
    Ok(())
}
