//! Time units for axes whose values are durations in seconds (latencies, periods).

/// A unit of time a plot axis can show seconds in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeUnit {
    /// Seconds, `s`.
    #[default]
    Seconds,
    /// Milliseconds, `ms`.
    Milliseconds,
    /// Microseconds, `us`.
    Microseconds,
    /// Nanoseconds, `ns`.
    Nanoseconds,
}

impl TimeUnit {
    /// The largest unit in which the largest finite magnitude of `seconds` is at least 1
    /// (nanoseconds below 1 us; seconds when there is no non-zero finite value).
    pub fn for_seconds(seconds: impl IntoIterator<Item = f64>) -> Self {
        let largest = seconds
            .into_iter()
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        if largest == 0.0 || largest >= 1.0 {
            Self::Seconds
        } else if largest >= 1e-3 {
            Self::Milliseconds
        } else if largest >= 1e-6 {
            Self::Microseconds
        } else {
            Self::Nanoseconds
        }
    }

    /// How many of this unit make one second.
    pub fn per_second(self) -> f64 {
        match self {
            Self::Seconds => 1.0,
            Self::Milliseconds => 1e3,
            Self::Microseconds => 1e6,
            Self::Nanoseconds => 1e9,
        }
    }

    /// The unit's symbol (ASCII: `s`, `ms`, `us`, `ns`).
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Seconds => "s",
            Self::Milliseconds => "ms",
            Self::Microseconds => "us",
            Self::Nanoseconds => "ns",
        }
    }

    /// `seconds` in this unit.
    pub fn scale(self, seconds: f64) -> f64 {
        seconds * self.per_second()
    }

    /// Scales every value (given in seconds) to this unit in place.
    pub fn scale_all(self, seconds: &mut [f64]) {
        let k = self.per_second();
        seconds.iter_mut().for_each(|v| *v *= k);
    }

    /// An axis label `quantity (unit)`; a trailing ` (s)` on `quantity` is replaced, so
    /// `latency (s)` becomes `latency (ms)`.
    pub fn label(self, quantity: &str) -> String {
        let q = quantity.trim_end();
        let q = q.strip_suffix("(s)").unwrap_or(q).trim_end();
        if q.is_empty() {
            format!("({})", self.symbol())
        } else {
            format!("{q} ({})", self.symbol())
        }
    }
}

impl std::fmt::Display for TimeUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.symbol())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_follows_the_largest_magnitude() {
        assert_eq!(TimeUnit::for_seconds([2.0, 0.1]), TimeUnit::Seconds);
        assert_eq!(TimeUnit::for_seconds([2e-3, 1e-5]), TimeUnit::Milliseconds);
        assert_eq!(
            TimeUnit::for_seconds([f64::NAN, -3e-5, 1e-6]),
            TimeUnit::Microseconds
        );
        assert_eq!(TimeUnit::for_seconds([4e-8]), TimeUnit::Nanoseconds);
        assert_eq!(TimeUnit::for_seconds([]), TimeUnit::Seconds);
        assert_eq!(
            TimeUnit::for_seconds([0.0, f64::INFINITY]),
            TimeUnit::Seconds
        );
    }

    #[test]
    fn labels_replace_the_seconds_unit() {
        let us = TimeUnit::Microseconds;
        assert_eq!(us.label("latency (s)"), "latency (us)");
        assert_eq!(us.label("latency"), "latency (us)");
        assert_eq!(us.label(""), "(us)");
        assert_eq!(TimeUnit::Milliseconds.scale(0.0025), 2.5);
        let mut v = [1e-6, 2e-6];
        us.scale_all(&mut v);
        assert_eq!(v, [1.0, 2.0]);
    }
}
