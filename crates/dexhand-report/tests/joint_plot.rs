//! The joint-trajectory figure: both files written, the PNG decodes to the figure's size, and
//! the SVG holds one long line per joint, its limits dashed, and a legend entry per joint.

use dexhand_report::{groups_by_name, joint_trajectories_plot};

/// The Shadow Hand's 24 joint names.
fn shadow_names() -> Vec<String> {
    let mut n = vec!["WRJ2".to_string(), "WRJ1".to_string()];
    for f in ["FF", "MF", "RF"] {
        n.extend((1..=4).rev().map(|k| format!("{f}J{k}")));
    }
    n.extend((1..=5).rev().map(|k| format!("LFJ{k}")));
    n.extend((1..=5).rev().map(|k| format!("THJ{k}")));
    n
}

/// `points="..."` of every `<polyline>` of the SVG, as point counts with their stroke.
fn polylines(svg: &str) -> Vec<(usize, String)> {
    svg.split("<polyline")
        .skip(1)
        .map(|p| {
            let tag = &p[..p.find("/>").unwrap()];
            let attr = |name: &str| {
                let key = format!("{name}=\"");
                tag.find(&key).map_or(String::new(), |i| {
                    let rest = &tag[i + key.len()..];
                    rest[..rest.find('"').unwrap()].to_string()
                })
            };
            let points = attr("points").split_whitespace().count();
            (points, attr("stroke"))
        })
        .collect()
}

#[test]
fn one_line_per_joint_with_dashed_limits_in_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let names = shadow_names();
    assert_eq!(names.len(), 24);
    let frames = 300;
    let times: Vec<f64> = (0..frames).map(|i| i as f64 / 30.0).collect();
    let lower: Vec<f64> = (0..24).map(|j| -0.2 - 0.01 * j as f64).collect();
    let upper: Vec<f64> = (0..24).map(|j| 1.0 + 0.02 * j as f64).collect();
    let q: Vec<Vec<f64>> = times
        .iter()
        .map(|t| {
            (0..24)
                .map(|j| 0.4 + 0.5 * (t * (1.0 + 0.1 * j as f64)).sin())
                .collect()
        })
        .collect();
    let (png, svg) = joint_trajectories_plot(
        &dir.path().join("joints"),
        &times,
        &names,
        &q,
        &lower,
        &upper,
    )
    .unwrap();
    assert_eq!(png, dir.path().join("joints.png"));
    // the PNG decodes to the figure's size: 900 wide, a 40 px title and 230 px per finger
    let groups = groups_by_name(&names);
    assert_eq!(groups.len(), 6, "WR, FF, MF, RF, LF, TH");
    let decoder = png::Decoder::new(std::fs::File::open(&png).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (900, 40 + 6 * 230));
    // some pixels are not white: something is drawn
    assert!(buf.iter().any(|&b| b < 200));
    // the SVG: one polyline per joint with a point per frame, in a colour of its own within
    // its panel
    let text = std::fs::read_to_string(&svg).unwrap();
    let lines = polylines(&text);
    let long: Vec<&(usize, String)> = lines.iter().filter(|(n, _)| *n >= frames).collect();
    assert_eq!(long.len(), 24, "{:?}", lines.len());
    // every joint is named once in the legends, every finger panel has its title
    for n in &names {
        let label = format!(">{n}<");
        let count = text.matches(&label).count() + text.matches(&format!(">\n{n}\n<")).count();
        assert!(count >= 1, "{n} in a legend");
    }
    assert!(text.contains("TH (thumb)") && text.contains("WR (wrist)"));
    // limits: dashed, drawn as many short pieces of two points in the joints' colours
    let colours_of_long: std::collections::HashSet<&String> = long.iter().map(|l| &l.1).collect();
    let dashes = lines
        .iter()
        .filter(|(n, s)| *n == 2 && colours_of_long.contains(s))
        .count();
    assert!(dashes > 48 * 10, "{dashes} dash pieces for 48 limits");
    // the directory holds the two files only (atomic writes leave no temporary)
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}
