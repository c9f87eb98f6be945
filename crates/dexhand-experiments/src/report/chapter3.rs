//! Report files of the chapter3 runs.
