//! `flops` (Tables 3.2, 3.3): per task size, `flops_NxN.csv` (a row per number of damped
//! values) and the plot of the gains; the report section and the terminal summary.

use super::tables::verdict;
use crate::chapter3::flops::{FlopsResult, FlopsRow, FlopsTable};
use crate::report::markdown_table;
use dexhand_report::{write_csv, LinePlot, ReportError, Series};
use std::path::Path;

/// The file stem of a table's files: `flops_NxN`.
pub(crate) fn flops_stem(t: &FlopsTable) -> String {
    format!("flops_{}x{}", t.size, t.size)
}

/// The CSV's columns, one row per `d`, each with how it reads a [`FlopsRow`].
#[allow(clippy::type_complexity)]
const COLUMNS: [(&str, fn(&FlopsRow) -> f64); 16] = [
    ("d", |r| r.d as f64),
    ("sdls_damped", |r| r.sdls_damped as f64),
    ("reduced_damped", |r| r.reduced_damped as f64),
    ("reduced_estimated", |r| r.reduced_estimated as f64),
    ("exact_estimated", |r| r.exact_estimated as f64),
    ("sdls_flops", |r| r.sdls_flops as f64),
    ("reduced_flops", |r| r.reduced_flops as f64),
    ("exact_flops", |r| r.exact_flops as f64),
    ("gain_percent", |r| r.gain_percent),
    ("exact_gain_percent", |r| r.exact_gain_percent),
    ("thesis_gain_percent", |r| {
        r.thesis_gain_percent.unwrap_or(f64::NAN)
    }),
    ("sdls_time_s", |r| r.times[0]),
    ("reduced_time_s", |r| r.times[1]),
    ("exact_time_s", |r| r.times[2]),
    ("reduced_step_difference_rad", |r| r.step_difference[0]),
    ("exact_step_difference_rad", |r| r.step_difference[1]),
];

/// The gain in time of the thesis's reduced method over SDLS, %.
fn time_gain_percent(r: &FlopsRow) -> f64 {
    100.0 * (r.times[0] - r.times[1]) / r.times[0]
}

/// Writes `flops_NxN.csv` (and its plot) per task size.
pub(super) fn write_files(dir: &Path, r: &FlopsResult, plots: bool) -> Result<(), ReportError> {
    for t in &r.tables {
        let stem = flops_stem(t);
        let names = COLUMNS.map(|(name, _)| name);
        let cols: Vec<Vec<f64>> = COLUMNS
            .iter()
            .map(|(_, read)| t.rows.iter().map(read).collect())
            .collect();
        write_csv(&dir.join(format!("{stem}.csv")), &names, &cols)?;
        if plots {
            gains_plot(t).write_png_svg(&dir.join(stem))?;
        }
    }
    Ok(())
}

/// The gains over SDLS against `d`: dexhand's flops and time, the thesis's printed values.
fn gains_plot(t: &FlopsTable) -> LinePlot {
    let d: Vec<f64> = t.rows.iter().map(|r| r.d as f64).collect();
    let th: Vec<(f64, f64)> = t
        .rows
        .iter()
        .filter_map(|r| r.thesis_gain_percent.map(|g| (r.d as f64, g)))
        .collect();
    LinePlot {
        title: t.label.clone(),
        x_label: "damped singular values d".into(),
        y_label: "gain over SDLS with full SVD (%)".into(),
        series: vec![
            Series::new(
                "dexhand flops (thesis Alg. 4)",
                d.clone(),
                t.rows.iter().map(|r| r.gain_percent).collect(),
            ),
            Series::new(
                "dexhand time (thesis Alg. 4)",
                d,
                t.rows.iter().map(time_gain_percent).collect(),
            ),
            Series::new(
                "thesis",
                th.iter().map(|p| p.0).collect(),
                th.iter().map(|p| p.1).collect(),
            )
            .dashed(),
        ],
    }
}

/// The report section: one table per task size and the thesis's claims on the gain.
pub(super) fn report_section(x: &FlopsResult) -> String {
    let mut r = String::from("## `flops` (Tables 3.2, 3.3)\n\nOne step of SDLS with a full SVD against the reduced method (thesis Alg. 4 and dexhand's exact variant) on a square extended system with d damped values (see `summary.json` for the construction). Times are medians of repeated calls (noisy).\n\n");
    for t in &x.tables {
        r.push_str(&table_section(t));
    }
    r
}

/// The column titles of a task size's Markdown table.
const TABLE_HEADER: [&str; 12] = [
    "d",
    "damped SDLS / Alg. 4",
    "estimated Alg. 4 / exact",
    "flops SDLS",
    "flops Alg. 4",
    "gain (%)",
    "thesis gain (%)",
    "flops exact",
    "time SDLS (us)",
    "time Alg. 4 (us)",
    "time gain (%)",
    "max step difference Alg. 4 / exact (rad)",
];

/// The cells of one `d` in the Markdown table, in [`TABLE_HEADER`] order.
fn table_cells(row: &FlopsRow) -> [String; 12] {
    [
        row.d.to_string(),
        format!("{} / {}", row.sdls_damped, row.reduced_damped),
        format!("{} / {}", row.reduced_estimated, row.exact_estimated),
        row.sdls_flops.to_string(),
        row.reduced_flops.to_string(),
        format!("{:.2}", row.gain_percent),
        row.thesis_gain_percent
            .map_or("-".into(), |g| format!("{g:.2}")),
        row.exact_flops.to_string(),
        format!("{:.2}", row.times[0] * 1e6),
        format!("{:.2}", row.times[1] * 1e6),
        format!("{:.1}", time_gain_percent(row)),
        format!(
            "{:.2e} / {:.2e}",
            row.step_difference[0], row.step_difference[1]
        ),
    ]
}

/// The sub-section of one task size: its table and claims.
fn table_section(t: &FlopsTable) -> String {
    let mut r = format!(
        "{} (k = {}). ![flops](flops/{}.png)\n\n",
        t.label,
        t.k,
        flops_stem(t)
    );
    r.push_str(&markdown_table(
        &TABLE_HEADER,
        t.rows.iter().map(table_cells),
    ));
    let g: Vec<f64> = t.rows.iter().map(|r| r.gain_percent).collect();
    let within = t
        .rows
        .iter()
        .filter(|r| {
            r.thesis_gain_percent
                .is_some_and(|th| (th - r.gain_percent).abs() <= 10.0)
        })
        .count();
    let printed = t
        .rows
        .iter()
        .filter(|r| r.thesis_gain_percent.is_some())
        .count();
    let equal = t
        .rows
        .iter()
        .filter(|r| r.step_difference[0] <= 1e-9)
        .count();
    r.push_str(&format!(
        "\n- Thesis: the gain \"decreases when this number increases\" (non-increasing in d): {}.\n",
        verdict(Some(g.windows(2).all(|w| w[1] <= w[0] + 1e-9)))
    ));
    r.push_str(&format!(
        "- The thesis's percentages are matched within 10 points for {within} of {printed} printed values: {}.\n",
        verdict(Some(within == printed))
    ));
    r.push_str(&format!(
        "- The thesis's reduced step equals SDLS's step (within 1e-9 rad) in {equal} of {} tasks; it stops at the first undamped value, while SDLS's clamped components are not always the smallest. The exact variant equals SDLS but costs more than the full SVD here (it iterates each estimate to convergence).\n",
        t.rows.len()
    ));
    r.push_str("- The requested d and the damped count reported by SDLS can differ by one where two singular values are close (the constructed margins are 3x and 0.3x of each gamma_i on the exact SVD).\n\n");
    r
}

/// The terminal summary: one line per `d` per task size.
pub(super) fn summary_text(r: &FlopsResult) -> String {
    let mut out = String::new();
    for t in &r.tables {
        out.push_str(&format!("  {}\n", t.label));
        for row in &t.rows {
            out.push_str(&format!(
                "    d={:<2} damped {}/{}  flops {} vs {}  gain {:>6.1} % (thesis {})  time {:.2e} vs {:.2e} s\n",
                row.d,
                row.sdls_damped,
                row.reduced_damped,
                row.sdls_flops,
                row.reduced_flops,
                row.gain_percent,
                row.thesis_gain_percent
                    .map_or("-".into(), |g| format!("{g:.2} %")),
                row.times[0],
                row.times[1]
            ));
        }
    }
    out
}
