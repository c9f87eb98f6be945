//! Figures of merit of a recorded response: rise time, time to the 5 % band, overshoot,
//! steady-state error, RMS tracking error, chattering RMS, peaks.
//!
//! All functions take parallel slices `t` (s, increasing) and `y` and a time window; samples
//! outside the window are ignored. They return `None` when the window holds no sample or the
//! quantity does not exist (e.g. a response that never enters its 5 % band).

use serde::Serialize;

/// Step-response metrics of `y` for a reference step from `y0` to `y1` at `t_step`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepMetrics {
    /// Time from 10 % to 90 % of the step, s.
    pub rise_time: Option<f64>,
    /// Time from the step until `y` stays within 5 % of `|y1 - y0|` around `y1`, s.
    pub settling_time_5pct: Option<f64>,
    /// Largest excursion beyond `y1`, in % of `|y1 - y0|` (>= 0).
    pub overshoot_pct: Option<f64>,
    /// Mean of `y1 - y` over the last 10 % of the window (signed, units of `y`).
    pub steady_state_error: Option<f64>,
}

/// Step metrics in the window `[t_step, t_end]`.
pub fn step_metrics(
    t: &[f64],
    y: &[f64],
    t_step: f64,
    t_end: f64,
    y0: f64,
    y1: f64,
) -> StepMetrics {
    let amp = y1 - y0;
    let idx: Vec<usize> = (0..t.len())
        .filter(|&k| t[k] >= t_step && t[k] <= t_end)
        .collect();
    if idx.is_empty() || amp == 0.0 {
        return StepMetrics {
            rise_time: None,
            settling_time_5pct: None,
            overshoot_pct: None,
            steady_state_error: None,
        };
    }
    let frac = |k: usize| (y[k] - y0) / amp;
    let first = |level: f64| {
        idx.iter()
            .copied()
            .find(|&k| frac(k) >= level)
            .map(|k| t[k])
    };
    let rise_time = match (first(0.1), first(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let band = 0.05 * amp.abs();
    let last_out = idx
        .iter()
        .copied()
        .rev()
        .find(|&k| (y[k] - y1).abs() > band);
    let settling_time_5pct = match last_out {
        None => Some(0.0),
        Some(k) if k == *idx.last().unwrap() => None,
        Some(k) => Some(t[k + 1] - t_step),
    };
    let over = idx
        .iter()
        .map(|&k| (y[k] - y1) * amp.signum() / amp.abs())
        .fold(0.0f64, f64::max);
    let tail_start = t_end - 0.1 * (t_end - t_step);
    let tail: Vec<f64> = idx
        .iter()
        .filter(|&&k| t[k] >= tail_start)
        .map(|&k| y1 - y[k])
        .collect();
    StepMetrics {
        rise_time,
        settling_time_5pct,
        overshoot_pct: Some(100.0 * over),
        steady_state_error: mean(&tail),
    }
}

fn mean(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        None
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

fn window<'a>(t: &'a [f64], y: &'a [f64], a: f64, b: f64) -> impl Iterator<Item = f64> + 'a {
    t.iter()
        .zip(y)
        .filter(move |(tk, _)| **tk >= a && **tk <= b)
        .map(|(_, v)| *v)
}

/// Root mean square of `y` over `[a, b]`.
pub fn rms(t: &[f64], y: &[f64], a: f64, b: f64) -> Option<f64> {
    let v: Vec<f64> = window(t, y, a, b).map(|x| x * x).collect();
    mean(&v).map(f64::sqrt)
}

/// Mean of `y` over `[a, b]`.
pub fn mean_in(t: &[f64], y: &[f64], a: f64, b: f64) -> Option<f64> {
    let v: Vec<f64> = window(t, y, a, b).collect();
    mean(&v)
}

/// RMS of `r - y` over `[a, b]`.
pub fn rms_error(t: &[f64], y: &[f64], r: &[f64], a: f64, b: f64) -> Option<f64> {
    let e: Vec<f64> = y.iter().zip(r).map(|(y, r)| r - y).collect();
    rms(t, &e, a, b)
}

/// Largest `|y|` over `[a, b]`.
pub fn peak_abs(t: &[f64], y: &[f64], a: f64, b: f64) -> Option<f64> {
    window(t, y, a, b).map(f64::abs).reduce(f64::max)
}

/// Peak-to-peak of `y` over `[a, b]`.
pub fn peak_to_peak(t: &[f64], y: &[f64], a: f64, b: f64) -> Option<f64> {
    let v: Vec<f64> = window(t, y, a, b).collect();
    let max = v.iter().copied().reduce(f64::max)?;
    let min = v.iter().copied().reduce(f64::min)?;
    Some(max - min)
}

/// Time lag (s, >= 0, up to `max_lag`) that minimises the RMS of `r(t - lag) - y(t)` over
/// `[a, b]`, for uniformly sampled `t`.
pub fn lag(t: &[f64], y: &[f64], r: &[f64], a: f64, b: f64, max_lag: f64) -> Option<f64> {
    if t.len() < 2 {
        return None;
    }
    let step = t[1] - t[0];
    let max_shift = (max_lag / step).round() as usize;
    let mut best: Option<(f64, usize)> = None;
    for shift in 0..=max_shift {
        let mut sum = 0.0;
        let mut n = 0usize;
        for k in shift..t.len() {
            if t[k] >= a && t[k] <= b {
                let e = r[k - shift] - y[k];
                sum += e * e;
                n += 1;
            }
        }
        if n > 0 {
            let v = sum / n as f64;
            if best.is_none_or(|(b, _)| v < b) {
                best = Some((v, shift));
            }
        }
    }
    best.map(|(_, s)| s as f64 * step)
}

/// Chattering RMS over `[a, b]` from per-interval RMS bins (as in
/// [`super::SimOutput::chatter`]): `sqrt(mean(bin^2))`.
pub fn chatter_rms(t: &[f64], bins: &[f64], a: f64, b: f64) -> Option<f64> {
    rms(t, bins, a, b)
}

/// Time spent with `flag > 0.5` over `[a, b]`, s (e.g. `alpha`, the backlash crossing).
pub fn time_with_flag(t: &[f64], flag: &[f64], a: f64, b: f64) -> f64 {
    if t.len() < 2 {
        return 0.0;
    }
    let step = t[1] - t[0];
    window(t, flag, a, b).filter(|f| *f > 0.5).count() as f64 * step
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_step_has_textbook_metrics() {
        let tau = 0.1;
        let t: Vec<f64> = (0..=2000).map(|k| k as f64 * 1e-3).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t / tau).exp()).collect();
        let m = step_metrics(&t, &y, 0.0, 2.0, 0.0, 1.0);
        assert!((m.rise_time.unwrap() - tau * 9f64.ln()).abs() < 2e-3);
        assert!((m.settling_time_5pct.unwrap() - tau * 20f64.ln()).abs() < 2e-3);
        assert_eq!(m.overshoot_pct.unwrap(), 0.0);
        assert!(m.steady_state_error.unwrap().abs() < 1e-6);
    }

    #[test]
    fn lag_of_a_shifted_sine() {
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 1e-3).collect();
        let r: Vec<f64> = t.iter().map(|t| (6.0 * t).sin()).collect();
        let y: Vec<f64> = t.iter().map(|t| (6.0 * (t - 0.05)).sin()).collect();
        assert!((lag(&t, &y, &r, 1.0, 4.0, 0.2).unwrap() - 0.05).abs() < 1.5e-3);
    }
}
