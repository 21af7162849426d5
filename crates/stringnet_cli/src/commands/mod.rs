//! One module per subcommand, each a `run(&Args)` that tests can call headless.

pub mod dominance;
pub mod figures;
pub mod formation;
pub mod min_defenders;
pub mod resume;
pub mod run;
pub mod table;
