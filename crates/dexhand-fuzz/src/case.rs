//! One fuzz case: the files of an input, and how dexhand is run on them.

use std::ffi::OsString;
use std::path::Path;

/// The input formats the fuzzer attacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Format {
    /// URDF model files, loaded by `dexhand::model::load_model`.
    Urdf,
    /// MuJoCo MJCF model files (and their includes), loaded by `load_model`.
    Mjcf,
    /// DH table files (TOML), loaded by `load_model` with a table selector.
    Dh,
    /// JSONL IK problem files, solved by `dexhand ik --batch`.
    Jsonl,
    /// CSV matrices, decomposed by `dexhand svd --matrix`.
    Csv,
    /// Command-line values: `fk --q`, `ik --targets/--q0/--k`, `problems --count`, `svd --k`.
    Args,
}

impl Format {
    /// Every format, in the order `--format all` runs them.
    pub const ALL: [Format; 6] = [
        Format::Urdf,
        Format::Mjcf,
        Format::Dh,
        Format::Jsonl,
        Format::Csv,
        Format::Args,
    ];

    /// The name on the command line and in finding folders.
    pub fn name(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "mjcf",
            Format::Dh => "dh",
            Format::Jsonl => "jsonl",
            Format::Csv => "csv",
            Format::Args => "args",
        }
    }

    /// Parses a name of [`Format::name`].
    pub fn parse(name: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The file extension of the main input (`args` cases write a small CSV).
    pub fn extension(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "xml",
            Format::Dh => "toml",
            Format::Jsonl => "jsonl",
            Format::Csv | Format::Args => "csv",
        }
    }

    /// Whether the case runs in the library case runner (else the `dexhand` binary).
    pub fn is_library(self) -> bool {
        matches!(self, Format::Urdf | Format::Mjcf | Format::Dh)
    }
}

/// The stem of every main input file: distinctive, so an error message that names the file
/// can be told from one that does not.
pub const MAIN_STEM: &str = "fzcase";

/// How a case is run.
#[derive(Debug, Clone, PartialEq)]
pub enum Run {
    /// Load the model `MAIN{suffix}` (a `load_model` specification: `suffix` is empty or a
    /// `#selector`) in the case runner, then check it.
    Load {
        /// Appended to the main file's path.
        suffix: String,
    },
    /// Run the `dexhand` binary; `{main}` in an argument is replaced by the main file's path,
    /// `{dir}` by the case folder.
    Cli {
        /// The arguments (bytes, so that non-UTF-8 values can be passed).
        args: Vec<OsString>,
        /// What stdout holds on success.
        output: CliOutput,
    },
}

/// The shape of a successful `dexhand` run's stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CliOutput {
    /// One JSON document (`--json`).
    Json,
    /// One JSON document per line (`ik --batch`, `problems`).
    JsonLines,
    /// Free text (no structure is checked beyond the absence of NaN/inf).
    Text,
}

/// One input and how to run it.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The format attacked.
    pub format: Format,
    /// The files of the case folder, `(relative name, content)`; the first is the main input
    /// (absent for `args` cases that need no file).
    pub files: Vec<(String, Vec<u8>)>,
    /// How dexhand is run.
    pub run: Run,
    /// How the case was made (base and mutations), for reports.
    pub origin: String,
}

impl Case {
    /// The main file's name (`fzcase.EXT`).
    pub fn main_name(format: Format) -> String {
        format!("{MAIN_STEM}.{}", format.extension())
    }

    /// The main input's content (empty if the case has no file).
    pub fn main(&self) -> &[u8] {
        self.files.first().map(|f| f.1.as_slice()).unwrap_or(&[])
    }

    /// Writes the files into `dir` (which exists and is empty).
    ///
    /// # Errors
    /// An I/O error of the file system.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        for (name, content) in &self.files {
            let path = dir.join(name);
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::write(path, content)?;
        }
        Ok(())
    }

    /// The arguments of a CLI case with `{main}` and `{dir}` filled in, or `None` for a library
    /// case.
    pub fn cli_args(&self, dir: &Path) -> Option<Vec<OsString>> {
        let Run::Cli { args, .. } = &self.run else {
            return None;
        };
        let main = self
            .files
            .first()
            .map(|f| dir.join(&f.0))
            .unwrap_or_else(|| dir.to_path_buf());
        Some(
            args.iter()
                .map(|a| substitute(a, "{main}", main.as_os_str()))
                .map(|a| substitute(&a, "{dir}", dir.as_os_str()))
                .collect(),
        )
    }

    /// The `load_model` specification of a library case in `dir`.
    pub fn load_spec(&self, dir: &Path) -> Option<OsString> {
        let Run::Load { suffix } = &self.run else {
            return None;
        };
        let mut spec = dir.join(&self.files.first()?.0).into_os_string();
        spec.push(suffix);
        Some(spec)
    }
}

/// `text` with every `pattern` replaced by `with`, on bytes.
fn substitute(text: &OsString, pattern: &str, with: &std::ffi::OsStr) -> OsString {
    use std::os::unix::ffi::{OsStrExt, OsStringExt};
    let bytes = text.as_bytes();
    let pat = pattern.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i..].starts_with(pat) {
            out.extend_from_slice(with.as_bytes());
            i += pat.len();
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    OsString::from_vec(out)
}
