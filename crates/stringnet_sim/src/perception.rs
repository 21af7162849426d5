//! What the defenders perceive of the attackers (paper §II, Assumption 1; noise in `docs/paper_map.md`).
//!
//! The defenders know the position `r_ai` and velocity `v_ai` of every attacker inside the sensing
//! zone `Z_d = { r : |r − r_c| ≤ ϱ_d }` (a ball; the paper centres it at `r_pa`, which we read as
//! the protected area's centre). Optionally each measurement carries independent Gaussian noise,
//! `r̃ = r + ε_r`, `ṽ = v + ε_v`, `ε_r ~ N(0, σ_r² I)`, `ε_v ~ N(0, σ_v² I)` with [CODE]'s
//! `σ_r = 0.3 m`, `σ_v = 0.12 m/s` by default. Membership of the zone is decided on the true
//! position (the sensor either sees an attacker or not). The noise comes from a ChaCha8 stream
//! seeded from the scenario seed (stream [`PERCEPTION_STREAM`]), so runs are reproducible.
//!
//! From the measurements the defenders estimate the swarm: centre of mass `r_ac = mean r̃`, its
//! velocity `v_ac = mean ṽ`, and the spread `max |r̃ − r_ac|`.
//!
//! # References
//! - Zhang, Chipade, Panagou, ACC 2021, §II, Assumption 1 (defenders' sensing zone).
//! - The authors' MATLAB code `mainHerd.m` (measurement noise 0.3 m / 0.12 m/s), `docs/paper_map.md`

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use stringnet_math::Vec3;
use stringnet_math::param::{ParamError, non_negative, positive};

/// ChaCha8 stream used for measurement noise (other consumers of the scenario seed use other
/// streams, so adding one never changes the others' numbers).
pub const PERCEPTION_STREAM: u64 = 0x7065_7263_6570_7431;

/// Gaussian measurement noise of the defenders' sensing (`[defenders.noise]` in a scenario).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeasurementNoise {
    /// Standard deviation σ_r of each position component [m]; ≥ 0. Default 0.3.
    pub position_std_m: f64,
    /// Standard deviation σ_v of each velocity component [m/s]; ≥ 0. Default 0.12.
    pub velocity_std_mps: f64,
}

impl Default for MeasurementNoise {
    fn default() -> Self {
        Self { position_std_m: 0.3, velocity_std_mps: 0.12 }
    }
}

impl MeasurementNoise {
    /// Validate; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        non_negative("position_std_m", self.position_std_m)?;
        non_negative("velocity_std_mps", self.velocity_std_mps)?;
        Ok(())
    }
}

/// The defenders' sensing zone: a ball (validated radius `> 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensingZone {
    centre_m: Vec3,
    radius_m: f64,
}

impl SensingZone {
    /// A zone of radius `radius_m` (ϱ_d, finite and `> 0`; the error names `sensing_radius_m`)
    /// around `centre_m` [m; world].
    pub fn new(centre_m: Vec3, radius_m: f64) -> Result<Self, ParamError> {
        Ok(Self { centre_m, radius_m: positive("sensing_radius_m", radius_m)? })
    }

    /// Whether `position_m` is inside the zone (boundary included).
    pub fn contains(&self, position_m: Vec3) -> bool {
        position_m.distance_squared(self.centre_m) <= self.radius_m * self.radius_m
    }
}

/// One perceived attacker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensedAttacker {
    /// Attacker index.
    pub id: usize,
    /// Measured position [m; world].
    pub position_m: Vec3,
    /// Measured velocity [m/s; world].
    pub velocity_mps: Vec3,
}

/// The defenders' estimate of the swarm from the perceived attackers.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SwarmEstimate {
    /// Centre of mass `r_ac` [m; world].
    pub centre_m: Vec3,
    /// Mean velocity `v_ac` [m/s; world].
    pub velocity_mps: Vec3,
    /// How many attackers were perceived.
    pub count: usize,
}

/// The defenders' sensor: zone, optional noise, and its random stream.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Perception {
    zone: SensingZone,
    noise: Option<MeasurementNoise>,
    rng: ChaCha8Rng,
}

impl Perception {
    /// A sensor for `zone`, with `noise` (validated first; `None` = exact measurements), drawing
    /// from ChaCha8 seeded with the scenario `seed` on stream [`PERCEPTION_STREAM`].
    pub fn new(zone: SensingZone, noise: Option<MeasurementNoise>, seed: u64) -> Result<Self, ParamError> {
        if let Some(n) = &noise {
            n.check()?;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(PERCEPTION_STREAM);
        Ok(Self { zone, noise, rng })
    }

    /// The sensing zone.
    pub fn zone(&self) -> &SensingZone {
        &self.zone
    }

    /// Measure the attackers inside the zone (in index order) into `out` (cleared first). With
    /// noise, six normal draws per perceived attacker, in index order.
    pub fn sense(&mut self, positions_m: &[Vec3], velocities_mps: &[Vec3], out: &mut Vec<SensedAttacker>) {
        out.clear();
        for (id, (r, v)) in positions_m.iter().zip(velocities_mps).enumerate() {
            if !self.zone.contains(*r) {
                continue;
            }
            let (mut position_m, mut velocity_mps) = (*r, *v);
            if let Some(n) = self.noise {
                position_m += n.position_std_m * self.normal_vec();
                velocity_mps += n.velocity_std_mps * self.normal_vec();
            }
            out.push(SensedAttacker { id, position_m, velocity_mps });
        }
    }

    fn normal_vec(&mut self) -> Vec3 {
        let mut draw = || -> f64 { StandardNormal.sample(&mut self.rng) };
        Vec3::new(draw(), draw(), draw())
    }
}

/// Centre of mass and mean velocity of the perceived attackers; `None` when none is
/// perceived.
///
/// ```
/// use stringnet_math::Vec3;
/// use stringnet_sim::perception::{SensedAttacker, swarm_estimate};
/// let s = [
///     SensedAttacker { id: 0, position_m: Vec3::new(-1.0, 0.0, 0.0), velocity_mps: Vec3::X },
///     SensedAttacker { id: 3, position_m: Vec3::new(3.0, 0.0, 0.0), velocity_mps: Vec3::Y },
/// ];
/// let e = swarm_estimate(&s).unwrap();
/// assert_eq!((e.centre_m, e.velocity_mps, e.count), (Vec3::X, Vec3::new(0.5, 0.5, 0.0), 2));
/// assert!(swarm_estimate(&[]).is_none());
/// ```
pub fn swarm_estimate(sensed: &[SensedAttacker]) -> Option<SwarmEstimate> {
    if sensed.is_empty() {
        return None;
    }
    let n = sensed.len() as f64;
    let centre_m = sensed.iter().map(|s| s.position_m).sum::<Vec3>() / n;
    let velocity_mps = sensed.iter().map(|s| s.velocity_mps).sum::<Vec3>() / n;
    Some(SwarmEstimate { centre_m, velocity_mps, count: sensed.len() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swarm() -> (Vec<Vec3>, Vec<Vec3>) {
        let r =
            vec![Vec3::new(-450.0, 100.0, 150.0), Vec3::new(5000.0, 0.0, 0.0), Vec3::new(10.0, 20.0, 30.0)];
        let v = vec![Vec3::X, Vec3::Y, Vec3::Z];
        (r, v)
    }

    #[test]
    fn only_attackers_inside_the_zone_are_seen_exactly_without_noise() {
        let (r, v) = swarm();
        let mut p = Perception::new(SensingZone::new(Vec3::ZERO, 1000.0).unwrap(), None, 7).unwrap();
        let mut out = Vec::new();
        p.sense(&r, &v, &mut out);
        assert_eq!(out.iter().map(|s| s.id).collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(out[1].position_m, r[2]);
        assert_eq!(out[1].velocity_mps, v[2]);
    }

    #[test]
    fn noise_is_deterministic_for_a_seed_and_has_the_configured_spread() {
        let (r, v) = swarm();
        let zone = SensingZone::new(Vec3::ZERO, 1000.0).unwrap();
        let noise = Some(MeasurementNoise::default());
        let mut a = Perception::new(zone, noise, 42).unwrap();
        let mut b = Perception::new(zone, noise, 42).unwrap();
        let mut c = Perception::new(zone, noise, 43).unwrap();
        let (mut oa, mut ob, mut oc) = (Vec::new(), Vec::new(), Vec::new());
        let (mut sum_r2, mut sum_v2, mut n) = (0.0, 0.0, 0);
        for _ in 0..5000 {
            a.sense(&r, &v, &mut oa);
            b.sense(&r, &v, &mut ob);
            c.sense(&r, &v, &mut oc);
            assert_eq!(oa, ob);
            assert_ne!(oa, oc);
            for s in &oa {
                sum_r2 += (s.position_m - r[s.id]).length_squared();
                sum_v2 += (s.velocity_mps - v[s.id]).length_squared();
                n += 3;
            }
        }
        let (std_r, std_v) = ((sum_r2 / n as f64).sqrt(), (sum_v2 / n as f64).sqrt());
        assert!((std_r - 0.3).abs() < 0.01, "{std_r}");
        assert!((std_v - 0.12).abs() < 0.004, "{std_v}");
    }

    #[test]
    fn bad_parameters_are_rejected_naming_the_field() {
        assert_eq!(SensingZone::new(Vec3::ZERO, 0.0).unwrap_err().field, "sensing_radius_m");
        assert!(SensingZone::new(Vec3::ZERO, f64::INFINITY).is_err());
        let zone = SensingZone::new(Vec3::ZERO, 1.0).unwrap();
        let bad = MeasurementNoise { position_std_m: -0.3, ..MeasurementNoise::default() };
        assert_eq!(Perception::new(zone, Some(bad), 1).unwrap_err().field, "position_std_m");
        let e = toml::from_str::<MeasurementNoise>("position_std = 1.0").unwrap_err();
        assert!(e.to_string().contains("position_std"));
    }
}
