//! The library case runner: `dexhand-fuzz-case MODEL_SPEC` loads one model with
//! `dexhand::model::load_model`, checks it, and prints one JSON line (see
//! `dexhand_fuzz::child`). The fuzzer runs it as a child process, so that a stack overflow or
//! an abort is a finding.

fn main() -> std::process::ExitCode {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    dexhand_fuzz::child::main_with_args(&args)
}
