//! Report writers: the files, plots and Markdown sections that the experiments' runs produce
//! (the CLI calls these; the runners return typed results and write nothing).

pub mod chapter3;
pub mod chapter4;
pub mod closed_loop;
mod error;
mod markdown_table;
pub mod recording;

pub use error::{create_dir, WriteError};
pub use markdown_table::markdown_table;
