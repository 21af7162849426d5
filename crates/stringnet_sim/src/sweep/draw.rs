//! An episode's seed and its drawn scenario.
//!
//! The swarm is moved rigidly (translated, its offsets kept up to the spread scale) so that its
//! centre lies at the drawn distance from `P`'s centre along the drawn direction. The episode's
//! scenario seed is the episode seed, so the defenders' measurement noise differs per episode.
//! The draws are taken in a fixed order (direction, distance, spread, team size, jitter, model,
//! noise, faults), each only when its section is declared, so adding a section to a sweep file
//! leaves the earlier draws of every episode unchanged.

use super::spec::{DirectionDist, DistanceDist, FaultDist, SweepSpec};
use crate::perception::MeasurementNoise;
use crate::scenario::{FaultConfig, ScenarioConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stringnet_math::Vec3;

/// ChaCha8 stream of an episode's draws (the scenario's own consumers use other streams).
pub const SWEEP_STREAM: u64 = 0x7377_6565_7064_7277;

/// The SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective mix of 64 bits.
///
/// ```
/// use stringnet_sim::sweep::draw::splitmix64;
/// assert_eq!(splitmix64(0), 0);
/// assert_eq!(splitmix64(0x9e37_79b9_7f4a_7c15), 0xe220_a839_7b1d_cdaf);
/// ```
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of episode `index` of a sweep: the `index + 1`-th output of SplitMix64 started at
/// `sweep_seed`. Depends only on (sweep seed, index), never on threads or shards.
///
/// ```
/// use stringnet_sim::sweep::episode_seed;
/// assert_eq!(episode_seed(0, 0), 0xe220_a839_7b1d_cdaf);
/// assert_ne!(episode_seed(1, 0), episode_seed(0, 1));
/// ```
pub fn episode_seed(sweep_seed: u64, index: u64) -> u64 {
    splitmix64(sweep_seed.wrapping_add(index.wrapping_add(1).wrapping_mul(0x9e37_79b9_7f4a_7c15)))
}

/// What was drawn for an episode (the `results.csv` input columns).
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnInputs {
    /// Polar angle of the start direction from `P`, from +z [deg].
    pub direction_theta_deg: f64,
    /// Azimuth of the start direction, atan2(y, x) [deg].
    pub direction_phi_deg: f64,
    /// Distance of the swarm centre from `P`'s centre [m].
    pub start_distance_m: f64,
    /// That distance over the scenario's own start distance.
    pub distance_scale: f64,
    /// Scale of the attackers' offsets from their centre.
    pub spread_scale: f64,
    /// Half width of the defenders' jitter [m].
    pub defender_jitter_m: f64,
    /// Team size N_d.
    pub n_defenders: usize,
    /// The attacker model's `kind`.
    pub attacker_model: String,
    /// Its index in `[attackers] models` (`None` keeps the scenario's model): tells parameter
    /// variants of one kind apart.
    pub attacker_model_index: Option<usize>,
    /// σ_r of the measurement noise [m] (0 without noise).
    pub noise_position_std_m: f64,
    /// σ_v of the measurement noise [m/s] (0 without noise).
    pub noise_velocity_std_mps: f64,
    /// The episode's defender losses (drawn, or the scenario's own), by time.
    pub faults: Vec<FaultConfig>,
}

fn uniform(rng: &mut ChaCha8Rng, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo { rng.random_range(lo..=hi) } else { lo }
}

fn unit_vector(rng: &mut ChaCha8Rng, cos_min: f64, axis: Vec3) -> Vec3 {
    // Uniform on the cap {u · axis ≥ cos_min}: cos θ uniform in [cos_min, 1] (Archimedes).
    let cos_t = uniform(rng, [cos_min, 1.0]);
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = rng.random_range(0.0..std::f64::consts::TAU);
    let (b1, b2) = axis.any_orthonormal_pair();
    axis * cos_t + (b1 * phi.cos() + b2 * phi.sin()) * sin_t
}

/// `dist.count` distinct defenders of `n_defenders`, chosen uniformly (a partial Fisher–Yates
/// shuffle), each lost at a time uniform in `dist.at_s`; sorted by time, then defender.
fn draw_faults(rng: &mut ChaCha8Rng, dist: &FaultDist, n_defenders: usize) -> Vec<FaultConfig> {
    let [lo, hi] = dist.count;
    let count = rng.random_range(lo..=hi.max(lo)).min(n_defenders);
    let mut order: Vec<usize> = (0..n_defenders).collect();
    let mut faults: Vec<FaultConfig> = (0..count)
        .map(|i| {
            order.swap(i, rng.random_range(i..n_defenders));
            FaultConfig { defender: order[i], at_s: uniform(rng, dist.at_s) }
        })
        .collect();
    faults.sort_by(|a, b| a.at_s.total_cmp(&b.at_s).then(a.defender.cmp(&b.defender)));
    faults
}

/// The scenario of episode `seed` (from [`episode_seed`]) and what was drawn. The result is not
/// validated: the caller validates it like any scenario.
pub fn draw_episode(base: &ScenarioConfig, spec: &SweepSpec, seed: u64) -> (ScenarioConfig, DrawnInputs) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(SWEEP_STREAM);
    let mut config = base.clone();
    config.seed = seed;

    let p = Vec3::from_array(base.protected_area.centre_m);
    let starts: Vec<Vec3> = base.attackers.positions_m.iter().map(|a| Vec3::from_array(*a)).collect();
    let centre = starts.iter().copied().sum::<Vec3>() / starts.len().max(1) as f64;
    let own_distance_m = centre.distance(p);
    let own_direction = (centre - p).try_normalize().unwrap_or(Vec3::X);

    let direction = match &spec.direction {
        DirectionDist::Sphere => unit_vector(&mut rng, -1.0, Vec3::Z),
        DirectionDist::Cone { axis, half_angle_rad } => {
            unit_vector(&mut rng, half_angle_rad.cos(), axis.unwrap_or(own_direction))
        }
    };
    let start_distance_m = match spec.distance {
        DistanceDist::Scale(range) => uniform(&mut rng, range) * own_distance_m,
        DistanceDist::Range(range) => uniform(&mut rng, range),
    };
    let spread_scale = uniform(&mut rng, spec.spread_scale);
    let new_centre = p + direction * start_distance_m;
    config.attackers.positions_m =
        starts.iter().map(|a| (new_centre + (*a - centre) * spread_scale).to_array()).collect();

    let n_defenders = match spec.defender_count {
        Some([lo, hi]) => rng.random_range(lo..=hi),
        None => base.defenders.positions_m.len(),
    };
    let j = spec.defender_jitter_m;
    config.defenders.positions_m = base.defenders.positions_m
        [..n_defenders.min(base.defenders.positions_m.len())]
        .iter()
        .map(|d| {
            let offset =
                Vec3::new(uniform(&mut rng, [-j, j]), uniform(&mut rng, [-j, j]), uniform(&mut rng, [-j, j]));
            (Vec3::from_array(*d) + offset).to_array()
        })
        .collect();

    let attacker_model_index = (!spec.attacker_models.is_empty()).then(|| {
        let k = rng.random_range(0..spec.attacker_models.len());
        config.attackers.model = spec.attacker_models[k].clone();
        k
    });
    if let Some(n) = &spec.noise {
        config.defenders.noise = Some(MeasurementNoise {
            position_std_m: uniform(&mut rng, n.position_std_m),
            velocity_std_mps: uniform(&mut rng, n.velocity_std_mps),
        });
    }
    if let Some(dist) = &spec.faults {
        config.faults = draw_faults(&mut rng, dist, config.defenders.positions_m.len());
    }

    let (theta, phi) = stringnet_math::dominance::direction_angles_rad(direction);
    let noise =
        config.defenders.noise.unwrap_or(MeasurementNoise { position_std_m: 0.0, velocity_std_mps: 0.0 });
    let inputs = DrawnInputs {
        direction_theta_deg: theta.to_degrees(),
        direction_phi_deg: phi.to_degrees(),
        start_distance_m,
        distance_scale: start_distance_m / own_distance_m,
        spread_scale,
        defender_jitter_m: j,
        n_defenders: config.defenders.positions_m.len(),
        attacker_model: model_kind(&config.attackers.model),
        attacker_model_index,
        noise_position_std_m: noise.position_std_m,
        noise_velocity_std_mps: noise.velocity_std_mps,
        faults: config.faults.clone(),
    };
    (config, inputs)
}

/// The model's `kind` as written in the scenario.
fn model_kind(model: &crate::attackers::AttackerModel) -> String {
    toml::Value::try_from(model)
        .ok()
        .and_then(|v| v.get("kind").and_then(|k| k.as_str().map(str::to_owned)))
        .unwrap_or_else(|| String::from("unknown"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn base() -> ScenarioConfig {
        Scenario::default_embedded().map(|s| s.config).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn the_default_draw_moves_the_swarm_rigidly_within_the_distance_range() {
        let base = base();
        let p = Vec3::from_array(base.protected_area.centre_m);
        let own: Vec<Vec3> = base.attackers.positions_m.iter().map(|a| Vec3::from_array(*a)).collect();
        let own_centre = own.iter().copied().sum::<Vec3>() / own.len() as f64;
        for index in 0..50 {
            let (config, inputs) = draw_episode(&base, &SweepSpec::default(), episode_seed(7, index));
            let moved: Vec<Vec3> =
                config.attackers.positions_m.iter().map(|a| Vec3::from_array(*a)).collect();
            let centre = moved.iter().copied().sum::<Vec3>() / moved.len() as f64;
            assert!((centre.distance(p) - inputs.start_distance_m).abs() < 1e-9);
            assert!((0.7..=1.3).contains(&inputs.distance_scale), "{}", inputs.distance_scale);
            assert!((inputs.start_distance_m - inputs.distance_scale * own_centre.distance(p)).abs() < 1e-9);
            for (a, b) in moved.iter().zip(&own) {
                assert!(((*a - centre) - (*b - own_centre)).length() < 1e-9, "not rigid");
            }
            assert_eq!(config.defenders.positions_m, base.defenders.positions_m);
            assert_eq!(config.seed, episode_seed(7, index));
        }
    }

    #[test]
    fn a_cone_keeps_every_direction_within_its_half_angle() {
        let spec = SweepSpec {
            direction: DirectionDist::Cone { axis: Some(Vec3::Z), half_angle_rad: 20f64.to_radians() },
            ..SweepSpec::default()
        };
        for index in 0..100 {
            let (_, inputs) = draw_episode(&base(), &spec, episode_seed(3, index));
            assert!(inputs.direction_theta_deg <= 20.0 + 1e-9, "{}", inputs.direction_theta_deg);
        }
    }

    #[test]
    fn the_same_seed_draws_the_same_episode_and_seeds_differ_per_index() {
        let spec =
            SweepSpec { defender_jitter_m: 2.0, defender_count: Some([18, 20]), ..SweepSpec::default() };
        let a = draw_episode(&base(), &spec, episode_seed(1, 5));
        let b = draw_episode(&base(), &spec, episode_seed(1, 5));
        assert_eq!(a, b);
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|i| episode_seed(1, i)).collect();
        assert_eq!(seeds.len(), 1000);
    }

    #[test]
    fn faults_are_distinct_defenders_of_the_team_in_range_and_leave_earlier_draws_alone() {
        let base = base();
        let plain = SweepSpec { defender_count: Some([18, 20]), ..SweepSpec::default() };
        let spec =
            SweepSpec { faults: Some(FaultDist { count: [0, 3], at_s: [20.0, 60.0] }), ..plain.clone() };
        let mut counts = [0usize; 4];
        let mut lost = std::collections::BTreeSet::new();
        for index in 0..400 {
            let seed = episode_seed(9, index);
            let (config, inputs) = draw_episode(&base, &spec, seed);
            let (plain_config, plain_inputs) = draw_episode(&base, &plain, seed);
            assert_eq!(config.faults, inputs.faults);
            assert_eq!(DrawnInputs { faults: Vec::new(), ..inputs.clone() }, plain_inputs);
            assert_eq!(ScenarioConfig { faults: Vec::new(), ..config.clone() }, plain_config);
            let n = config.defenders.positions_m.len();
            let defenders: std::collections::BTreeSet<usize> =
                config.faults.iter().map(|f| f.defender).collect();
            assert_eq!(defenders.len(), config.faults.len(), "not distinct: {:?}", config.faults);
            assert!(defenders.iter().all(|&d| d < n), "{:?} of {n}", config.faults);
            assert!(config.faults.iter().all(|f| (20.0..=60.0).contains(&f.at_s)));
            assert!(config.faults.windows(2).all(|w| w[0].at_s <= w[1].at_s), "not by time");
            assert!(config.clone().validate().is_ok(), "{:?}", config.faults);
            counts[config.faults.len()] += 1;
            lost.extend(defenders);
        }
        // Every count 0..=3 is drawn (≈ 100 each) and every defender index below 18 is lost once.
        assert!(counts.iter().all(|&c| c > 60), "{counts:?}");
        assert!((0..18).all(|d| lost.contains(&d)), "{lost:?}");
    }
}
