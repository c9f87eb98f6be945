//! Report files of the closed_loop runs.
