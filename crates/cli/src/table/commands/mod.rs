//! One page builder per command: `fn page(&Value, …) -> Page` from the command's JSON output.
pub mod bistability;
pub mod cycles;
pub mod hopf;
pub mod impact_cycles;
pub mod report;
pub mod sweep;
