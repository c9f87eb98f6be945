//! Axis ranges, tick positions and tick labels.
//!
//! Ticks sit at multiples of a nice step m * 10^e with m in {1, 2, 5}. Their labels carry the
//! fewest decimals that tell neighbouring ticks apart (the same count on the whole axis), are
//! never `-0`, and switch to an engineering exponent (`0.2e-6`, `10e6`) when the largest tick
//! is below 1e-3 or at least 1e6.

/// Values beyond this magnitude are not drawn (their differences overflow pixel mapping).
pub(crate) const MAX_ABS: f64 = 1e300;

/// Whether a value can be placed on an axis.
pub(crate) fn drawable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_ABS
}

/// Whether a value is an integer that `f64` represents exactly.
pub(crate) fn is_integer(v: f64) -> bool {
    v.fract() == 0.0 && v.abs() < 9.0e15
}

/// The range `[lo, hi]` of the drawable values, padded by `pad` (a fraction of the span) on
/// each side. A constant gets a non-zero range around it (+-1 for integers and zero,
/// +-5 % of the value otherwise); no drawable value gives `[0, 1]`.
pub(crate) fn data_range(values: impl Iterator<Item = f64>, integer: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| drawable(*v)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-9 * scale || hi - lo < 1e-280 {
        let mid = 0.5 * (lo + hi);
        let half = if integer || mid.abs() < 1e-280 {
            1.0
        } else {
            0.05 * mid.abs()
        };
        return (mid - half, mid + half);
    }
    let d = pad * (hi - lo);
    (lo - d, hi + d)
}

/// A tick step m * 10^e with m in {1, 2, 5}.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Step {
    /// 1, 2 or 5.
    pub mantissa: i64,
    /// Power of ten.
    pub exponent: i32,
}

impl Step {
    /// The step's value.
    pub fn value(self) -> f64 {
        self.mantissa as f64 * 10f64.powi(self.exponent)
    }

    /// The next larger nice step.
    pub fn next(self) -> Self {
        match self.mantissa {
            1 => Self {
                mantissa: 2,
                ..self
            },
            2 => Self {
                mantissa: 5,
                ..self
            },
            _ => Self {
                mantissa: 1,
                exponent: self.exponent + 1,
            },
        }
    }

    /// The smallest nice step not below `s` (`s > 0`); at least 1 when `integer`.
    pub fn at_least(s: f64, integer: bool) -> Self {
        let s = if integer { s.max(1.0) } else { s };
        let mut step = Self {
            mantissa: 1,
            exponent: s.log10().floor() as i32 - 1,
        };
        while step.value() < s * (1.0 - 1e-12) {
            step = step.next();
        }
        step
    }

    /// `k` times the step, rounded once (so 3 * 0.1 is 0.3, not 0.30000000000000004).
    fn times(self, k: i64) -> f64 {
        let km = (k * self.mantissa) as f64;
        if self.exponent >= 0 {
            km * 10f64.powi(self.exponent)
        } else {
            km / 10f64.powi(-self.exponent)
        }
    }
}

/// The multiples of `step` inside `[lo, hi]` (at most 1000 of them).
pub(crate) fn tick_values(lo: f64, hi: f64, step: Step) -> Vec<f64> {
    let s = step.value();
    let k0 = (lo / s - 1e-9).ceil();
    let k1 = (hi / s + 1e-9).floor();
    if !(k0.is_finite() && k1.is_finite()) || k1 - k0 > 1000.0 || k1 < k0 {
        return Vec::new();
    }
    (k0 as i64..=k1 as i64).map(|k| step.times(k)).collect()
}

/// The smallest nice step that puts at most `max_ticks` ticks in `[lo, hi]`.
pub(crate) fn first_step(lo: f64, hi: f64, max_ticks: usize, integer: bool) -> Step {
    let max_ticks = max_ticks.max(2);
    let mut step = Step::at_least((hi - lo) / max_ticks as f64, integer);
    for _ in 0..8 {
        if tick_values(lo, hi, step).len() <= max_ticks {
            break;
        }
        step = step.next();
    }
    step
}

/// Tick positions and their labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct AxisTicks {
    /// Tick positions, increasing.
    pub values: Vec<f64>,
    /// One label per tick.
    pub labels: Vec<String>,
}

impl AxisTicks {
    /// The ticks of `step` in `[lo, hi]`, labelled.
    pub fn new(lo: f64, hi: f64, step: Step) -> Self {
        let values = tick_values(lo, hi, step);
        let labels = format_ticks(&values, step);
        Self { values, labels }
    }
}

/// Labels of ticks spaced by `step`: fixed decimals, or an engineering exponent shared by the
/// axis when the largest tick is below 1e-3 or at least 1e6.
pub(crate) fn format_ticks(values: &[f64], step: Step) -> Vec<String> {
    let largest = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if largest > 0.0 && !(1e-3..1e6).contains(&largest) {
        let mut e = largest.log10().floor() as i32;
        if 10f64.powi(e + 1) <= largest {
            e += 1;
        }
        let e3 = 3 * e.div_euclid(3);
        let decimals = (e3 - step.exponent).max(0) as usize;
        let unit = 10f64.powi(e3);
        values
            .iter()
            .map(|&v| {
                if v == 0.0 {
                    "0".to_string()
                } else {
                    no_negative_zero(format!("{:.*}e{e3}", decimals, v / unit))
                }
            })
            .collect()
    } else {
        let decimals = (-step.exponent).max(0) as usize;
        values
            .iter()
            .map(|&v| no_negative_zero(format!("{v:.decimals$}")))
            .collect()
    }
}

/// Drops the sign of a label that reads as zero (`-0`, `-0.00`, `-0.0e-6`).
fn no_negative_zero(s: String) -> String {
    let mantissa = s.split('e').next().unwrap_or("");
    if s.starts_with('-') && mantissa.chars().all(|c| matches!(c, '-' | '0' | '.')) {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ticks(lo: f64, hi: f64, n: usize, integer: bool) -> Vec<String> {
        AxisTicks::new(lo, hi, first_step(lo, hi, n, integer)).labels
    }

    #[test]
    fn integer_axes_get_integer_ticks() {
        assert_eq!(ticks(0.0, 3.0, 8, true), ["0", "1", "2", "3"]);
        // the same range as reals would get half steps
        assert!(ticks(0.0, 3.0, 8, false).contains(&"2.5".to_string()));
        assert_eq!(
            ticks(0.0, 37.0, 8, true),
            ["0", "5", "10", "15", "20", "25", "30", "35"]
        );
        assert_eq!(ticks(1.0, 2.0, 10, true), ["1", "2"]);
    }

    #[test]
    fn labels_are_short_and_never_negative_zero() {
        assert_eq!(
            ticks(-1.0, 1.0, 5, false),
            ["-1.0", "-0.5", "0.0", "0.5", "1.0"]
        );
        let l = ticks(0.0, 0.35, 4, false);
        assert_eq!(l, ["0.0", "0.1", "0.2", "0.3"]);
        let step = Step {
            mantissa: 1,
            exponent: -1,
        };
        assert_eq!(
            format_ticks(&[-1e-17, -0.0, 0.1], step),
            ["0.0", "0.0", "0.1"]
        );
        let int = Step {
            mantissa: 1,
            exponent: 0,
        };
        assert_eq!(format_ticks(&[-0.0, -0.4, 2.0], int), ["0", "0", "2"]);
        assert_eq!(
            ticks(-0.3, 0.3, 7, false),
            ["-0.3", "-0.2", "-0.1", "0.0", "0.1", "0.2", "0.3"]
        );
    }

    #[test]
    fn tiny_and_huge_ranges_use_a_shared_exponent() {
        assert_eq!(
            ticks(0.0, 1e-6, 6, false),
            ["0", "0.2e-6", "0.4e-6", "0.6e-6", "0.8e-6", "1.0e-6"]
        );
        let big = ticks(1e6, 1e7, 10, false);
        assert_eq!(big.first().unwrap(), "1e6");
        assert_eq!(big.last().unwrap(), "10e6");
        assert_eq!(big.len(), 10);
        assert_eq!(ticks(0.0, 5e-4, 6, false)[1], "100e-6");
        // fixed notation in between, with decimals from the step
        assert_eq!(
            ticks(0.0, 2e-3, 5, false),
            ["0.0000", "0.0005", "0.0010", "0.0015", "0.0020"]
        );
    }

    #[test]
    fn neighbouring_labels_differ() {
        for (lo, hi) in [
            (1.0, 1.0 + 1e-9),
            (1e6, 1e6 + 3.0),
            (-7e-9, 3e-9),
            (0.1, 0.7),
        ] {
            let l = ticks(lo, hi, 6, false);
            assert!(l.len() >= 2, "{lo} {hi}: {l:?}");
            assert!(l.windows(2).all(|w| w[0] != w[1]), "{lo} {hi}: {l:?}");
        }
    }

    #[test]
    fn constants_and_bad_values_get_a_real_range() {
        assert_eq!(data_range([5.0, 5.0].into_iter(), true, 0.05), (4.0, 6.0));
        assert_eq!(data_range([0.0].into_iter(), false, 0.05), (-1.0, 1.0));
        let (lo, hi) = data_range([2.0, 2.0].into_iter(), false, 0.05);
        assert!(lo < 2.0 && hi > 2.0 && hi - lo < 1.0);
        let (lo, hi) = data_range([1e-12, 1e-12].into_iter(), false, 0.05);
        assert!(lo < 1e-12 && hi > 1e-12 && lo > 0.0);
        assert_eq!(
            data_range([f64::NAN, f64::INFINITY, 1e308].into_iter(), false, 0.05),
            (0.0, 1.0)
        );
        assert_eq!(
            data_range([f64::NAN, 0.0, 1.0].into_iter(), false, 0.0),
            (0.0, 1.0)
        );
        // a constant range still gets ticks
        let (lo, hi) = data_range([2.0, 2.0].into_iter(), false, 0.05);
        assert!(ticks(lo, hi, 5, false).len() >= 2);
    }
}
