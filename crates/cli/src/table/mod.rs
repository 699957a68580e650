//! The designed default output (`--format table`): per command, a summary of what was computed
//! and its special points, then representative rows of the result with units, then the files
//! written. Each command's page is built from the same JSON value that `--format json` prints,
//! so the table names exactly what the JSON holds.

pub mod branch;
pub mod commands;
pub mod json;
pub mod number;
pub mod page;
pub mod ranges;
pub mod rows;

pub use number::{num, num_or_dash};
pub use page::{Page, Rows};
