//! `dexhand ik`: solve one problem, or a JSONL batch streamed through the cores.

use super::fk::limit_warnings;
use super::problems::JsonLines;
use super::ModelArg;
use anyhow::{bail, Context};
use dexhand::ik::{
    DampingRule, IkMethod, IkReport, IkSettings, IkSolve, IkStatus, OrientationTarget, StepControl,
    Targets,
};
use dexhand::kinematics::parse_configuration;
use dexhand::linalg::SvdEstimateSettings;
use dexhand::HandModel;
use rayon::prelude::*;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::io::{BufRead, IsTerminal};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The largest `--max-iter`: the solves stop at a stall long before, so the cap only bounds
/// the work of a mistyped count.
const MAX_ITERATION_CAP: u64 = 100_000;

/// Batch lines solved together: enough to keep every core busy, few enough that the memory of
/// a batch stays constant in its length (a few MB of lines and results).
const BATCH_CHUNK: usize = 4096;

/// The longest batch line accepted (bytes): a problem with every tip's pose is under 1 kB.
const MAX_LINE_BYTES: usize = 1 << 20;

/// Method selection shared by `ik` and `bench ik`.
#[derive(clap::Args, Debug, Clone)]
pub struct MethodArgs {
    /// IK method: transpose, pinv, dls, dls-values, sdls, reduced-sdls, reduced-sdls-exact,
    /// esdls, esdls-estimate, reduced-esdls.
    #[arg(long, default_value = "sdls")]
    pub method: String,
    /// DLS damping rule: fixed:LAMBDA, condition:KAPPA_MAX (Eq. 3.39), joint-change:DTHETA
    /// (3.40), smallest:DTHETA (3.42), relative-error:DR (3.45), nakamura:EPS,LAMBDA_MAX (3.46).
    #[arg(long)]
    pub damping: Option<String>,
    /// Inverse iterations k of the estimating methods (reduced-*, esdls-estimate, dls),
    /// 1..=1000.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=SvdEstimateSettings::MAX_ITERATIONS as u64))]
    pub k: Option<u64>,
}

impl MethodArgs {
    /// The method descriptor, validated.
    pub fn method(&self) -> anyhow::Result<IkMethod> {
        let mut m = IkMethod::from_name(&self.method).with_context(|| {
            format!(
                "unknown method '{}' (methods: {})",
                self.method,
                IkMethod::NAMES.join(", ")
            )
        })?;
        if let Some(text) = &self.damping {
            let rule = DampingRule::parse(text).with_context(|| format!("--damping {text}"))?;
            m.set_damping(rule)
                .with_context(|| format!("--damping with method {}", self.method))?;
        }
        if let Some(k) = self.k {
            let k = usize::try_from(k).context("--k")?;
            m.set_iterations(k)
                .with_context(|| format!("--k with method {}", self.method))?;
        }
        m.validate().context("method parameters")?;
        Ok(m)
    }
}

/// Arguments of `dexhand ik`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Exit status: 0 when every problem was solved (converged or not), 1 when \
the command failed or, with --batch, when any line is an error (every line's result is still \
written, and the summary on stderr counts the errors), 2 for a usage error."
)]
pub struct IkArgs {
    #[command(flatten)]
    model: ModelArg,
    /// Targets, ';' between tips (metres, model root frame, |x| <= 1000): "fftip=x,y,z" a
    /// position; "fftip=x,y,z@qw,qx,qy,qz" a position and the whole tip frame (unit
    /// quaternion, world frame); "fftip=x,y,z^nx,ny,nz" a position and one tip-frame axis
    /// (--direction-axis) along the direction n (the contact normal; any non-zero length).
    #[arg(long, allow_hyphen_values = true, required_unless_present = "batch")]
    targets: Option<String>,
    /// Solve every problem of a JSONL file: {"targets": {"fftip": [x, y, z], "thtip":
    /// {"position": [x, y, z], "orientation": [w, x, y, z] | "direction": [x, y, z],
    /// "axis": [x, y, z], "weight": w}, ...}, "q0": {...}} ("axis": the tip axis a direction
    /// aims, default z; weights in [1e-6, 1e6]; a key given twice is an error). Streamed:
    /// lines are read, solved on every core and written in input order in constant memory;
    /// one output line per problem line (blank lines skipped), a bad line gives
    /// {"status": "error", "line": N, "error": ...}.
    #[arg(long, conflicts_with = "targets")]
    batch: Option<PathBuf>,
    /// With --batch: write the results here (atomically: a temporary file renamed over it
    /// once every line is written) instead of stdout.
    #[arg(long, requires = "batch")]
    out: Option<PathBuf>,
    #[command(flatten)]
    method: MethodArgs,
    /// Start configuration, NAME=VALUE pairs or a full list (default: mid-range; values out
    /// of the limits are clamped into them, with a warning). Not with --batch (its lines give
    /// their own "q0").
    #[arg(long, allow_hyphen_values = true, conflicts_with = "batch")]
    q0: Option<String>,
    /// Iteration cap, 1..=100000.
    #[arg(long, default_value_t = 500, value_parser = clap::value_parser!(u64).range(1..=MAX_ITERATION_CAP))]
    max_iter: u64,
    /// Tolerance on every targeted tip (m).
    #[arg(long, default_value_t = 1e-4)]
    tol: f64,
    /// The tip-frame axis that "^" targets aim (default z; the built-in hand's DH tip frames
    /// have x along the distal phalanx and the pad facing +y, the URDF's tips z and -y). Not
    /// with --batch (its lines give their own "axis").
    #[arg(
        long,
        allow_hyphen_values = true,
        value_name = "AX,AY,AZ",
        conflicts_with = "batch"
    )]
    direction_axis: Option<String>,
    /// Tolerance on every orientation or direction target (deg).
    #[arg(long, default_value_t = 0.1)]
    orientation_tol: f64,
    /// Keep J1 <= J2 on the coupled distal pairs.
    #[arg(long)]
    couplings: bool,
    /// Step control: adaptive (a trust region on the per-tip clamp: a few long steps to far
    /// targets) or thesis (the fixed clamps dx_max = 3.5 mm, gamma_max = 45 deg).
    #[arg(long, default_value = "adaptive", value_name = "thesis|adaptive")]
    step_control: StepControl,
    /// Print JSON (a batch always writes JSON lines, so not with --batch).
    #[arg(long, conflicts_with = "batch")]
    json: bool,
}

/// Runs `dexhand ik`.
pub fn run(args: IkArgs) -> anyhow::Result<()> {
    if args.out.is_some() && args.batch.is_none() {
        bail!("--out applies to --batch (one problem prints to stdout)");
    }
    let model = args.model.load()?;
    let method = args.method.method()?;
    let settings = IkSettings {
        max_iterations: usize::try_from(args.max_iter).context("--max-iter")?,
        tolerance: args.tol,
        orientation_tolerance: args.orientation_tol.to_radians(),
        honour_couplings: args.couplings,
        step_control: args.step_control,
        ..IkSettings::default()
    };
    settings.validate().context("solver settings")?;
    if let Some(batch) = &args.batch {
        return run_batch(&model, method, settings, batch, args.out.as_deref());
    }
    let mut targets = Targets::parse(&model, args.targets.as_deref().unwrap_or_default())
        .context("reading --targets")?;
    if let Some(text) = &args.direction_axis {
        let axis: Vec<f64> = text
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("--direction-axis {text}: not a number"))?;
        let [ax, ay, az] = axis[..] else {
            bail!("--direction-axis {text}: expected 3 numbers AX,AY,AZ");
        };
        let directed: Vec<String> = (0..model.n_tips())
            .filter(|&t| matches!(targets.orientation(t), OrientationTarget::Direction { .. }))
            .map(|t| model.tip_names()[t].clone())
            .collect();
        if directed.is_empty() {
            bail!("--direction-axis applies to direction targets (TIP=x,y,z^nx,ny,nz), and there are none");
        }
        for name in directed {
            targets
                .set_direction_axis(&model, &name, [ax, ay, az])
                .context("--direction-axis")?;
        }
    }
    let q0 = match &args.q0 {
        Some(text) => {
            let q0 = parse_configuration(&model, text).context("reading --q0")?;
            for w in limit_warnings(&model, &q0) {
                eprintln!("warning: --q0 {w}; the solve starts from it clamped into the limits");
            }
            Some(q0)
        }
        None => None,
    };
    let mut ik = IkSolve::new(&model, method, settings)?;
    let t0 = Instant::now();
    let report = ik.solve(&model, &targets, q0.as_deref())?;
    let elapsed = t0.elapsed().as_secs_f64();
    let out = report_json(&model, &targets, &report, elapsed)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{}: {} after {} iterations, max tip error {:.4} mm, limits {}, {:.0} us",
            method_name(&method),
            report.status.as_str(),
            report.iterations,
            report.max_error * 1e3,
            if report.limits_ok {
                "respected"
            } else {
                "VIOLATED"
            },
            elapsed * 1e6
        );
        for t in 0..model.n_tips() {
            if let Some(e) = report.tip_errors[t] {
                match report.tip_orientation_errors[t] {
                    Some(o) => println!(
                        "  {:<8} error {:.4} mm, orientation {:.4} deg",
                        model.tip_names()[t],
                        e * 1e3,
                        o.to_degrees()
                    ),
                    None => println!("  {:<8} error {:.4} mm", model.tip_names()[t], e * 1e3),
                }
            }
        }
        let q: Vec<String> = model
            .joint_names()
            .iter()
            .zip(&report.q)
            .map(|(n, v)| format!("{n}={v:.5}"))
            .collect();
        println!("  q: {}", q.join(","));
    }
    Ok(())
}

fn method_name(m: &IkMethod) -> String {
    m.build()
        .map(|s| dexhand::ik::IkSolver::name(&s).to_string())
        .unwrap_or_default()
}

/// The result of one solve as JSON (the shape of `ik --json` and of each batch line).
///
/// # Errors
/// A non-finite joint value or error in the report (so no output shows a null, NaN or inf
/// error; bounded targets and weights keep the solves finite, this is the last guard).
pub fn report_json(
    model: &HandModel,
    targets: &Targets,
    report: &IkReport,
    seconds: f64,
) -> anyhow::Result<Value> {
    let finite = |v: &f64| v.is_finite();
    let tip_errors = report
        .tip_errors
        .iter()
        .chain(&report.tip_orientation_errors);
    if !(report.max_error.is_finite()
        && (!targets.has_orientation() || report.max_orientation_error.is_finite())
        && tip_errors.flatten().all(finite))
    {
        bail!(
            "the solve gave a non-finite error (max tip error {}): the targets are out of \
             the solver's numeric range",
            report.max_error
        );
    }
    let mut data = dexhand::HandData::new(model);
    dexhand::kinematics::forward_kinematics(model, &mut data, &report.q)
        .context("the solve gave a non-finite configuration")?;
    let q: Map<String, Value> = model
        .joint_names()
        .iter()
        .zip(&report.q)
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    let tips: Vec<Value> = (0..model.n_tips())
        .map(|t| {
            let p = data.tip_position(t);
            let mut o = json!({"name": model.tip_names()[t], "position": [p.x, p.y, p.z]});
            if let Some(target) = targets.position(t) {
                o["target"] = json!([target.x, target.y, target.z]);
                o["error"] = json!(report.tip_errors[t]);
            }
            let r = data.tip_poses[t].rotation;
            match targets.orientation(t) {
                OrientationTarget::Free => {}
                OrientationTarget::Full(q) => {
                    let now = nalgebra::UnitQuaternion::from_rotation_matrix(&r);
                    o["orientation"] = json!([now.w, now.i, now.j, now.k]);
                    o["target_orientation"] = json!([q.w, q.i, q.j, q.k]);
                }
                OrientationTarget::Direction { direction, axis } => {
                    let now = r * axis.into_inner();
                    o["direction"] = json!([now.x, now.y, now.z]);
                    o["target_direction"] = json!([direction.x, direction.y, direction.z]);
                    o["axis"] = json!([axis.x, axis.y, axis.z]);
                }
            }
            if let Some(e) = report.tip_orientation_errors[t] {
                o["orientation_error_deg"] = json!(e.to_degrees());
            }
            o
        })
        .collect();
    let mut out = json!({
        "status": report.status.as_str(),
        "iterations": report.iterations,
        "max_error": report.max_error,
        "q": q,
        "tips": tips,
        "limits_ok": report.limits_ok,
        "time_us": seconds * 1e6,
    });
    if targets.has_orientation() {
        out["max_orientation_error_deg"] = json!(report.max_orientation_error.to_degrees());
    }
    Ok(out)
}

/// One JSONL problem: targets by tip name, optional q0 by joint name.
fn parse_problem(model: &HandModel, line: &str) -> anyhow::Result<(Targets, Option<Vec<f64>>)> {
    let UniqueKeys(v) = serde_json::from_str(line).context("not valid JSON")?;
    let t = v
        .get("targets")
        .and_then(|t| t.as_object())
        .context("missing \"targets\" object")?;
    let mut targets = Targets::new(model);
    for (name, value) in t {
        read_target(model, &mut targets, name, value)?;
    }
    if targets.count() == 0 {
        bail!("no tip targeted");
    }
    let q0 = match v.get("q0") {
        None | Some(Value::Null) => None,
        Some(Value::Object(q)) => {
            let mut pairs = Vec::new();
            for (name, val) in q {
                let x = val
                    .as_f64()
                    .with_context(|| format!("q0 of {name}: {val} is not a number"))?;
                pairs.push((name.clone(), x));
            }
            Some(dexhand::kinematics::configuration_from_pairs(
                model, &pairs,
            )?)
        }
        Some(other) => bail!("q0 must be an object of joint values, got {other}"),
    };
    Ok((targets, q0))
}

/// `n` numbers of a JSON array.
fn json_numbers<const N: usize>(value: &Value, what: &str) -> anyhow::Result<[f64; N]> {
    let a = value
        .as_array()
        .filter(|a| a.len() == N)
        .with_context(|| format!("{what} must be an array of {N} numbers, got {value}"))?;
    let mut out = [0.0; N];
    for (k, c) in a.iter().enumerate() {
        out[k] = c
            .as_f64()
            .with_context(|| format!("{what}: {c} is not a number"))?;
    }
    Ok(out)
}

/// One JSONL target: `[x, y, z]`, or `{"position": [x, y, z], "orientation": [w, x, y, z] |
/// "direction": [x, y, z], "axis": [x, y, z], "weight": w}`.
fn read_target(
    model: &HandModel,
    targets: &mut Targets,
    name: &str,
    value: &Value,
) -> anyhow::Result<()> {
    let Some(o) = value.as_object() else {
        let p = json_numbers::<3>(value, &format!("target of {name}"))?;
        targets.set(model, name, p)?;
        return Ok(());
    };
    for key in o.keys() {
        if !["position", "orientation", "direction", "axis", "weight"].contains(&key.as_str()) {
            bail!("target of {name}: unknown key \"{key}\" (position, orientation, direction, axis, weight)");
        }
    }
    let p = json_numbers::<3>(
        o.get("position")
            .with_context(|| format!("target of {name} needs \"position\""))?,
        &format!("position of {name}"),
    )?;
    match (o.get("orientation"), o.get("direction")) {
        (Some(_), Some(_)) => {
            bail!("target of {name}: give \"orientation\" or \"direction\", not both")
        }
        (Some(q), None) => {
            let q = json_numbers::<4>(q, &format!("orientation of {name} ([w, x, y, z])"))?;
            targets.set_pose(model, name, p, q)?;
        }
        (None, Some(d)) => {
            let d = json_numbers::<3>(d, &format!("direction of {name}"))?;
            targets.set_direction(model, name, p, d)?;
            if let Some(a) = o.get("axis") {
                let a = json_numbers::<3>(a, &format!("axis of {name}"))?;
                targets.set_direction_axis(model, name, a)?;
            }
        }
        (None, None) => {
            targets.set(model, name, p)?;
        }
    }
    if o.contains_key("axis") && !o.contains_key("direction") {
        bail!("target of {name}: \"axis\" needs a \"direction\"");
    }
    if let Some(w) = o.get("weight") {
        let w = w
            .as_f64()
            .with_context(|| format!("weight of {name}: {w} is not a number"))?;
        targets.set_weight(model, name, w)?;
    }
    Ok(())
}

/// A JSON value whose objects have no key twice (serde_json's `Map` keeps the last one, so a
/// problem line with `"fftip"` twice would silently solve for the second).
struct UniqueKeys(Value);

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniqueKeysVisitor).map(UniqueKeys)
    }
}

struct UniqueKeysVisitor;

impl<'de> Visitor<'de> for UniqueKeysVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::Number(v.into()))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| E::custom(format!("number {v} is not finite")))
    }

    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(UniqueKeys(v)) = seq.next_element()? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(de::Error::custom(format!("key \"{key}\" is given twice")));
            }
            let UniqueKeys(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

/// How one batch line ended: `None` for an error line, else `(status, iterations, seconds)`.
type Solved = Option<(IkStatus, usize, f64)>;

/// One batch line: its number (from 1) and its text, or why it could not be read.
type Line = (usize, Result<String, String>);

/// Reads the next line of `reader` into `buf` (without its `\n` or `\r\n`): `None` at the end,
/// `Some(Err(reason))` for a line that is not UTF-8 or longer than [`MAX_LINE_BYTES`] (which
/// is skipped to its end, so memory stays bounded whatever the input).
fn read_line(
    reader: &mut impl BufRead,
    buf: &mut Vec<u8>,
) -> std::io::Result<Option<Result<String, String>>> {
    buf.clear();
    let n = std::io::Read::take(&mut *reader, MAX_LINE_BYTES as u64 + 1).read_until(b'\n', buf)?;
    if n == 0 {
        return Ok(None);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    }
    if buf.len() > MAX_LINE_BYTES {
        loop {
            let available = reader.fill_buf()?;
            if available.is_empty() {
                break;
            }
            match available.iter().position(|&b| b == b'\n') {
                Some(i) => {
                    reader.consume(i + 1);
                    break;
                }
                None => {
                    let len = available.len();
                    reader.consume(len);
                }
            }
        }
        return Ok(Some(Err(format!("longer than {MAX_LINE_BYTES} bytes"))));
    }
    Ok(Some(match std::str::from_utf8(buf) {
        Ok(text) => Ok(text.to_owned()),
        Err(e) => Err(format!(
            "not valid UTF-8 (byte {} of the line)",
            e.valid_up_to() + 1
        )),
    }))
}

/// Solves one batch line: its output line and how it ended.
fn solve_line(model: &HandModel, ik: &mut IkSolve, (k, line): &Line) -> (String, Solved) {
    let error = |e: String| {
        let v = json!({"status": "error", "line": k, "error": e});
        (v.to_string(), None)
    };
    let (targets, q0) = match line
        .as_ref()
        .map_err(|e| e.clone())
        .and_then(|l| parse_problem(model, l).map_err(|e| format!("{e:#}")))
    {
        Ok(p) => p,
        Err(e) => return error(e),
    };
    let t0 = Instant::now();
    match ik.solve(model, &targets, q0.as_deref()) {
        Ok(report) => {
            let secs = t0.elapsed().as_secs_f64();
            match report_json(model, &targets, &report, secs) {
                Ok(v) => (
                    v.to_string(),
                    Some((report.status, report.iterations, secs)),
                ),
                Err(e) => error(format!("{e:#}")),
            }
        }
        Err(e) => error(e.to_string()),
    }
}

/// What the batch summary reports, in memory constant in the number of problems.
#[derive(Default)]
struct BatchSummary {
    total: usize,
    errors: usize,
    converged: usize,
    stalled: usize,
    /// The first few error lines, for the final message.
    first_errors: Vec<usize>,
    iterations: Quantiles,
    times_us: Quantiles,
}

impl BatchSummary {
    fn add(&mut self, line: usize, solved: Solved) {
        self.total += 1;
        let Some((status, iterations, secs)) = solved else {
            self.errors += 1;
            if self.first_errors.len() < 5 {
                self.first_errors.push(line);
            }
            return;
        };
        self.converged += usize::from(status == IkStatus::Converged);
        self.stalled += usize::from(status == IkStatus::Stalled);
        self.iterations.add(iterations as f64);
        self.times_us.add(secs * 1e6);
    }
}

/// Counts of non-negative values binned to 10 significant bits (bins 0.1 % wide): the
/// quantiles of any number of values in memory bounded by their range, not their count.
/// Integers below 2048 are their own bins, so iteration counts come out exact.
#[derive(Default)]
struct Quantiles {
    counts: BTreeMap<u64, u64>,
    n: u64,
    sum: f64,
}

impl Quantiles {
    /// Mantissa bits dropped: 52 - 10.
    const SHIFT: u32 = 42;

    fn add(&mut self, v: f64) {
        let v = if v.is_finite() { v.max(0.0) } else { 0.0 };
        *self.counts.entry(v.to_bits() >> Self::SHIFT).or_default() += 1;
        self.n += 1;
        self.sum += v;
    }

    /// The nearest-rank `p`-quantile (the lower edge of its bin), 0 when empty.
    fn quantile(&self, p: f64) -> f64 {
        let rank = ((p * self.n as f64).ceil() as u64).clamp(1, self.n.max(1));
        let mut seen = 0;
        for (&bin, &count) in &self.counts {
            seen += count;
            if seen >= rank {
                return f64::from_bits(bin << Self::SHIFT);
            }
        }
        0.0
    }

    fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum / self.n as f64
        }
    }
}

fn run_batch(
    model: &HandModel,
    method: IkMethod,
    settings: IkSettings,
    path: &Path,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
    let mut writer = JsonLines::create(out)?;
    let solver = IkSolve::new(model, method, settings)?;
    let progress = std::io::stderr().is_terminal();
    let wall = Instant::now();
    let mut summary = BatchSummary::default();
    let mut chunk: Vec<Line> = Vec::with_capacity(BATCH_CHUNK);
    let mut buf = Vec::new();
    let mut line_number = 0;
    let mut at_end = false;
    while !at_end {
        chunk.clear();
        while chunk.len() < BATCH_CHUNK {
            let Some(line) = read_line(&mut reader, &mut buf)
                .with_context(|| format!("reading {}", path.display()))?
            else {
                at_end = true;
                break;
            };
            line_number += 1;
            if !matches!(&line, Ok(text) if text.trim().is_empty()) {
                chunk.push((line_number, line));
            }
        }
        // one solver per worker, the chunk's lines in parallel, results in input order
        let solved: Vec<(String, Solved)> = chunk
            .par_iter()
            .map_init(|| solver.clone(), |ik, line| solve_line(model, ik, line))
            .collect();
        for ((k, _), (text, result)) in chunk.iter().zip(solved) {
            writer.line(&text)?;
            summary.add(*k, result);
        }
        if progress && summary.total > 0 {
            eprint!("\rsolved {}", summary.total);
        }
    }
    if progress && summary.total > 0 {
        eprintln!();
    }
    writer.finish()?;
    let wall = wall.elapsed().as_secs_f64();
    let s = &summary;
    let total = s.total;
    let solved = total - s.errors;
    eprintln!(
        "{total} problems ({}): {} converged ({:.2} %), {} stalled, {} max_iterations, {} errors",
        method_name(&method),
        s.converged,
        100.0 * s.converged as f64 / total.max(1) as f64,
        s.stalled,
        solved - s.converged - s.stalled,
        s.errors,
    );
    eprintln!(
        "iterations median {:.0}, p95 {:.0}; time per solve median {:.1} us, p95 {:.1} us, mean {:.1} us; wall {:.3} s on {} threads",
        s.iterations.quantile(0.5),
        s.iterations.quantile(0.95),
        s.times_us.quantile(0.5),
        s.times_us.quantile(0.95),
        s.times_us.mean(),
        wall,
        rayon::current_num_threads()
    );
    if s.errors > 0 {
        let lines: Vec<String> = s.first_errors.iter().map(|k| k.to_string()).collect();
        bail!(
            "{} of {total} problems failed (line{} {}{}); every line's result is written",
            s.errors,
            if s.errors == 1 { "" } else { "s" },
            lines.join(", "),
            if s.errors > lines.len() { ", ..." } else { "" }
        );
    }
    Ok(())
}

/// The `p`-quantile (nearest rank) of `v` (sorted in place); 0 for an empty slice.
pub fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let k = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1;
    v[k]
}
