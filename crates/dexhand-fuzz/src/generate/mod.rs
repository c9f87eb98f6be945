//! Generated inputs: random valid models and the large structures grafted onto them
//! ([`models`]), and the CLI's JSONL problems, CSV matrices and flag values ([`cli`]).

pub mod cli;
pub mod models;
