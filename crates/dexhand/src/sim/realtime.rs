//! Real-time scheduling of a paced run (`--realtime`): what a control loop on a stock Linux
//! kernel can ask for, and what it was granted.
//!
//! A 1 kHz loop under the default time-sharing policy is descheduled now and then for one to
//! several milliseconds on a busy machine. [`RealtimeScheduling::request`] gives the loop
//! thread the strongest time-sharing weight (`nice -20`: a nice-0 task sharing its core then
//! gets about 1 % of it) and locks the memory mapped so far (`mlockall(MCL_CURRENT)`: the
//! loop's buffers are allocated before it starts, so it takes no page fault on them; not
//! `MCL_FUTURE`, under which a later allocation beyond `RLIMIT_MEMLOCK` would fail), records
//! what the kernel granted, and restores the previous niceness when the run ends. Without
//! the privilege (`CAP_SYS_NICE`, `CAP_IPC_LOCK`, or the rlimits) the run goes on and says so.
//!
//! **Why not `SCHED_FIFO` (decision, measured).** The pacing spins until each release
//! ([`wait_until`]): on this project's VMs a sleep until shortly before the release woke up
//! to ~2.5 ms late (an idle virtual CPU is slow to wake), so the loop never sleeps. A
//! `SCHED_FIFO` thread that never sleeps runs into the kernel's real-time throttling (by
//! default 50 ms of every second are kept for time-shared tasks). Measured here on
//! 2026-12-15, 10 s runs while another process kept one core busy: 500+ missed deadlines with
//! `SCHED_FIFO` and a spin (the throttle's 40-58 ms stalls), 5-23 with `SCHED_FIFO` and a
//! sleep, 1-267 spinning under time-sharing; on the otherwise idle machine, spinning at
//! nice -20, 9 of 15 runs missed none and 6 missed 1-7 (stalls of the machine of 1-2.7 ms). A
//! raised niceness keeps the spin and is never throttled.

use serde::Serialize;
use std::time::Instant;

/// Niceness asked for the loop thread (the strongest time-sharing weight).
pub const NICENESS: i32 = -20;

/// What a paced run was granted.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealtimeGrant {
    /// The niceness the loop thread ran at (`None`: unchanged).
    pub niceness: Option<i32>,
    /// The process memory was locked (`mlockall`).
    pub memory_locked: bool,
    /// Why a request was refused (the OS error), empty if everything was granted.
    pub refused: String,
    /// Time the hypervisor ran other guests instead of this machine's CPUs while the run
    /// was paced (Linux "steal" in `/proc/stat`, summed over the CPUs), s; `None` where the
    /// kernel does not report it. A stall that no scheduling inside the machine can avoid.
    pub steal_s: Option<f64>,
}

impl RealtimeGrant {
    /// One line for a terminal summary.
    pub fn describe(&self) -> String {
        let sched = match self.niceness {
            Some(p) => format!("nice {p}"),
            None => "default niceness".to_string(),
        };
        let mem = if self.memory_locked {
            ", memory locked"
        } else {
            ", memory not locked"
        };
        let steal = self.steal_s.map_or(String::new(), |t| {
            format!(", hypervisor steal {:.0} ms", t * 1e3)
        });
        if self.refused.is_empty() {
            format!("{sched}{mem}{steal}")
        } else {
            format!("{sched}{mem}{steal} ({})", self.refused)
        }
    }
}

/// Real-time scheduling held for the calling thread while this value lives.
#[derive(Debug)]
pub struct RealtimeScheduling {
    /// What was granted.
    pub grant: RealtimeGrant,
    #[cfg(target_os = "linux")]
    previous: Option<libc::c_int>,
    steal_at_start: Option<u64>,
}

impl RealtimeScheduling {
    /// Asks for [`NICENESS`] for the calling thread and for locked memory; never fails (a
    /// refusal is recorded in [`RealtimeGrant::refused`]).
    pub fn request() -> Self {
        #[cfg(target_os = "linux")]
        {
            let mut refused = Vec::new();
            // SAFETY: plain syscalls on the calling thread with valid arguments (on Linux
            // PRIO_PROCESS with a thread id sets that thread's niceness)
            let (previous, nice) = unsafe {
                let tid = libc::gettid() as libc::id_t;
                *libc::__errno_location() = 0;
                let before = libc::getpriority(libc::PRIO_PROCESS, tid);
                let read_ok = *libc::__errno_location() == 0;
                if libc::setpriority(libc::PRIO_PROCESS, tid, NICENESS) == 0 {
                    (read_ok.then_some(before), Some(NICENESS))
                } else {
                    refused.push(format!(
                        "nice {NICENESS}: {}",
                        std::io::Error::last_os_error()
                    ));
                    (None, None)
                }
            };
            // SAFETY: mlockall takes flags only
            let locked = unsafe { libc::mlockall(libc::MCL_CURRENT) } == 0;
            if !locked {
                refused.push(format!("mlockall: {}", std::io::Error::last_os_error()));
            }
            Self {
                grant: RealtimeGrant {
                    niceness: nice,
                    memory_locked: locked,
                    refused: refused.join("; "),
                    steal_s: None,
                },
                previous,
                steal_at_start: steal_ticks(),
            }
        }
        #[cfg(not(target_os = "linux"))]
        {
            Self {
                grant: RealtimeGrant {
                    niceness: None,
                    memory_locked: false,
                    refused: "real-time scheduling is only requested on Linux".into(),
                    steal_s: None,
                },
                steal_at_start: None,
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

    /// Spins until `deadline` (module doc).
    pub fn wait_until(&self, deadline: Instant) {
        wait_until(deadline);
    }
}

impl Drop for RealtimeScheduling {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        {
            // SAFETY: restores the niceness read in `request`; munlockall takes no arguments
            unsafe {
                if let Some(nice) = self.previous {
                    libc::setpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t, nice);
                }
                if self.grant.memory_locked {
                    libc::munlockall();
                }
            }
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

    #[test]
    fn a_request_is_granted_or_says_why_and_waits_reach_the_deadline() {
        #[cfg(target_os = "linux")]
        // SAFETY: reads the calling thread's niceness
        let before = unsafe { libc::getpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t) };
        let rt = RealtimeScheduling::request();
        let g = &rt.grant;
        assert_eq!(
            g.niceness.is_some() && g.memory_locked,
            g.refused.is_empty(),
            "{g:?}"
        );
        assert!(!g.describe().is_empty());
        let deadline = Instant::now() + std::time::Duration::from_millis(2);
        rt.wait_until(deadline);
        assert!(Instant::now() >= deadline);
        let g = rt.finish();
        if let Some(t) = g.steal_s {
            assert!((0.0..1.0).contains(&t), "{t}");
        }
        // the previous niceness is back
        #[cfg(target_os = "linux")]
        // SAFETY: reads the calling thread's niceness
        assert_eq!(
            unsafe { libc::getpriority(libc::PRIO_PROCESS, libc::gettid() as libc::id_t) },
            before
        );
    }
}
