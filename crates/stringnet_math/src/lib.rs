//! Pure math of 3D-StringNet herding (Zhang, Chipade, Panagou, ACC 2021).
//!
//! No I/O, no clock, no global random state: every function here is a pure function of its
//! arguments (random searches take an explicit seed). Simulation state lives in `stringnet_sim`.

pub mod allocation;
pub mod assignment;
pub mod attitude;
pub mod avoidance;
pub mod clusters;
pub mod dominance;
pub mod dynamics;
pub mod enclosing_ball;
pub mod formation;
pub mod gathering;
pub mod geometry;
pub mod herding_path;
pub mod math;
pub mod mesh;
pub mod min_defenders;
#[cfg(feature = "miqp")]
pub mod miqp;
pub mod pair_list;
pub mod param;
pub mod spatial_grid;
#[cfg(test)]
mod test_support;
pub mod thomson;
pub mod time_optimal;

pub use math::{Mat3, Quat, Vec3};
pub use param::ParamError;
