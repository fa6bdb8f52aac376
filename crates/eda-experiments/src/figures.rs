//! The report's figures (plotters, PNG and SVG): the toy grid (rows: tasks; columns: data,
//! behavior model, then each tilt's target followed by the aligned policies of every setting
//! with that tilt, like the paper's 2D figure; titles wider than a panel wrap),
//! ablation curves over a swept field with mean ± std over seeds, and training curves.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

use eda_data::{Reweighting, ToyTask};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::results_store::{group_by_setting, mean_std, summary_values};
use crate::sweep::swept_label;
use crate::toy_image::{pixel, SampleImage, PIXELS, VIEW};
use crate::toy_runner::RunRecord;
use crate::ExperimentError;

/// Where `scripts/setup.sh` makes sure a font is (Debian's fonts-dejavu-core).
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

fn ensure_font() -> Result<(), ExperimentError> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let bytes = std::fs::read(FONT_PATH).map_err(|e| format!("{e} (run scripts/setup.sh, which installs fonts-dejavu-core)"))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).map_err(|_| "not a usable font".to_string())
    })
    .clone()
    .map_err(|why| ExperimentError::Io { path: FONT_PATH.into(), why })
}

/// A density image on `[-VIEW, VIEW]^2`, scaled to its maximum.
struct Density {
    cells: Vec<f64>,
}

impl Density {
    /// The image of `points`, each weighted by `weights` (1 when None).
    fn new(points: &[f32], weights: Option<&[f64]>) -> Self {
        let mut cells = vec![0.0; PIXELS * PIXELS];
        for (i, p) in points.chunks_exact(2).enumerate() {
            if let Some(cell) = pixel(p[0], p[1]) {
                cells[cell] += weights.map_or(1.0, |w| w[i]);
            }
        }
        Self::scaled(cells)
    }

    /// The image of a run's samples as its record keeps them.
    fn of_image(image: &SampleImage) -> Self {
        Self::scaled(image.counts.iter().map(|&c| c as f64).collect())
    }

    fn scaled(cells: Vec<f64>) -> Self {
        let max = cells.iter().cloned().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        Self { cells: cells.into_iter().map(|c| c / max).collect() }
    }
}

/// Font size of a toy panel's title, and the height of one of its lines in pixels.
const PANEL_FONT: u32 = 15;
const PANEL_LINE: u32 = 17;

/// `title` broken at spaces into lines for which `fits` holds, greedily. A single word that does
/// not fit gets a line of its own rather than being cut.
fn wrap_title(title: &str, fits: impl Fn(&str) -> bool) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in title.split_whitespace() {
        match lines.last_mut() {
            Some(line) if fits(&format!("{line} {word}")) => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// One toy panel: its title's lines centred in a header of `header_lines` lines, so every panel
/// of the grid keeps the same square plot, and the density below.
fn draw_density<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &[String], header_lines: usize, density: &Density) -> Result<(), String> {
    let (header, body) = area.split_vertically(PANEL_LINE * header_lines as u32 + 3);
    let width = header.dim_in_pixel().0 as i32;
    let style = TextStyle::from(("sans-serif", PANEL_FONT).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, line) in title.iter().enumerate() {
        header.draw(&Text::new(line.as_str(), (width / 2, 2 + (PANEL_LINE as usize * i) as i32), style.clone())).map_err(|e| e.to_string())?;
    }
    let mut chart = ChartBuilder::on(&body).margin(3).build_cartesian_2d(-VIEW..VIEW, -VIEW..VIEW).map_err(|e| e.to_string())?;
    chart.plotting_area().fill(&RGBColor(250, 250, 250)).map_err(|e| e.to_string())?;
    let size = 2.0 * VIEW / PIXELS as f64;
    let cells = density.cells.iter().enumerate().filter(|(_, v)| **v > 0.0).map(|(i, v)| {
        let (x, y) = ((i % PIXELS) as f64 * size - VIEW, (i / PIXELS) as f64 * size - VIEW);
        // Square-root intensity so that thin tails stay visible; white to deep blue.
        let s = v.sqrt();
        let color = RGBColor((250.0 - 222.0 * s) as u8, (250.0 - 180.0 * s) as u8, (250.0 - 100.0 * s) as u8);
        Rectangle::new([(x, y), (x + size, y + size)], color.filled())
    });
    chart.draw_series(cells).map_err(|e| e.to_string())?;
    Ok(())
}

/// A toy column's tilt `mu exp(alpha e / beta)` in a title: `β=0.3` at alpha 1, else both, to
/// three decimals.
fn tilt_label(alpha: f64, beta: f64) -> String {
    let short = |x: f64| format!("{}", (x * 1000.0).round() / 1000.0);
    if alpha == 1.0 { format!("β={}", short(beta)) } else { format!("α={} β={}", short(alpha), short(beta)) }
}

/// Panels of the toy grid: per task (row), the column titles and their densities.
fn toy_grid_panels(records: &[RunRecord]) -> Vec<(ToyTask, Vec<(String, Density)>)> {
    let mut rows: BTreeMap<usize, (ToyTask, Vec<(String, Density)>)> = BTreeMap::new();
    for ((order, _), group) in group_by_setting(records) {
        let record = group[0];
        let c = &record.config;
        let entry = rows.entry(order).or_insert_with(|| (c.task, Vec::new()));
        if entry.1.is_empty() {
            let data = c.task.sample(c.eval_samples, &mut ChaCha8Rng::seed_from_u64(c.seed));
            entry.1.push(("data".into(), Density::new(&data.points, None)));
            entry.1.push(("behavior model".into(), Density::of_image(&record.behavior_image)));
        }
        let tilt = tilt_label(c.align.alpha, c.align.beta);
        // Columns that share a tilt share its target: draw it once, before the first of them.
        let target = format!("target {tilt}");
        if !entry.1.iter().any(|(name, _)| *name == target) {
            let reference = c.task.sample(c.reference_size, &mut ChaCha8Rng::seed_from_u64(c.seed + 1));
            let weights = Reweighting { alpha: c.align.alpha, beta: c.align.beta }.weights(&reference.energies);
            entry.1.push((target, Density::new(&reference.points, Some(&weights))));
        }
        // Columns that share a tilt differ in the other swept fields: name them.
        let others: String = record.swept.iter().filter(|(k, _)| !matches!(k.as_str(), "align.beta" | "align.alpha")).map(|(k, v)| format!(" {}", swept_label(k, v, &record.swept))).collect();
        entry.1.push((format!("aligned {tilt}{others}"), Density::of_image(&record.aligned_image)));
    }
    rows.into_values().collect()
}

/// Width of a toy panel in pixels; its plot is square.
const PANEL_WIDTH: u32 = 190;
/// The widest title line a panel holds: its width less the plot's margins.
const TITLE_ROOM: u32 = PANEL_WIDTH - 6;

/// Each panel's title as lines that fit the panel, so that titles wider than a panel wrap rather
/// than run into their neighbours'.
fn panel_titles(panels: &[(ToyTask, Vec<(String, Density)>)]) -> Vec<Vec<Vec<String>>> {
    let font = ("sans-serif", PANEL_FONT).into_font();
    let fits = |text: &str| font.box_size(text).map_or(true, |(w, _)| w <= TITLE_ROOM);
    panels.iter().map(|(_, p)| p.iter().map(|(name, _)| wrap_title(name, fits)).collect()).collect()
}

fn draw_toy_grid<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, panels: &[(ToyTask, Vec<(String, Density)>)], titles: &[Vec<Vec<String>>], header_lines: usize) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let columns = panels.iter().map(|(_, p)| p.len()).max().unwrap_or(1);
    let (labels, body) = root.split_horizontally(110);
    let label_cells = labels.split_evenly((panels.len(), 1));
    let cells = body.split_evenly((panels.len(), columns));
    for (row, (task, row_panels)) in panels.iter().enumerate() {
        label_cells[row]
            .draw(&Text::new(task.name(), (8, label_cells[row].dim_in_pixel().1 as i32 / 2), ("sans-serif", 17)))
            .map_err(|e| e.to_string())?;
        for (column, (_, density)) in row_panels.iter().enumerate() {
            draw_density(&cells[row * columns + column], &titles[row][column], header_lines, density)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `toy_grid.png` and `toy_grid.svg` into `folder`.
pub fn write_toy_grid(records: &[RunRecord], title: &str, folder: &Path) -> Result<(), ExperimentError> {
    ensure_font()?;
    let panels = toy_grid_panels(records);
    let titles = panel_titles(&panels);
    let header_lines = titles.iter().flatten().map(Vec::len).max().unwrap_or(1);
    let columns = panels.iter().map(|(_, p)| p.len()).max().unwrap_or(1) as u32;
    let size = (110 + PANEL_WIDTH * columns, 40 + (200 + PANEL_LINE * (header_lines as u32 - 1)) * panels.len() as u32);
    let png = Staged::new(folder.join("toy_grid.png"));
    png.done(draw_toy_grid(BitMapBackend::new(&png.temporary, size).into_drawing_area(), title, &panels, &titles, header_lines))?;
    let svg = Staged::new(folder.join("toy_grid.svg"));
    svg.done(draw_toy_grid(SVGBackend::new(&svg.temporary, size).into_drawing_area(), title, &panels, &titles, header_lines))
}

/// A figure drawn to a temporary file in the same folder and renamed into place, so a figure
/// on disk is always a whole one. The temporary name keeps the extension plotters dispatches on.
struct Staged {
    path: std::path::PathBuf,
    temporary: std::path::PathBuf,
}

impl Staged {
    fn new(path: std::path::PathBuf) -> Self {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("figure");
        let temporary = path.with_file_name(format!(".tmp-{}-{name}", std::process::id()));
        Self { path, temporary }
    }

    fn done(&self, drawn: Result<(), String>) -> Result<(), ExperimentError> {
        let fail = |why: String| {
            let _ = std::fs::remove_file(&self.temporary);
            ExperimentError::Io { path: self.path.clone(), why }
        };
        drawn.map_err(fail)?;
        std::fs::rename(&self.temporary, &self.path).map_err(|e| fail(e.to_string()))
    }
}

/// The finite minimum and maximum of `values`, `(0, 1)` when there are none (a chart's range
/// must be finite and non-empty; plotters does not return on an infinite one).
fn finite_range(values: &[f64]) -> (f64, f64) {
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo.is_finite() && hi.is_finite() { (lo, if hi > lo { hi } else { lo + 1.0 }) } else { (0.0, 1.0) }
}

/// One line of an ablation chart: (x, mean, std) per swept value.
pub(crate) type Series = Vec<(f64, f64, f64)>;

/// Lines keyed by task and every other swept field, points over `axis`.
fn ablation_series(records: &[RunRecord], axis: &str, metric: &str) -> BTreeMap<(usize, String), (String, Series)> {
    let mut points: BTreeMap<(usize, String), (String, BTreeMap<String, (f64, Vec<f64>)>)> = BTreeMap::new();
    for record in records {
        let Some(x) = record.swept.get(axis).and_then(|v| v.as_f64()) else { continue };
        let value = summary_values(record).into_iter().find(|(n, _)| *n == metric).map(|(_, v)| v).unwrap_or(f64::NAN);
        let order = ToyTask::ALL.iter().position(|t| *t == record.config.task).unwrap_or(usize::MAX);
        let others: Vec<String> = record
            .swept
            .iter()
            .filter(|(k, _)| k.as_str() != axis)
            .map(|(k, v)| swept_label(k, v, &record.swept))
            .collect();
        let label = std::iter::once(record.config.task.name().to_string()).chain(others.iter().cloned()).collect::<Vec<_>>().join(" ");
        let entry = points.entry((order, others.join(","))).or_insert_with(|| (label, BTreeMap::new()));
        entry.1.entry(format!("{x:020.10}")).or_insert_with(|| (x, Vec::new())).1.push(value);
    }
    points
        .into_iter()
        .map(|(key, (label, by_x))| {
            let series = by_x
                .into_values()
                .map(|(x, values)| {
                    let (mean, std) = mean_std(&values);
                    (x, mean, std)
                })
                .collect();
            (key, (label, series))
        })
        .collect()
}

/// One panel of a line chart: labelled lines with error bars over a swept value.
pub(crate) struct Panel {
    /// The y axis' label.
    pub y_label: String,
    /// (label, points) per line.
    pub lines: Vec<(String, Series)>,
    /// A dashed horizontal line at this y, with its legend label (the 95 % line of a
    /// data-efficiency figure).
    pub reference: Option<(f64, String)>,
}

/// Panels side by side, x on a log scale (the swept values are K, beta or a data fraction).
fn draw_panels<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, title: &str, axis: &str, panels: &[Panel]) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (area, panel) in areas.iter().zip(panels) {
        let xs: Vec<f64> = panel.lines.iter().flat_map(|(_, s)| s.iter().map(|p| p.0)).collect();
        let (lo, hi) = finite_range(&xs);
        let (lo, hi) = if lo > 0.0 { (lo, hi) } else { (1e-3, 1.0) };
        // Ticks at the swept values themselves: a log axis' own (10, 20, ...) name none of them.
        let mut ticks: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite() && *x > 0.0).collect();
        ticks.sort_by(f64::total_cmp);
        ticks.dedup();
        let ys: Vec<f64> = panel.lines.iter().flat_map(|(_, s)| s.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2])).chain(panel.reference.iter().map(|r| r.0)).collect();
        let (ylo, yhi) = finite_range(&ys);
        let (ylo, yhi) = (ylo.min(0.0), yhi.max(0.1) * 1.1);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d((lo * 0.8..hi * 1.25).log_scale().with_key_points(ticks), ylo..yhi)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_label_formatter(&|x| format!("{x}")).x_desc(axis).y_desc(&panel.y_label).label_style(("sans-serif", 14)).draw().map_err(|e| e.to_string())?;
        for (i, (name, points)) in panel.lines.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
            chart
                .draw_series(points.iter().map(|p| ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, color.filled(), 6)))
                .map_err(|e| e.to_string())?;
        }
        if let Some((y, label)) = &panel.reference {
            let dashes = DashedLineSeries::new([(lo * 0.8, *y), (hi * 1.25, *y)], 8, 6, BLACK.stroke_width(1));
            chart.draw_series(dashes).map_err(|e| e.to_string())?.label(label.clone()).legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK.stroke_width(1)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 13)).draw().map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `<stem>.png` and `<stem>.svg` (600 pixels wide per panel) into `folder`.
pub(crate) fn write_panels(folder: &Path, stem: &str, title: &str, axis: &str, panels: &[Panel]) -> Result<(), ExperimentError> {
    ensure_font()?;
    let size = ((600 * panels.len().max(1) as u32).max(900), 500);
    let png = Staged::new(folder.join(format!("{stem}.png")));
    png.done(draw_panels(BitMapBackend::new(&png.temporary, size).into_drawing_area(), title, axis, panels))?;
    let svg = Staged::new(folder.join(format!("{stem}.svg")));
    svg.done(draw_panels(SVGBackend::new(&svg.temporary, size).into_drawing_area(), title, axis, panels))
}

/// Writes `ablation_<axis>.png` and `.svg` into `folder`.
pub fn write_ablation(records: &[RunRecord], axis: &str, folder: &Path) -> Result<(), ExperimentError> {
    let panels: Vec<Panel> = [("aligned_tv_target", "aligned TV to target"), ("gap_closed", "mean-energy gap closed")]
        .into_iter()
        .map(|(metric, label)| Panel { y_label: label.into(), lines: ablation_series(records, axis, metric).into_values().collect(), reference: None })
        .collect();
    let stem = format!("ablation_{}", axis.replace('.', "_"));
    write_panels(folder, &stem, &format!("Ablation over {axis} (mean ± std over seeds)"), axis, &panels)
}

fn draw_curves<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, records: &[RunRecord]) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled("Training curves (first seed and setting per task)", ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let halves = root.split_evenly((1, 2));
    let mut firsts: BTreeMap<usize, &RunRecord> = BTreeMap::new();
    for ((order, _), group) in group_by_setting(records) {
        firsts.entry(order).or_insert(group[0]);
    }
    for (area, (label, pick)) in halves.iter().zip([
        ("behavior denoising loss (M4)", (|r: &RunRecord| &r.pretrain_curve) as fn(&RunRecord) -> &crate::training_stage::Curve),
        ("alignment loss", |r: &RunRecord| &r.align_curve),
    ]) {
        let curves: Vec<(ToyTask, &crate::training_stage::Curve)> = firsts.values().map(|r| (r.config.task, pick(r))).collect();
        let max_step = curves.iter().flat_map(|(_, c)| c.steps.last().copied()).max().unwrap_or(1) as f64;
        let values: Vec<f64> = curves.iter().flat_map(|(_, c)| c.values.iter().copied()).collect();
        let (lo, hi) = finite_range(&values);
        let pad = ((hi - lo) * 0.05).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..max_step, (lo - pad)..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("step").y_desc(label).label_style(("sans-serif", 14)).draw().map_err(|e| e.to_string())?;
        for (i, (task, curve)) in curves.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(curve.steps.iter().zip(&curve.values).map(|(s, v)| (*s as f64, *v)), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(task.name())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 13)).draw().map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `training_curves.png` and `.svg` into `folder`.
pub fn write_training_curves(records: &[RunRecord], folder: &Path) -> Result<(), ExperimentError> {
    ensure_font()?;
    let png = Staged::new(folder.join("training_curves.png"));
    png.done(draw_curves(BitMapBackend::new(&png.temporary, (1200, 450)).into_drawing_area(), records))?;
    let svg = Staged::new(folder.join("training_curves.svg"));
    svg.done(draw_curves(SVGBackend::new(&svg.temporary, (1200, 450)).into_drawing_area(), records))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_titles_fit_and_keep_every_word_in_order() {
        let title = "aligned α=3.333 β=1 anchor=0.001 steps=4000 a-very-long-single-word x";
        for room in [1, 8, 12, 20, 40, 200] {
            let fits = |line: &str| line.chars().count() <= room;
            let lines = wrap_title(title, fits);
            assert_eq!(lines.join(" "), title, "room {room}");
            for line in &lines {
                assert!(fits(line) || !line.contains(' '), "room {room}: {line:?} is too wide");
            }
            // Greedy: no line could have taken the next line's first word.
            for pair in lines.windows(2) {
                let first = pair[1].split(' ').next().unwrap();
                assert!(!fits(&format!("{} {first}", pair[0])), "room {room}: {pair:?}");
            }
        }
        assert_eq!(wrap_title(title, |_| true), vec![title.to_string()]);
    }

    #[test]
    fn the_reference_panel_titles_fit_their_panel() {
        ensure_font().unwrap();
        let font = ("sans-serif", PANEL_FONT).into_font();
        let wide = "aligned α=3.333 β=1 anchor=0.001 steps=4000";
        assert!(font.box_size(wide).unwrap().0 > PANEL_WIDTH, "the test needs a title wider than a panel");
        let density = Density { cells: Vec::new() };
        let titles = panel_titles(&[(ToyTask::Moons, vec![(wide.to_string(), density)])]);
        assert!(titles[0][0].len() > 1);
        for line in &titles[0][0] {
            assert!(font.box_size(line).unwrap().0 <= TITLE_ROOM, "{line:?}");
        }
    }
}
