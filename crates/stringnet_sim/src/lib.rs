//! Stateful simulation of 3D-StringNet herding: the world, the step pipeline, the four phases,
//! controllers, attacker policies, scenarios and recorders.

pub mod agent;
pub mod attackers;
pub mod checkpoint;
pub mod defence;
pub mod derived;
pub mod fixed_decimal;
pub mod mission;
pub mod net_clearance;
pub mod net_contact;
pub mod outcome;
pub mod pairwise;
pub mod perception;
pub mod phases;
pub mod recorder;
pub mod sampling;
pub mod scenario;
pub mod scenario_error;
pub mod sweep;
pub mod team;
pub mod team_geometry;
pub mod tracking;
pub mod trajectory;
pub mod virtual_body;
pub mod world;
