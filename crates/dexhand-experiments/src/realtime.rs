//! Real-time scheduling of a paced run (`--realtime`): what a control loop on a stock Linux
//! kernel can ask for, and what it was granted.
//!
//! [`RealtimeScheduling::request`], called on the loop thread, pins it to the CPU it runs on,
//! asks for `SCHED_FIFO` at [`FIFO_PRIORITY`] (falling back to `nice -20` without the
//! privilege), keeps that CPU awake with a `SCHED_IDLE` spinner, and locks the memory mapped
//! so far (`mlockall(MCL_CURRENT)`: the loop's buffers are allocated before it starts, so it
//! takes no page fault on them; not `MCL_FUTURE`, under which a later allocation beyond
//! `RLIMIT_MEMLOCK` would fail). [`RealtimeScheduling::wait_until`] then sleeps (absolute
//! `clock_nanosleep`) until [`WAKE_MARGIN`] before each release and spins the rest. Without
//! `SCHED_FIFO` the wait spins the whole slack. Everything is recorded in the
//! [`RealtimeGrant`] and restored when the value is dropped.
//!
//! **Why.** On a stock (`PREEMPT_NONE`) kernel the deadline misses of a 1 kHz loop that is
//! time-shared (even at `nice -20`) come from kernel work items run by a per-CPU `kworker`
//! on the loop's CPU (writeback, free-page reporting to the hypervisor, the conntrack
//! garbage collector): a `kworker` that wakes preempts a time-shared thread whatever its
//! niceness and keeps the CPU until the next scheduler tick. A `SCHED_FIFO` thread is never
//! preempted by a time-shared task, and its timer wake-up marks a running `kworker` at once,
//! which yields at its next `cond_resched()`. But a FIFO thread must sleep: one that spins
//! the whole period runs into the kernel's real-time throttling (a share of every second is
//! kept for time-shared tasks), so it sleeps and the kernel's work runs in the loop's slack.
//! An idle virtual CPU is slow to wake from such a sleep: the `SCHED_IDLE` spinner, pinned
//! to the loop's CPU, keeps it from idling and yields to the FIFO thread at once. What still
//! stalls a FIFO thread is kernel code that does not reschedule and the hypervisor: a
//! `PREEMPT_RT` kernel and an isolated CPU are the remedies a real robot would use. The
//! measurements behind each choice are in docs/BENCHMARKS.md section 12.

use serde::Serialize;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `SCHED_FIFO` priority asked for the loop thread (the middle of Linux's 1-99).
pub const FIFO_PRIORITY: i32 = 50;

/// Niceness asked for the loop thread when `SCHED_FIFO` is refused.
pub const NICENESS: i32 = -20;

/// A `SCHED_FIFO` loop sleeps until this long before each release, then spins.
pub const WAKE_MARGIN: Duration = Duration::from_micros(200);

/// What a paced run was granted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealtimeGrant {
    /// The `SCHED_FIFO` priority the loop thread ran at (`None`: time-shared).
    pub fifo_priority: Option<i32>,
    /// The niceness the loop thread ran at when time-shared (`None`: unchanged or FIFO).
    pub niceness: Option<i32>,
    /// The CPU the loop thread was pinned to.
    pub cpu: Option<usize>,
    /// A `SCHED_IDLE` spinner kept that CPU from idling (FIFO only).
    pub cpu_kept_awake: bool,
    /// The process memory was locked (`mlockall`).
    pub memory_locked: bool,
    /// How the loop waited for each release: `"sleep, then spin the last 200 us"` or
    /// `"spin"`.
    pub pacing: String,
    /// Every request that was refused, with the OS error; empty if everything was granted.
    pub refused: String,
    /// Time the hypervisor ran other guests instead of this machine's CPUs while the run
    /// was paced (Linux "steal" in `/proc/stat`, summed over the CPUs), s; `None` where the
    /// kernel does not report it. A stall that no scheduling inside the machine can avoid.
    pub steal_s: Option<f64>,
}

impl RealtimeGrant {
    /// One line for a terminal summary.
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        parts.push(match (self.fifo_priority, self.niceness) {
            (Some(p), _) => format!("SCHED_FIFO {p}"),
            (None, Some(n)) => format!("nice {n}"),
            (None, None) => "default scheduling".to_string(),
        });
        if let Some(c) = self.cpu {
            parts.push(if self.cpu_kept_awake {
                format!("on CPU {c}, kept awake")
            } else {
                format!("on CPU {c}")
            });
        }
        parts.push(self.pacing.clone());
        parts.push(if self.memory_locked {
            "memory locked".to_string()
        } else {
            "memory not locked".to_string()
        });
        if let Some(t) = self.steal_s {
            parts.push(format!("hypervisor steal {:.0} ms", t * 1e3));
        }
        let text = parts.join(", ");
        if self.refused.is_empty() {
            text
        } else {
            format!("{text} ({})", self.refused)
        }
    }
}

/// The `SCHED_IDLE` spinner that keeps the loop's CPU awake.
#[derive(Debug)]
struct KeepAwake {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<()>,
}

/// Real-time scheduling held for the calling thread while this value lives; it must be
/// dropped on the thread that requested it (it is not `Send`).
#[derive(Debug)]
pub struct RealtimeScheduling {
    /// What was granted.
    pub grant: RealtimeGrant,
    #[cfg(target_os = "linux")]
    restore: linux::Restore,
    keep_awake: Option<KeepAwake>,
    steal_at_start: Option<u64>,
    /// Not `Send`: the scheduling belongs to the requesting thread.
    _thread_bound: std::marker::PhantomData<*const ()>,
}

impl RealtimeScheduling {
    /// Asks for real-time scheduling of the calling thread (module doc); never fails (each
    /// refusal is recorded in [`RealtimeGrant::refused`]).
    pub fn request() -> Self {
        let mut grant = RealtimeGrant {
            fifo_priority: None,
            niceness: None,
            cpu: None,
            cpu_kept_awake: false,
            memory_locked: false,
            pacing: "spin".to_string(),
            refused: String::new(),
            steal_s: None,
        };
        #[cfg(target_os = "linux")]
        {
            let mut refused = Vec::new();
            let restore = linux::Restore::save();
            grant.cpu = linux::pin_to_current_cpu()
                .map_err(|e| refused.push(e))
                .ok();
            match linux::set_fifo(FIFO_PRIORITY) {
                Ok(()) => grant.fifo_priority = Some(FIFO_PRIORITY),
                Err(e) => {
                    refused.push(e);
                    match linux::set_niceness(NICENESS) {
                        Ok(()) => grant.niceness = Some(NICENESS),
                        Err(e) => refused.push(e),
                    }
                }
            }
            let mut keep_awake = None;
            if let (Some(_), Some(cpu)) = (grant.fifo_priority, grant.cpu) {
                match KeepAwake::start(cpu) {
                    Ok(k) => {
                        keep_awake = Some(k);
                        grant.cpu_kept_awake = true;
                    }
                    Err(e) => refused.push(e),
                }
            }
            if grant.fifo_priority.is_some() {
                grant.pacing = format!("sleep, then spin the last {} us", WAKE_MARGIN.as_micros());
            }
            // SAFETY: mlockall takes flags only
            grant.memory_locked = unsafe { libc::mlockall(libc::MCL_CURRENT) } == 0;
            if !grant.memory_locked {
                refused.push(format!("mlockall: {}", std::io::Error::last_os_error()));
            }
            grant.refused = refused.join("; ");
            Self {
                grant,
                restore,
                keep_awake,
                steal_at_start: steal_ticks(),
                _thread_bound: std::marker::PhantomData,
            }
        }
        #[cfg(not(target_os = "linux"))]
        {
            grant.refused = "real-time scheduling is only requested on Linux".into();
            Self {
                grant,
                keep_awake: None,
                steal_at_start: None,
                _thread_bound: std::marker::PhantomData,
            }
        }
    }

    /// Ends the paced run: what was granted, with the steal time since [`Self::request`];
    /// the previous scheduling is restored.
    pub fn finish(mut self) -> RealtimeGrant {
        if let (Some(a), Some(b)) = (self.steal_at_start, steal_ticks()) {
            self.grant.steal_s = Some(b.saturating_sub(a) as f64 / clock_ticks_per_second());
        }
        self.grant.clone()
    }

    /// Waits until `release`: under `SCHED_FIFO` sleeps until [`WAKE_MARGIN`] before it and
    /// spins the rest, otherwise spins (module doc). Returns at once for a past `release`: a
    /// loop slower than its period then runs back to back and, under `SCHED_FIFO`, is
    /// throttled by the kernel after 0.95 s like any real-time task that never sleeps (such a
    /// run misses every deadline anyway).
    pub fn wait_until(&self, release: Instant) {
        #[cfg(target_os = "linux")]
        if self.grant.fifo_priority.is_some() {
            if let Some(wake) = release.checked_sub(WAKE_MARGIN) {
                linux::sleep_until(wake);
            }
        }
        wait_until(release);
    }
}

impl Drop for RealtimeScheduling {
    fn drop(&mut self) {
        if let Some(k) = self.keep_awake.take() {
            k.stop.store(true, Ordering::Relaxed);
            // the spinner only loads a flag: it cannot panic
            let _ = k.thread.join();
        }
        #[cfg(target_os = "linux")]
        {
            self.restore.apply();
            if self.grant.memory_locked {
                // SAFETY: munlockall takes no arguments
                unsafe { libc::munlockall() };
            }
        }
    }
}

impl KeepAwake {
    /// Starts the spinner on `cpu` at `SCHED_IDLE`; an error if the thread cannot be made
    /// so (it is then stopped: a time-shared spinner would compete with the kernel's work).
    #[cfg(target_os = "linux")]
    fn start(cpu: usize) -> Result<Self, String> {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let (tx, rx) = std::sync::mpsc::channel();
        let thread = std::thread::Builder::new()
            .name("dexhand-keep-awake".into())
            .spawn(move || {
                let ready = linux::pin_to(cpu).and_then(|()| linux::set_idle_policy());
                let ok = ready.is_ok();
                // the receiver waits for this message
                let _ = tx.send(ready);
                while ok && !flag.load(Ordering::Relaxed) {
                    std::hint::spin_loop();
                }
            })
            .map_err(|e| format!("keep-awake thread: {e}"))?;
        match rx.recv() {
            Ok(Ok(())) => Ok(Self { stop, thread }),
            Ok(Err(e)) => {
                let _ = thread.join();
                Err(e)
            }
            Err(_) => {
                let _ = thread.join();
                Err("keep-awake thread: exited".into())
            }
        }
    }
}

/// The Linux calls (each on the calling thread: a thread id of 0).
#[cfg(target_os = "linux")]
mod linux {
    use std::time::Instant;

    fn os_error(what: &str) -> String {
        format!("{what}: {}", std::io::Error::last_os_error())
    }

    /// The calling thread's scheduling before a request, to restore.
    #[derive(Debug)]
    pub(super) struct Restore {
        /// Policy and its priority.
        pub(super) policy: Option<(libc::c_int, libc::c_int)>,
        pub(super) niceness: Option<libc::c_int>,
        /// The affinity mask's CPUs.
        pub(super) affinity: Option<Vec<usize>>,
    }

    impl Restore {
        pub(super) fn save() -> Self {
            // SAFETY: plain queries of the calling thread into zeroed out-parameters
            unsafe {
                let policy = libc::sched_getscheduler(0);
                let mut param: libc::sched_param = std::mem::zeroed();
                let policy = (policy >= 0 && libc::sched_getparam(0, &mut param) == 0)
                    .then_some((policy, param.sched_priority));
                *libc::__errno_location() = 0;
                let nice = libc::getpriority(libc::PRIO_PROCESS, 0);
                let niceness = (*libc::__errno_location() == 0).then_some(nice);
                let mut set: libc::cpu_set_t = std::mem::zeroed();
                let affinity = (libc::sched_getaffinity(0, std::mem::size_of_val(&set), &mut set)
                    == 0)
                    .then(|| {
                        (0..libc::CPU_SETSIZE as usize)
                            .filter(|&c| libc::CPU_ISSET(c, &set))
                            .collect()
                    });
                Self {
                    policy,
                    niceness,
                    affinity,
                }
            }
        }

        pub(super) fn apply(&self) {
            // SAFETY: restores values read by `save` for the calling thread
            unsafe {
                if let Some((policy, priority)) = self.policy {
                    let param = libc::sched_param {
                        sched_priority: priority,
                    };
                    libc::sched_setscheduler(0, policy, &param);
                }
                if let Some(nice) = self.niceness {
                    libc::setpriority(libc::PRIO_PROCESS, 0, nice);
                }
                if let Some(cpus) = &self.affinity {
                    let mut set: libc::cpu_set_t = std::mem::zeroed();
                    for &c in cpus {
                        libc::CPU_SET(c, &mut set);
                    }
                    libc::sched_setaffinity(0, std::mem::size_of_val(&set), &set);
                }
            }
        }
    }

    pub(super) fn pin_to(cpu: usize) -> Result<(), String> {
        // SAFETY: a zeroed cpu_set_t with one bit set, passed with its size
        unsafe {
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            if libc::sched_setaffinity(0, std::mem::size_of_val(&set), &set) == 0 {
                Ok(())
            } else {
                Err(os_error(&format!("pin to CPU {cpu}")))
            }
        }
    }

    pub(super) fn pin_to_current_cpu() -> Result<usize, String> {
        // SAFETY: sched_getcpu takes no arguments
        let cpu = unsafe { libc::sched_getcpu() };
        if cpu < 0 {
            return Err(os_error("sched_getcpu"));
        }
        pin_to(cpu as usize).map(|()| cpu as usize)
    }

    pub(super) fn set_fifo(priority: i32) -> Result<(), String> {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: a valid sched_param for the calling thread
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } == 0 {
            Ok(())
        } else {
            Err(os_error(&format!("SCHED_FIFO {priority}")))
        }
    }

    pub(super) fn set_idle_policy() -> Result<(), String> {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: a valid sched_param for the calling thread
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) } == 0 {
            Ok(())
        } else {
            Err(os_error("SCHED_IDLE"))
        }
    }

    pub(super) fn set_niceness(nice: i32) -> Result<(), String> {
        // SAFETY: on Linux PRIO_PROCESS with id 0 sets the calling thread's niceness
        if unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, nice) } == 0 {
            Ok(())
        } else {
            Err(os_error(&format!("nice {nice}")))
        }
    }

    /// Sleeps until `when` on `CLOCK_MONOTONIC` (the clock of `Instant` on Linux), resuming
    /// after signals.
    pub(super) fn sleep_until(when: Instant) {
        let now = Instant::now();
        let Some(ahead) = when.checked_duration_since(now) else {
            return;
        };
        // SAFETY: clock_gettime and clock_nanosleep with valid timespec pointers
        unsafe {
            let mut ts: libc::timespec = std::mem::zeroed();
            if libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) != 0 {
                return;
            }
            let nanos = ts.tv_nsec as i64 + i64::from(ahead.subsec_nanos());
            let target = libc::timespec {
                tv_sec: ts.tv_sec
                    + ahead.as_secs() as libc::time_t
                    + (nanos / 1_000_000_000) as libc::time_t,
                tv_nsec: (nanos % 1_000_000_000) as libc::c_long,
            };
            while libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &target,
                std::ptr::null_mut(),
            ) == libc::EINTR
            {}
        }
    }
}

/// Involuntary context switches of the calling thread so far (`getrusage(RUSAGE_THREAD)`):
/// how often another task of this machine preempted it. `None` off Linux.
pub fn involuntary_switches() -> Option<u64> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: getrusage writes the zeroed struct it is given
        unsafe {
            let mut u: libc::rusage = std::mem::zeroed();
            if libc::getrusage(libc::RUSAGE_THREAD, &mut u) == 0 {
                return Some(u.ru_nivcsw as u64);
            }
        }
        None
    }
    #[cfg(not(target_os = "linux"))]
    {
        None
    }
}

/// Steal ticks of all CPUs (the 8th value of the `cpu` line of `/proc/stat`).
fn steal_ticks() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/stat").ok()?;
    let line = text.lines().next()?;
    let mut it = line.split_whitespace();
    (it.next()? == "cpu").then_some(())?;
    it.nth(7)?.parse().ok()
}

fn clock_ticks_per_second() -> f64 {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: sysconf takes a constant name
        let t = unsafe { libc::sysconf(libc::_SC_CLK_TCK) };
        if t > 0 {
            return t as f64;
        }
    }
    100.0
}

/// Spins until `deadline` (module doc).
pub fn wait_until(deadline: Instant) {
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Threads of this process named like the keep-awake spinner.
    #[cfg(target_os = "linux")]
    fn spinners() -> usize {
        std::fs::read_dir("/proc/self/task").map_or(0, |d| {
            d.filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
                .filter(|c| c.trim() == "dexhand-keep-aw")
                .count()
        })
    }

    #[test]
    fn a_request_is_granted_or_says_why_waits_reach_the_deadline_and_all_is_restored() {
        #[cfg(target_os = "linux")]
        let before = linux::Restore::save();
        let rt = RealtimeScheduling::request();
        let g = rt.grant.clone();
        assert_eq!(
            g.refused.is_empty(),
            g.fifo_priority.is_some() && g.cpu.is_some() && g.cpu_kept_awake && g.memory_locked,
            "{g:?}"
        );
        // FIFO or the niceness fallback, never both; the spinner only with FIFO
        assert!(!(g.fifo_priority.is_some() && g.niceness.is_some()));
        assert!(!g.cpu_kept_awake || g.fifo_priority.is_some());
        assert!(!g.describe().is_empty());
        #[cfg(target_os = "linux")]
        assert_eq!(spinners(), usize::from(g.cpu_kept_awake));
        // a wait longer than the wake margin (FIFO: sleeps, then spins) and a short one
        for ms in [3u64, 0] {
            let deadline = Instant::now() + Duration::from_millis(ms) + Duration::from_micros(50);
            rt.wait_until(deadline);
            assert!(Instant::now() >= deadline);
        }
        let g = rt.finish();
        if let Some(t) = g.steal_s {
            assert!((0.0..1.0).contains(&t), "{t}");
        }
        #[cfg(target_os = "linux")]
        {
            // the policy, niceness and affinity are back, and the spinner is gone
            let after = linux::Restore::save();
            assert_eq!(before.policy, after.policy);
            assert_eq!(before.niceness, after.niceness);
            assert_eq!(before.affinity, after.affinity);
            assert_eq!(spinners(), 0);
        }
    }
}
