//! The host's share of a paced run's deadline misses: the pacing of `dexhand run NAME
//! --realtime` (`dexhand_experiments::realtime::RealtimeScheduling`: pinned, `SCHED_FIFO`
//! when permitted, a sleep then a spin before each release) around a synthetic tick of fixed
//! work instead of the closed loop, 1 kHz. A miss here (latency = completion - release above the period) is
//! not dexhand's computation: it is time the thread did not run. The synthetic tick is
//! calibrated before the run to take `TICK_US` on an undisturbed CPU; the longest gap
//! between two consecutive clock reads of the tick's loop is the longest stall seen inside
//! it.
//! `cargo run --release -p dexhand-experiments --example paced_baseline -- [SECONDS=10] [TICK_US=200]`
use dexhand_experiments::realtime::RealtimeScheduling;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Fixed work: `rounds` rounds of a dependent multiply-add chain, with a clock read per round.
/// Returns the longest gap between two clock reads.
fn work(rounds: u64) -> Duration {
    let mut x = black_box(1.0f64);
    let mut last = Instant::now();
    let mut gap = Duration::ZERO;
    for _ in 0..rounds {
        for _ in 0..64 {
            x = x * 0.999_999_9 + 1e-9;
        }
        let now = Instant::now();
        gap = gap.max(now - last);
        last = now;
    }
    black_box(x);
    gap
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let tick_us: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(200.0);
    if !(seconds > 0.0 && seconds <= 3600.0 && tick_us > 0.0 && tick_us < 1000.0) {
        eprintln!("usage: paced_baseline [SECONDS in (0, 3600]] [TICK_US in (0, 1000)]");
        std::process::exit(2);
    }
    // calibrate: the fastest of 50 tries of 1000 rounds (the undisturbed speed)
    let best = (0..50)
        .map(|_| {
            let t = Instant::now();
            work(1000);
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    let rounds = ((tick_us * 1e-6 / best) * 1000.0).round().max(1.0) as u64;
    let period = Duration::from_millis(1);
    let n = (seconds * 1000.0).round() as u32;
    let mut latency = Vec::with_capacity(n as usize);
    let mut stall = Duration::ZERO;
    let rt = RealtimeScheduling::request();
    let start = Instant::now();
    for k in 0..n {
        let release = start + period * k;
        rt.wait_until(release);
        stall = stall.max(work(rounds));
        latency.push(release.elapsed().as_secs_f64());
    }
    let grant = rt.finish();
    let misses = latency.iter().filter(|&&l| l > 1e-3).count();
    latency.sort_by(f64::total_cmp);
    let q = |p: f64| latency[((latency.len() - 1) as f64 * p).round() as usize] * 1e6;
    println!(
        "paced baseline: {n} ticks at 1 kHz, synthetic tick {tick_us:.0} us of fixed work ({})",
        grant.describe()
    );
    println!(
        "  latency median {:.1} us, p99 {:.1} us, max {:.1} us; deadline misses {misses}; longest stall inside a tick {:.1} us",
        q(0.5),
        q(0.99),
        q(1.0),
        stall.as_secs_f64() * 1e6
    );
}
