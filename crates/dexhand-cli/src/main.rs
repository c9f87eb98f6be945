//! The `dexhand` command-line tool.
fn main() {}
