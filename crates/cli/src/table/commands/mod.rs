//! One page builder per command: `fn page(&Value, …) -> Page` from the command's JSON output.
pub mod bistability;
pub mod cycles;
pub mod hopf;
pub mod impact_cycles;
pub mod linear;
pub mod maps;
pub mod pipe;
pub mod report;
pub mod simulate;
pub mod sweep;
