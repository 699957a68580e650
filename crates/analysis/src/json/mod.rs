//! The JSON records of the commands whose results are not serialised as they are: what
//! `prv … --format json` prints and what the Python package's `to_dict()` gives, built once here
//! so that the CLI and Python agree to the last bit (as [`crate::sweep_json`] and
//! [`crate::verdict::verdict_json`]).

mod frequencies;
mod pipe_hopf;

pub use frequencies::{frequencies_json, frequency_row_json};
pub use pipe_hopf::pipe_hopf_json;
