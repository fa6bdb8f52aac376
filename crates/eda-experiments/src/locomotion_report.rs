//! The locomotion report: `table.md` (normalised score per dataset and method, mean ± std over
//! training seeds of each seed's mean over its episodes), `summary.csv` (one row per run and
//! method, with wall times) and, for an ablation, a figure of the scores over the swept field.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eda_envs::Recipe;
use serde::{Deserialize, Serialize};

use crate::artifact_cache::{read_json, write_atomic, write_json};
use crate::committed_records::{committed_path, CommittedRecord};
use crate::figures::{write_panels, Panel, Series};
use crate::locomotion_config::{CriticFreePick, LocomotionConfig, Method, Perturbation};
use crate::locomotion_runner::{LocomotionRecord, MethodResult};
use crate::results_store::{mean_std, mean_std_cell, swept_sort_key, value_sort_key};
use crate::sweep::{swept_label, value_text};
use crate::ExperimentError;

/// What `eda run` leaves in `out/locomotion.json` for `eda report`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LocomotionIndex {
    /// The experiment's name.
    pub name: String,
    /// The config file it came from.
    pub config_file: PathBuf,
    /// Where the report goes.
    pub results: PathBuf,
    /// The runs of the last `eda run`, in order.
    pub runs: Vec<String>,
    /// The swept field to draw, if any.
    pub ablation: Option<String>,
    /// The experiment's runs that have no record yet (left out by `--datasets`).
    #[serde(default)]
    pub missing: Vec<String>,
}

impl LocomotionIndex {
    /// The index file of an output folder.
    pub fn path(out: &Path) -> PathBuf {
        out.join("locomotion.json")
    }

    /// Stores the index in `out`.
    pub fn save(&self, out: &Path) -> Result<(), ExperimentError> {
        write_json(&Self::path(out), self)
    }

    /// Reads the index of `out`.
    pub fn load(out: &Path) -> Result<Self, ExperimentError> {
        read_json(&Self::path(out))
    }

    /// The records of the indexed runs: computed into `out`, or taken from the report's
    /// committed records.
    pub fn records(&self, out: &Path) -> Result<Vec<LocomotionRecord>, ExperimentError> {
        self.runs
            .iter()
            .map(|id| {
                let computed = out.join("runs").join(id).join("result.json");
                if computed.exists() {
                    read_json(&computed)
                } else {
                    read_json::<CommittedRecord>(&committed_path(&self.results, id)).map(|c| c.record)
                }
            })
            .collect()
    }
}

/// The swept values of a record other than `except`, as `k=v` words.
fn setting(record: &LocomotionRecord, except: Option<&str>) -> String {
    record
        .swept
        .iter()
        .filter(|(k, _)| Some(k.as_str()) != except)
        .map(|(k, v)| swept_label(k, v, &record.swept))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The table row of a record: its dataset and swept values.
fn row_name(record: &LocomotionRecord) -> String {
    format!("{} {}", record.config.dataset, setting(record, None)).trim().to_string()
}

/// Table rows keyed by (dataset, sort key of the swept values): the row's name and, per
/// method, one value per seed.
type Rows<T> = BTreeMap<(String, String), (String, BTreeMap<Method, Vec<T>>)>;

/// One value per seed for each (dataset and setting, method) where `value` gives one, with
/// each row's name; rows by dataset, then swept numbers by value as in the toy table (k = 2
/// before k = 16).
fn by_row<T>(records: &[LocomotionRecord], value: impl Fn(&MethodResult) -> Option<T>) -> Rows<T> {
    let mut rows = Rows::new();
    for record in records {
        let row = rows.entry((record.config.dataset.to_string(), swept_sort_key(&record.swept))).or_insert_with(|| (row_name(record), BTreeMap::new()));
        for result in &record.methods {
            if let Some(v) = value(result) {
                row.1.entry(result.method).or_default().push(v);
            }
        }
    }
    rows
}

/// The markdown table: the budget, the swept values, the scores (with an average row when
/// there are several rows), the parameter moves of a perturbation, and the wall times.
pub fn locomotion_table(title: &str, records: &[LocomotionRecord]) -> String {
    let methods: Vec<Method> = Method::ALL.into_iter().filter(|m| records.iter().any(|r| r.methods.iter().any(|x| x.method == *m))).collect();
    let mut out = format!("# {title}

");
    if let Some(c) = records.first().map(|r| &r.config) {
        out += &budget_line(c, records);
    }
    out += &swept_lines(records);
    out += &score_table(records, &methods);
    // A perturbation diagnostic shows how far each model was moved.
    if records.iter().any(|r| r.config.perturbation != Perturbation::None) {
        let rows: Vec<String> = parameter_moves(records).into_iter().map(|(row, moves)| format!("{row}: {}", moves.join(", "))).collect();
        out += &format!("\nParameter move from the behavior BDM, RMS (largest), mean over seeds: {}.\n", rows.join("; "));
    }
    out += &wall_time_line(records);
    out
}

/// The budget of the first run, and the seeds and episodes behind each cell.
fn budget_line(c: &LocomotionConfig, records: &[LocomotionRecord]) -> String {
    let seeds: std::collections::BTreeSet<u64> = records.iter().map(|r| r.config.seed).collect();
    let has_diffusion_ql = records.iter().any(|r| r.config.methods.contains(&Method::DiffusionQl));
    format!(
        "D4RL normalised score, mean ± std over training seeds {seeds:?} of each seed's mean over {} {}episodes. \
         Budget: {} generated transitions{}, behavior models {} steps x {}, IQL {} steps, AWR {} steps,{} \
         alignment {} steps x {} states, K = {}, alpha = {}, {} of the states labelled, best-of-{} by {} for best-of-n{} and EDA, \
         sampler order {} with {} steps clipped to the action box.\n\n",
        c.episodes,
        if c.validation_episodes { "validation " } else { "" },
        c.dataset_size,
        if records.iter().any(|r| r.config.dataset.recipe == Recipe::MediumReplay) { " (medium-replay: as many as SAC took to reach the medium snapshot)" } else { "" },
        c.pretrain.steps,
        c.pretrain.batch_size,
        c.critic.steps,
        c.awr.steps,
        if has_diffusion_ql { format!(" Diffusion-QL {} steps x {} (T = {}, eta = {}),", c.diffusion_ql.steps, c.diffusion_ql.batch_size, c.diffusion_ql.chain_steps, c.diffusion_ql.eta) } else { String::new() },
        c.align.steps,
        c.align.batch_states,
        c.k,
        c.align.alpha,
        c.alignment_fraction,
        c.best_of,
        match c.best_of_lean {
            Some(lean) => format!("the {} action coordinate {} (no critic)", if lean.sign > 0.0 { "largest" } else { "smallest" }, lean.dimension),
            None if c.best_of_without_critic == Some(CriticFreePick::Likelihood) => "the acting model's likeliest (no critic)".to_string(),
            None if c.best_of_without_critic == Some(CriticFreePick::Central) => "the candidate nearest their mean (no critic)".to_string(),
            None if c.remove_critic_lean => "Q minus its lean shared by every state".to_string(),
            None => "Q".to_string(),
        },
        if has_diffusion_ql { ", Diffusion-QL" } else { "" },
        c.sampler.order,
        c.sampler.steps,
    )
}

/// Each swept field's values, numbers by value.
fn swept_lines(records: &[LocomotionRecord]) -> String {
    let mut swept: BTreeMap<&str, BTreeMap<String, String>> = BTreeMap::new();
    for r in records {
        for (k, v) in &r.swept {
            swept.entry(k).or_default().insert(value_sort_key(v), value_text(v));
        }
    }
    swept.iter().map(|(k, values)| format!("Swept: {k} in {{{}}} (the budget line shows the first run's value).\n\n", values.values().cloned().collect::<Vec<_>>().join(", "))).collect()
}

/// One row per dataset (and swept setting), one column per method, and the average row.
fn score_table(records: &[LocomotionRecord], methods: &[Method]) -> String {
    let mut out = "| dataset | data |".to_string();
    for m in methods {
        out += &format!(" {m} |");
    }
    out += "\n|---|---:|";
    out += &"---:|".repeat(methods.len());
    out += "\n";
    let data_scores: BTreeMap<String, f64> = records.iter().map(|r| (row_name(r), r.dataset_score)).collect();
    let rows = by_row(records, |m| Some(m.mean_score()));
    let mut averages: BTreeMap<Method, Vec<f64>> = BTreeMap::new();
    for (row, by_method) in rows.values() {
        out += &format!("| {row} | {:.1} |", data_scores.get(row).copied().unwrap_or(f64::NAN));
        for m in methods {
            match by_method.get(m) {
                Some(scores) => {
                    averages.entry(*m).or_default().push(mean_std(scores).0);
                    out += &format!(" {} |", mean_std_cell(scores, 1));
                }
                None => out += " - |",
            }
        }
        out += "\n";
    }
    if rows.len() > 1 {
        out += "| **average** | |";
        for m in methods {
            let values = averages.get(m).cloned().unwrap_or_default();
            out += &if values.len() == rows.len() { format!(" **{:.1}** |", mean_std(&values).0) } else { " - |".to_string() };
        }
        out += "\n";
    }
    out
}

/// Wall times: the shared stages once per dataset and seed, then each method's own model. A
/// stage computed once and shared (or found in an older cache) records its time once.
fn wall_time_line(records: &[LocomotionRecord]) -> String {
    let mut seconds: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for r in records {
        for (stage, s) in &r.shared_seconds {
            seconds.entry(stage.clone()).or_default().push(*s);
        }
        for m in &r.methods {
            seconds.entry(format!("{} (train)", m.method)).or_default().push(m.train_seconds);
            seconds.entry(format!("{} (eval)", m.method)).or_default().push(m.eval_seconds);
        }
    }
    let computed = seconds
        .iter()
        .filter_map(|(k, v)| {
            let computed: Vec<f64> = v.iter().copied().filter(|s| *s > 0.0).collect();
            (!computed.is_empty()).then(|| format!("{k} {:.1}", mean_std(&computed).0))
        })
        .collect::<Vec<_>>()
        .join(", ");
    format!("\nWall time where a stage was computed, seconds (mean over the runs that computed it): {computed}\n")
}

/// Per table row, each moved method's mean parameter move over seeds as `method rms (max)`.
fn parameter_moves(records: &[LocomotionRecord]) -> Vec<(String, Vec<String>)> {
    by_row(records, |m| m.parameter_move.map(|d| (d.rms, d.max_abs)))
        .into_values()
        .filter(|(_, by_method)| !by_method.is_empty())
        .map(|(row, by_method)| {
            let cells = by_method
                .into_iter()
                .map(|(m, moves)| {
                    let mean = |f: fn(&(f64, f64)) -> f64| moves.iter().map(f).sum::<f64>() / moves.len() as f64;
                    format!("{m} {:.2e} ({:.2e})", mean(|d| d.0), mean(|d| d.1))
                })
                .collect();
            (row, cells)
        })
        .collect()
}

fn write_summary_csv(records: &[LocomotionRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut csv = String::from("run,dataset,seed,setting,method,score_mean,score_std,return_mean,episodes,train_seconds,eval_seconds,move_rms,move_max,outside_box\n");
    for r in records {
        for m in &r.methods {
            let (mean, std) = mean_std(&m.scores);
            let (ret, _) = mean_std(&m.returns);
            let (move_rms, move_max) = m.parameter_move.map(|d| (format!("{:.3e}", d.rms), format!("{:.3e}", d.max_abs))).unwrap_or_default();
            let outside_box = m.outside_box.map(|f| format!("{f:.4}")).unwrap_or_default();
            csv += &format!(
                "{},{},{},{},{},{mean:.3},{std:.3},{ret:.2},{},{:.1},{:.1},{move_rms},{move_max},{outside_box}\n",
                r.id,
                r.config.dataset,
                r.config.seed,
                setting(r, None),
                m.method,
                m.scores.len(),
                m.train_seconds,
                m.eval_seconds
            );
        }
    }
    write_atomic(path, csv.as_bytes())
}

/// `score_move.csv`: per run, EDA method and diffusion-time bin, the score field's move from
/// the behavior BDM, the tilt's own move and what is left (`eda_align::ScoreMoveBin`).
fn write_score_move_csv(records: &[LocomotionRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut csv = String::from("run,dataset,seed,setting,method,t_low,t_high,moved,target,error,cosine\n");
    for r in records {
        for m in &r.methods {
            for b in &m.score_move {
                csv += &format!(
                    "{},{},{},{},{},{:.3},{:.3},{:.4e},{:.4e},{:.4e},{:.3}\n",
                    r.id,
                    r.config.dataset,
                    r.config.seed,
                    setting(r, None),
                    m.method,
                    b.t_low,
                    b.t_high,
                    b.moved,
                    b.target,
                    b.error,
                    b.cosine
                );
            }
        }
    }
    write_atomic(path, csv.as_bytes())
}

/// Lines of the ablation figure: per dataset (a panel) and method, the score over `axis`.
fn ablation_panels(records: &[LocomotionRecord], axis: &str) -> Vec<Panel> {
    let mut panels: BTreeMap<String, BTreeMap<(Method, String), BTreeMap<String, (f64, Vec<f64>)>>> = BTreeMap::new();
    for r in records {
        let Some(x) = r.swept.get(axis).and_then(|v| v.as_f64()) else { continue };
        let others = setting(r, Some(axis));
        for m in &r.methods {
            let line = panels.entry(r.config.dataset.to_string()).or_default().entry((m.method, others.clone())).or_default();
            line.entry(format!("{x:020.10}")).or_insert_with(|| (x, Vec::new())).1.push(m.mean_score());
        }
    }
    panels
        .into_iter()
        .map(|(dataset, lines)| Panel {
            y_label: format!("{dataset}: normalised score"),
            lines: lines
                .into_iter()
                .map(|((method, others), by_x)| {
                    let series: Series = by_x
                        .into_values()
                        .map(|(x, v)| {
                            let (mean, std) = mean_std(&v);
                            (x, mean, std)
                        })
                        .collect();
                    (format!("{method} {others}").trim().to_string(), series)
                })
                .collect(),
            reference: None,
        })
        .collect()
}

/// The data-efficiency view of a data-fraction ablation (the paper's Fig. 5a): each line as a
/// share of its own mean score at the largest fraction, with the 95 % line. A line whose
/// full-data mean is not positive has no share and is left out.
fn relative_panels(panels: Vec<Panel>) -> Vec<Panel> {
    panels
        .into_iter()
        .map(|panel| Panel {
            y_label: panel.y_label.replace("normalised score", "share of the full-data score"),
            lines: panel
                .lines
                .into_iter()
                .filter_map(|(label, series)| {
                    let full = series.iter().max_by(|a, b| a.0.total_cmp(&b.0))?.1;
                    (full > 0.0).then(|| (label, series.iter().map(|&(x, mean, std)| (x, mean / full, std / full)).collect()))
                })
                .collect(),
            reference: Some((0.95, "95 % of full data".into())),
        })
        .collect()
}

/// `critic_ranking.csv`: per run and method with the ranking diagnostic (best-of-n and the EDA
/// methods), the critic's ranking of that method's candidates against simulator rollouts
/// (`eda_experiments::critic_ranking`).
fn write_critic_ranking_csv(records: &[LocomotionRecord], path: &Path) -> Result<(), ExperimentError> {
    let mut csv = String::from("run,dataset,seed,setting,method,states,horizon,mean_return,spearman,positive_share,top_q_gain,best_gain,tilt_gain,shift_t,shift,shift_dimension,shift_t_by_dimension\n");
    for r in records {
        for (method, ranking) in r.methods.iter().filter_map(|m| Some((m.method, m.critic_ranking.as_ref()?))) {
            csv += &format!(
                "{},{},{},{},{},{},{},{:.3},{:.4},{:.4},{:.3},{:.3},{:.3},{:.2},{:.3},{},{}\n",
                r.id,
                r.config.dataset,
                r.config.seed,
                setting(r, None),
                method,
                ranking.states,
                ranking.horizon,
                ranking.mean_return,
                ranking.spearman,
                ranking.positive_share,
                ranking.top_q_gain,
                ranking.best_gain,
                ranking.tilt_gain,
                ranking.shift_t,
                ranking.shift,
                ranking.shift_dimension,
                ranking.shift_t_by_dimension.iter().map(|t| format!("{t:.2}")).collect::<Vec<_>>().join(";")
            );
        }
    }
    write_atomic(path, csv.as_bytes())
}

/// Writes the report of `records` into `index.results`; returns the written paths.
pub fn write_locomotion_report(index: &LocomotionIndex, records: &[LocomotionRecord]) -> Result<Vec<PathBuf>, ExperimentError> {
    let folder = &index.results;
    std::fs::create_dir_all(folder).map_err(|e| ExperimentError::io(folder, e))?;
    let table = folder.join("table.md");
    let mut text = locomotion_table(&format!("{} (from {})", index.name, index.config_file.display()), records);
    if !index.missing.is_empty() {
        text += &format!("\nNot computed yet ({} of {} runs; `eda run {} --datasets ...` adds them): {}.\n", index.missing.len(), index.missing.len() + records.len(), index.config_file.display(), index.missing.join(", "));
    }
    write_atomic(&table, text.as_bytes())?;
    let summary = folder.join("summary.csv");
    write_summary_csv(records, &summary)?;
    let mut written = vec![table, summary];
    if records.iter().any(|r| r.methods.iter().any(|m| !m.score_move.is_empty())) {
        let score_moves = folder.join("score_move.csv");
        write_score_move_csv(records, &score_moves)?;
        written.push(score_moves);
    }
    if records.iter().any(|r| r.methods.iter().any(|m| m.critic_ranking.is_some())) {
        let rankings = folder.join("critic_ranking.csv");
        write_critic_ranking_csv(records, &rankings)?;
        written.push(rankings);
    }
    if let Some(axis) = &index.ablation {
        let stem = format!("ablation_{}", axis.replace('.', "_"));
        write_panels(folder, &stem, &format!("Normalised score over {axis} (mean ± std over seeds)"), axis, &ablation_panels(records, axis))?;
        written.push(folder.join(format!("{stem}.png")));
        if axis == "alignment_fraction" {
            let stem = format!("{stem}_relative");
            write_panels(folder, &stem, "Data efficiency: score as a share of each method's full-data score", axis, &relative_panels(ablation_panels(records, axis)))?;
            written.push(folder.join(format!("{stem}.png")));
        }
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(seed: u64, k: u64, score: f64) -> LocomotionRecord {
        let config = crate::locomotion_config::LocomotionConfig { seed, k: k as usize, ..Default::default() };
        let result = MethodResult { method: Method::EdaValue, scores: vec![score], returns: vec![0.0], train_seconds: 0.0, eval_seconds: 0.0, parameter_move: None, score_move: Vec::new(), outside_box: None, critic_ranking: None };
        let swept = BTreeMap::from([("k".to_string(), serde_yaml::Value::from(k))]);
        LocomotionRecord { id: format!("s{seed}-k{k}"), config, swept, dataset_rows: 1, dataset_score: 50.0, shared_seconds: BTreeMap::new(), methods: vec![result] }
    }

    /// Rows and the swept line order numbers by value (2, 4, 16) whatever order the runs come
    /// in, not by their strings ("16" < "2"), and each row's mean and std are over its seeds.
    #[test]
    fn rows_order_swept_numbers_by_value() {
        let records: Vec<_> = [0, 1].into_iter().flat_map(|seed| [16, 2, 4].map(|k| record(seed, k, k as f64 + seed as f64))).collect();
        let table = locomotion_table("t", &records);
        let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| hopper-medium")).collect();
        assert_eq!(rows.len(), 3, "{table}");
        for (row, k) in rows.iter().zip([2, 4, 16]) {
            assert!(row.starts_with(&format!("| hopper-medium k={k} | 50.0 | {:.1} ± 0.7 |", k as f64 + 0.5)), "{row}");
        }
        assert!(table.contains("Swept: k in {2, 4, 16}"), "{table}");
    }

    /// A row with one seed prints its score alone: no "± 0.0" that reads as a zero spread.
    #[test]
    fn a_single_seed_row_has_no_spread() {
        let records = vec![record(0, 2, 3.0), record(0, 4, 5.0), record(1, 4, 6.0)];
        let table = locomotion_table("t", &records);
        assert!(table.contains("| hopper-medium k=2 | 50.0 | 3.0 |"), "{table}");
        assert!(table.contains("| hopper-medium k=4 | 50.0 | 5.5 ± 0.7 |"), "{table}");
    }

    /// The data-efficiency view divides each line by its own value at the largest fraction
    /// (whatever order the points come in), scales the spread with it, and drops a line with
    /// no positive full-data score.
    #[test]
    fn relative_panels_divide_by_each_lines_full_data_score() {
        let lines = vec![("a".to_string(), vec![(1.0, 20.0, 2.0), (0.01, 19.0, 4.0), (0.1, 10.0, 1.0)]), ("b".to_string(), vec![(0.1, 3.0, 1.0), (1.0, -1.0, 1.0)])];
        let panels = relative_panels(vec![Panel { y_label: "d: normalised score".into(), lines, reference: None }]);
        assert_eq!(panels[0].y_label, "d: share of the full-data score");
        assert_eq!(panels[0].lines.len(), 1);
        assert_eq!(panels[0].lines[0].1, vec![(1.0, 1.0, 0.1), (0.01, 0.95, 0.2), (0.1, 0.5, 0.05)]);
        assert_eq!(panels[0].reference.as_ref().map(|r| r.0), Some(0.95));
    }
}
