//! End-to-end: figures rendered to PNG and SVG, tick labels read back from the SVG text.

use dexhand_report::{Figure, LinePlot, Series, Ticks};
use std::path::Path;

/// One `<text>` element of the SVG: its `text-anchor` and content.
struct Text {
    anchor: String,
    dy: String,
    content: String,
}

fn texts(svg: &str) -> Vec<Text> {
    let attr = |tag: &str, name: &str| {
        let key = format!("{name}=\"");
        tag.find(&key).map_or(String::new(), |i| {
            let rest = &tag[i + key.len()..];
            rest[..rest.find('"').unwrap()].to_string()
        })
    };
    svg.split("<text")
        .skip(1)
        .map(|t| {
            let open = &t[..t.find('>').unwrap()];
            let body = &t[t.find('>').unwrap() + 1..t.find("</text>").unwrap()];
            Text {
                anchor: attr(open, "text-anchor"),
                dy: attr(open, "dy"),
                content: body.trim().to_string(),
            }
        })
        .collect()
}

/// Y tick labels are right-aligned; x tick labels hang centred below the axis.
fn tick_labels(svg: &str, descriptions: &[&str]) -> (Vec<String>, Vec<String>) {
    let all = texts(svg);
    let y = all
        .iter()
        .filter(|t| t.anchor == "end")
        .map(|t| t.content.clone())
        .collect();
    let x = all
        .iter()
        .filter(|t| t.anchor == "middle" && t.dy == "0.76em")
        .filter(|t| !descriptions.contains(&t.content.as_str()))
        .map(|t| t.content.clone())
        .collect();
    (x, y)
}

fn render(fig: &Figure, dir: &Path, name: &str) -> String {
    let (png, svg) = fig.write_png_svg(&dir.join(name)).unwrap();
    let bytes = std::fs::read(png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    std::fs::read_to_string(svg).unwrap()
}

fn is_negative_zero(label: &str) -> bool {
    label.starts_with('-')
        && label[1..]
            .split('e')
            .next()
            .unwrap()
            .chars()
            .all(|c| c == '0' || c == '.')
}

#[test]
fn iteration_plot_has_integer_x_ticks_and_clean_y_ticks() {
    let dir = tempfile::tempdir().unwrap();
    let it: Vec<f64> = (0..=20).map(f64::from).collect();
    let err: Vec<f64> = it.iter().map(|k| 0.3 * (k * 0.4).cos()).collect();
    let plot = LinePlot {
        title: "tip error".into(),
        x_label: "iteration".into(),
        y_label: "error (mm)".into(),
        series: vec![Series::new("fftip", it.clone(), err)],
    };
    let svg = render(&plot.into(), dir.path(), "iterations");
    let (x, y) = tick_labels(&svg, &["tip error", "iteration"]);
    assert!(x.len() >= 3, "{x:?}");
    let xs: Vec<i64> = x
        .iter()
        .map(|l| l.parse().expect("integer x tick"))
        .collect();
    assert_eq!(xs[0], 0);
    assert_eq!(*xs.last().unwrap(), 20);
    assert!(xs.windows(2).all(|w| w[1] - w[0] == xs[1] - xs[0]));
    // y in [-0.3, 0.3] padded: one decimal, a plain 0.0 and no -0.0
    assert!(y.contains(&"0.0".to_string()), "{y:?}");
    assert!(
        y.contains(&"-0.2".to_string()) && y.contains(&"0.2".to_string()),
        "{y:?}"
    );
    assert!(
        y.iter().all(|l| l.len() <= 4 && !is_negative_zero(l)),
        "{y:?}"
    );
    assert!(texts(&svg).iter().all(|t| !is_negative_zero(&t.content)));
}

#[test]
fn latencies_are_shown_in_microseconds_and_tiny_ranges_with_an_exponent() {
    let dir = tempfile::tempdir().unwrap();
    let t: Vec<f64> = (0..500).map(|k| k as f64 * 1e-3).collect();
    let latency: Vec<f64> = t.iter().map(|s| 2e-5 + 1e-5 * (40.0 * s).sin()).collect();
    let tiny: Vec<f64> = t.iter().map(|s| 1e-6 * s / 0.5).collect();
    let fig = Figure::new(
        "closed loop",
        vec![
            LinePlot {
                title: "tick latency".into(),
                x_label: "t (s)".into(),
                y_label: "latency (s)".into(),
                series: vec![Series::new("latency", t.clone(), latency)],
            }
            .y_unit_seconds(),
            LinePlot {
                title: "drift".into(),
                x_label: "t (s)".into(),
                y_label: "drift (m)".into(),
                series: vec![Series::new("drift", t, tiny)],
            },
        ],
    )
    .with_y_ticks(1, Ticks::Real);
    let svg = render(&fig, dir.path(), "latency");
    assert!(svg.contains("latency (us)"));
    let (x, y) = tick_labels(&svg, &["tick latency", "drift", "t (s)"]);
    // latency 10..30 us: integers in us; drift 0..1e-6 m: a shared e-6 exponent
    assert!(
        y.iter().any(|l| l == "10") && y.iter().any(|l| l == "30"),
        "{y:?}"
    );
    let drift = &y[y.iter().position(|l| l == "0").unwrap()..];
    assert!(
        drift.len() >= 3 && drift.last().unwrap() == "1.0e-6",
        "{y:?}"
    );
    // one decimal on every tick but 0
    let one_decimal = |l: &String| l.split('.').nth(1) == Some(&l[l.len() - 4..]);
    assert!(
        drift[1..]
            .iter()
            .all(|l| l.ends_with("e-6") && one_decimal(l)),
        "{y:?}"
    );
    assert!(x.iter().all(|l| l.parse::<f64>().is_ok()), "{x:?}");
    assert!(y
        .iter()
        .chain(&x)
        .all(|l| !is_negative_zero(l) && !l.contains("0000000")));
}

#[test]
fn bad_values_leave_gaps_and_notes_and_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let x: Vec<f64> = (0..7).map(f64::from).collect();
    let gap = vec![0.0, 1.0, 2.0, f64::NAN, 4.0, 5.0, 6.0];
    let fig = Figure::new(
        "bad input",
        vec![
            LinePlot {
                title: "gap".into(),
                x_label: "k".into(),
                y_label: "y".into(),
                series: vec![
                    Series::new("gap", x.clone(), gap),
                    Series::new("nothing", x.clone(), vec![f64::NAN; 7]),
                    Series::new("short", x.clone(), vec![f64::INFINITY, 3.0, 1e308]),
                ],
            },
            LinePlot {
                title: "constant".into(),
                series: vec![Series::new("c", x.clone(), vec![2.0; 7])],
                ..Default::default()
            },
            LinePlot::default(),
            LinePlot {
                series: vec![
                    Series::new("", vec![], vec![]),
                    Series::new("one", vec![1.5], vec![-3.0]),
                ],
                ..Default::default()
            },
        ],
    );
    let svg = render(&fig, dir.path(), "bad");
    assert!(svg.contains("gap (1 NaN/inf point not drawn)"));
    assert!(svg.contains("nothing (no data)"));
    assert!(svg.contains("short (2 NaN/inf points not drawn, 4 points without x or y not drawn)"));
    assert!(texts(&svg).iter().any(|t| t.content == "no data"));
    // the gap series is drawn as two 3-point polylines in its colour
    let runs = svg
        .split("<polyline")
        .filter(|p| p.contains("stroke=\"#1F77B4\""))
        .filter(|p| {
            let pts = p.split("points=\"").nth(1).unwrap();
            pts[..pts.find('"').unwrap()].split_whitespace().count() == 3
        })
        .count();
    assert_eq!(runs, 2);
    // a constant (integer) panel gets the range [1, 3] around its value, a lone point too
    let (_, y) = tick_labels(&svg, &[]);
    assert!(y.windows(3).any(|w| w == ["1", "2", "3"]), "{y:?}");
    assert!(y.windows(3).any(|w| w == ["-4", "-3", "-2"]), "{y:?}");
    assert!(y.iter().all(|l| !is_negative_zero(l)), "{y:?}");
    // no panels, absurd sizes
    let mut empty = Figure::new("", vec![]);
    empty.width = 0;
    empty.panel_height = u32::MAX;
    render(&empty, dir.path(), "empty");
}
