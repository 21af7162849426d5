//! One module per subcommand, each a `run(&Args)` that tests can call headless.

pub mod dominance;
pub mod figures;
pub mod formation;
pub mod merge;
pub mod min_defenders;
pub mod replay;
pub mod resume;
pub mod run;
pub mod sweep;
pub mod table;
