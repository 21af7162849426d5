//! The one place math types come from: `f64` vectors and quaternions (glam, the version
//! parry3d-f64 is built on).

/// A 3-vector of `f64` (positions in m, velocities in m/s, accelerations in m/s², …; the frame is
/// named by the variable).
pub type Vec3 = glam::DVec3;
/// A unit quaternion of `f64`, Hamilton convention; `world_from_body` unless named otherwise.
pub type Quat = glam::DQuat;
/// A 3×3 matrix of `f64`.
pub type Mat3 = glam::DMat3;
