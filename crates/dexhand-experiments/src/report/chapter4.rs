//! Report files of the chapter4 runs.
