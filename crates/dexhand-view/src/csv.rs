//! Reading the numeric CSV traces that dexhand writes (`dexhand_report::write_csv`): a header
//! of column names, then rows of numbers (`NaN` for a missing value).

use crate::ViewError;
use std::path::Path;

/// A numeric table: named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names, in file order.
    pub names: Vec<String>,
    /// `(columns x rows)`; non-finite entries are `NaN`.
    pub columns: Vec<Vec<f64>>,
}

impl Table {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.columns[k].as_slice())
    }
}

/// Parses CSV text (`file` names it in errors).
///
/// # Errors
/// [`ViewError::Trace`] for an empty file, a row with the wrong number of fields, or a field
/// that is not a number, with its line.
pub fn parse_table(text: &str, file: &Path) -> Result<Table, ViewError> {
    let err = |line: usize, message: String| ViewError::Trace {
        file: file.to_path_buf(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    let names: Vec<String> = match lines.next() {
        Some((_, h)) if !h.trim().is_empty() => {
            h.split(',').map(|s| s.trim().to_string()).collect()
        }
        _ => return Err(err(1, "no header line".into())),
    };
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (i, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != names.len() {
            return Err(err(
                i + 1,
                format!("{} fields, the header has {}", fields.len(), names.len()),
            ));
        }
        for (k, f) in fields.iter().enumerate() {
            let f = f.trim();
            let v: f64 = f.parse().map_err(|_| {
                err(
                    i + 1,
                    format!("`{f}` in column `{}` is not a number", names[k]),
                )
            })?;
            columns[k].push(if v.is_finite() { v } else { f64::NAN });
        }
    }
    Ok(Table { names, columns })
}

/// Reads and parses a CSV file.
///
/// # Errors
/// [`ViewError::MissingTrace`] when the file does not exist, [`ViewError::Io`], or what
/// [`parse_table`] finds.
pub fn read_table(path: &Path) -> Result<Table, ViewError> {
    if !path.is_file() {
        return Err(ViewError::MissingTrace {
            file: path.to_path_buf(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| ViewError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_table(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_numbers_and_nan_and_rejects_text() {
        let t = parse_table("t,y\n0,1.5\n0.5,NaN\n", Path::new("a.csv")).unwrap();
        assert_eq!(t.names, ["t", "y"]);
        assert_eq!(t.rows(), 2);
        assert_eq!(t.column("t").unwrap(), &[0.0, 0.5]);
        assert!(t.column("y").unwrap()[1].is_nan());
        let e = parse_table("t,y\n0,abc\n", Path::new("a.csv")).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        assert!(e.to_string().contains("abc"), "{e}");
        let e = parse_table("t,y\n0\n", Path::new("a.csv")).unwrap_err();
        assert!(e.to_string().contains("1 fields"), "{e}");
        assert!(parse_table("", Path::new("a.csv")).is_err());
    }
}
