//! Running one case in a child process, under a time limit and resource limits, so that a
//! stack overflow, an abort or a hang is a finding and not the end of the fuzzer.

use crate::case::Case;
use std::ffi::OsString;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The programs a case runs in.
#[derive(Debug, Clone)]
pub struct Tools {
    /// The library case runner: a program and its leading arguments, to which the
    /// `load_model` specification is appended (the `dexhand-fuzz-case` binary, or the fuzz
    /// example re-running itself with `--child`).
    pub case_runner: Vec<OsString>,
    /// The `dexhand` binary (`None`: CLI cases cannot run).
    pub dexhand: Option<PathBuf>,
}

impl Tools {
    /// The `dexhand` binary: `$DEXHAND_BIN`, else `dexhand` in the cargo profile folder of the
    /// running executable (`target/release/dexhand` beside `target/release/examples/fuzz` or
    /// `target/release/deps/TEST`), if it exists.
    pub fn find_dexhand() -> Option<PathBuf> {
        if let Some(p) = std::env::var_os("DEXHAND_BIN") {
            return Some(PathBuf::from(p));
        }
        let exe = std::env::current_exe().ok()?;
        exe.ancestors()
            .skip(1)
            .take(3)
            .map(|d| d.join("dexhand"))
            .find(|p| p.is_file())
    }
}

/// Limits of one child process.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Wall-clock time after which the child is killed (a hang).
    pub timeout: Duration,
    /// Address-space limit (bytes): an allocation beyond it fails, which Rust reports as an
    /// abort ("memory allocation of N bytes failed") instead of filling the machine.
    pub memory: u64,
    /// Largest file the child may write (bytes), stdout and stderr included.
    pub file_size: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            timeout: Duration::from_secs(10),
            memory: 2 << 30,
            file_size: 64 << 20,
        }
    }
}

/// How a child ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// It exited with this code.
    Code(i32),
    /// It was killed by this signal (not ours).
    Signal(i32),
    /// It ran past the time limit and was killed.
    Timeout,
}

/// What a child did.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// How it ended.
    pub exit: Exit,
    /// Its standard output (at most [`Limits::file_size`] bytes).
    pub stdout: Vec<u8>,
    /// Its standard error.
    pub stderr: Vec<u8>,
    /// Wall-clock seconds it ran.
    pub seconds: f64,
    /// The command line, for reports.
    pub command: String,
}

impl Outcome {
    /// stderr as text (lossy).
    pub fn stderr_text(&self) -> String {
        String::from_utf8_lossy(&self.stderr).into_owned()
    }

    /// stdout as text (lossy).
    pub fn stdout_text(&self) -> String {
        String::from_utf8_lossy(&self.stdout).into_owned()
    }
}

/// `setrlimit(resource, value)` for soft and hard limit (a macro: the resource's type differs
/// between C libraries).
macro_rules! set_limit {
    ($resource:expr, $value:expr) => {{
        let lim = libc::rlimit {
            rlim_cur: $value as libc::rlim_t,
            rlim_max: $value as libc::rlim_t,
        };
        libc::setrlimit($resource, &lim);
    }};
}

/// Writes `case` into the empty folder `dir` and runs it.
///
/// # Errors
/// An I/O error writing the case or starting the program (not an outcome of dexhand), or a
/// CLI case without a `dexhand` binary.
pub fn run_case(
    case: &Case,
    dir: &Path,
    tools: &Tools,
    limits: &Limits,
) -> std::io::Result<Outcome> {
    case.write(dir)?;
    let (program, args): (OsString, Vec<OsString>) = match case.load_spec(dir) {
        Some(spec) => {
            let mut args: Vec<OsString> = tools.case_runner[1..].to_vec();
            args.push(spec);
            (tools.case_runner[0].clone(), args)
        }
        None => {
            let dexhand = tools.dexhand.clone().ok_or_else(|| {
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no dexhand binary (set DEXHAND_BIN or build it: cargo build --release -p dexhand-cli)",
                )
            })?;
            let args = case.cli_args(dir).unwrap_or_default();
            (dexhand.into_os_string(), args)
        }
    };
    run_program(&program, &args, dir, limits)
}

/// Runs `program args` in `dir` under `limits`, stdout and stderr to files of `dir`.
///
/// # Errors
/// An I/O error starting the program or reading its output.
pub fn run_program(
    program: &OsString,
    args: &[OsString],
    dir: &Path,
    limits: &Limits,
) -> std::io::Result<Outcome> {
    let out_path = dir.join(".stdout");
    let err_path = dir.join(".stderr");
    let mut cmd = Command::new(program);
    cmd.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path)?)
        .stderr(std::fs::File::create(&err_path)?)
        // one thread and few malloc arenas: the address-space limit then bounds the heap,
        // and the fuzzer does not compete with itself for the cores
        .env("RAYON_NUM_THREADS", "1")
        .env("MALLOC_ARENA_MAX", "2")
        .env("RUST_BACKTRACE", "0")
        .env_remove("RUST_LOG");
    let (memory, file_size) = (limits.memory, limits.file_size);
    // SAFETY: only async-signal-safe calls (setrlimit) between fork and exec
    unsafe {
        cmd.pre_exec(move || {
            set_limit!(libc::RLIMIT_AS, memory);
            set_limit!(libc::RLIMIT_FSIZE, file_size);
            set_limit!(libc::RLIMIT_CORE, 0);
            Ok(())
        });
    }
    let command = std::iter::once(program)
        .chain(args)
        .map(|a| a.to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join(" ");
    let t0 = Instant::now();
    let mut child = cmd.spawn()?;
    let mut pause = Duration::from_micros(500);
    let exit = loop {
        if let Some(status) = child.try_wait()? {
            break match (status.code(), status.signal()) {
                (Some(c), _) => Exit::Code(c),
                (None, Some(s)) => Exit::Signal(s),
                (None, None) => Exit::Code(-1),
            };
        }
        if t0.elapsed() >= limits.timeout {
            // the child we started, by its handle
            let _ = child.kill();
            let _ = child.wait();
            break Exit::Timeout;
        }
        std::thread::sleep(pause);
        pause = (pause * 2).min(Duration::from_millis(20));
    };
    let seconds = t0.elapsed().as_secs_f64();
    Ok(Outcome {
        exit,
        stdout: std::fs::read(&out_path)?,
        stderr: std::fs::read(&err_path)?,
        seconds,
        command,
    })
}
