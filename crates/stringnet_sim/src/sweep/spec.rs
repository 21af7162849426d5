//! The sweep file: which distributions an episode's start is drawn from. Every section and key
//! is optional; an empty file (or none) is the default sweep: a uniformly random direction around
//! `P` and a distance uniform in [0.7, 1.3] × the scenario's own start distance.
//!
//! ```toml
//! [direction]
//! kind = "cone"              # "sphere" (default) or "cone"
//! axis = [-1.0, 0.2, 0.3]    # cone axis from P [world]; default the scenario's start direction
//! half_angle_deg = 30.0      # cone half angle, in (0, 180]
//! [distance]
//! scale = [0.7, 1.3]         # × the scenario's start distance (uniform); or
//! range_m = [300.0, 500.0]   # absolute distance of the swarm centre from P's centre [m]
//! [swarm]
//! spread_scale = [1.0, 1.0]  # × the attackers' offsets from their centre
//! [defenders]
//! jitter_m = 0.0             # each start moved by a uniform draw in [−j, j]³ [m]
//! count = [20, 20]           # team size: the first n of the scenario's defenders
//! [attackers]
//! models = [{ kind = "leader_follower" }, { kind = "straight_to_goal" }]  # uniform choice
//! [noise]                    # the defenders' measurement noise, each std uniform in its range
//! position_std_m = [0.0, 0.5]
//! velocity_std_mps = [0.0, 0.2]
//! [faults]                   # defenders lost: distinct, uniformly random among the team
//! count = [0, 2]             # how many (uniform whole number); default [1, 1]
//! at_s = [20.0, 150.0]       # each loss time [s], uniform; default [0, time.t_max_s]
//! ```
//!
//! The file is read into a `toml::Table` and walked by hand so that every error names the
//! file and the full dotted field (`distance.scale[1]`), like the scenario loader.

use crate::attackers::AttackerModel;
use crate::scenario::ScenarioConfig;
use serde::Deserialize;
use stringnet_math::Vec3;

/// Why a sweep file was rejected: one line naming the file and the dotted field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}: {field}: {message}")]
pub struct SweepError {
    /// The sweep file's path (or `<default>`).
    pub source_name: String,
    /// The dotted field, e.g. `distance.scale`.
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// Where the swarm's start direction from `P` is drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum DirectionDist {
    /// Uniform on the unit sphere.
    Sphere,
    /// Uniform on the spherical cap of `half_angle_rad` around `axis` (a unit vector; `None`
    /// means the scenario's own start direction).
    Cone {
        /// Cap axis [world], unit length.
        axis: Option<Vec3>,
        /// Half angle [rad], in (0, π].
        half_angle_rad: f64,
    },
}

/// How far from `P`'s centre the swarm centre starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistanceDist {
    /// Uniform in `[lo, hi]` × the scenario's own start distance.
    Scale([f64; 2]),
    /// Uniform in `[lo, hi]` metres.
    Range([f64; 2]),
}

/// The defenders' measurement noise: each standard deviation uniform in its range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseDist {
    /// σ_r range [m].
    pub position_std_m: [f64; 2],
    /// σ_v range [m/s].
    pub velocity_std_mps: [f64; 2],
}

/// Defender losses drawn per episode: `count` distinct defenders of the episode's team, chosen
/// uniformly, each lost at a time uniform in `at_s`; they replace the scenario's own `[[faults]]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultDist {
    /// How many defenders are lost, a whole number uniform in `[lo, hi]`.
    pub count: [usize; 2],
    /// Each loss time [s], uniform in `[lo, hi]`.
    pub at_s: [f64; 2],
}

/// A checked sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Start direction from `P`.
    pub direction: DirectionDist,
    /// Start distance.
    pub distance: DistanceDist,
    /// Scale of the attackers' offsets from their centre (uniform in the range).
    pub spread_scale: [f64; 2],
    /// Half width [m] of the uniform jitter of each defender start.
    pub defender_jitter_m: f64,
    /// Team size range (the first n of the scenario's defenders); `None` keeps them all.
    pub defender_count: Option<[usize; 2]>,
    /// Attacker models drawn uniformly; empty keeps the scenario's.
    pub attacker_models: Vec<AttackerModel>,
    /// Measurement noise; `None` keeps the scenario's.
    pub noise: Option<NoiseDist>,
    /// Defender losses; `None` keeps the scenario's own `[[faults]]`.
    pub faults: Option<FaultDist>,
}

impl Default for SweepSpec {
    fn default() -> Self {
        Self {
            direction: DirectionDist::Sphere,
            distance: DistanceDist::Scale([0.7, 1.3]),
            spread_scale: [1.0, 1.0],
            defender_jitter_m: 0.0,
            defender_count: None,
            attacker_models: Vec::new(),
            noise: None,
            faults: None,
        }
    }
}

/// Reads sections and keys of a table, remembering which were used, with errors naming the
/// dotted field.
struct Reader<'a> {
    source_name: &'a str,
}

impl Reader<'_> {
    fn err(&self, field: &str, message: impl Into<String>) -> SweepError {
        SweepError {
            source_name: self.source_name.to_owned(),
            field: field.to_owned(),
            message: message.into(),
        }
    }

    fn table<'t>(
        &self,
        root: &'t toml::Table,
        section: &str,
        keys: &[&str],
    ) -> Result<Option<&'t toml::Table>, SweepError> {
        let Some(value) = root.get(section) else { return Ok(None) };
        let table = value.as_table().ok_or_else(|| self.err(section, "must be a table"))?;
        if let Some(k) = table.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(self.err(
                &format!("{section}.{k}"),
                format!("unknown field, expected one of: {}", keys.join(", ")),
            ));
        }
        Ok(Some(table))
    }

    fn number(&self, field: &str, v: &toml::Value) -> Result<f64, SweepError> {
        let x = match v {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            _ => return Err(self.err(field, format!("{v}: must be a number"))),
        };
        if x.is_finite() { Ok(x) } else { Err(self.err(field, format!("{x}: must be finite"))) }
    }

    fn numbers<const N: usize>(&self, field: &str, v: &toml::Value) -> Result<[f64; N], SweepError> {
        let arr = v
            .as_array()
            .filter(|a| a.len() == N)
            .ok_or_else(|| self.err(field, format!("{v}: must be a list of {N} numbers")))?;
        let mut out = [0.0; N];
        for (i, (o, x)) in out.iter_mut().zip(arr).enumerate() {
            *o = self.number(&format!("{field}[{i}]"), x)?;
        }
        Ok(out)
    }

    /// A range `[lo, hi]` with `min ≤ lo ≤ hi` (`min` excluded when `open_min`).
    fn range(&self, field: &str, v: &toml::Value, min: f64, open_min: bool) -> Result<[f64; 2], SweepError> {
        let [lo, hi] = self.numbers::<2>(field, v)?;
        let low_ok = if open_min { lo > min } else { lo >= min };
        if !low_ok {
            let op = if open_min { ">" } else { ">=" };
            return Err(self.err(&format!("{field}[0]"), format!("{lo}: must be {op} {min}")));
        }
        if hi < lo {
            return Err(self.err(&format!("{field}[1]"), format!("{hi}: must be >= {field}[0] = {lo}")));
        }
        Ok([lo, hi])
    }
}

impl SweepSpec {
    /// Parses and checks a sweep file's text against the base scenario (team sizes, the run
    /// length); `source_name` names it in errors.
    pub fn from_toml(source_name: &str, text: &str, base: &ScenarioConfig) -> Result<SweepSpec, SweepError> {
        let r = Reader { source_name };
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let line = e.span().map_or(0, |s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            r.err(&format!("line {line}"), e.message().replace('\n', " "))
        })?;
        let sections = ["direction", "distance", "swarm", "defenders", "attackers", "noise", "faults"];
        if let Some(k) = root.keys().find(|k| !sections.contains(&k.as_str())) {
            return Err(r.err(k, format!("unknown section, expected one of: {}", sections.join(", "))));
        }
        let mut spec = SweepSpec::default();

        if let Some(t) = r.table(&root, "direction", &["kind", "axis", "half_angle_deg"])? {
            let kind = match t.get("kind") {
                None => "sphere",
                Some(v) => {
                    v.as_str().ok_or_else(|| r.err("direction.kind", format!("{v}: must be a string")))?
                }
            };
            spec.direction = match kind {
                "sphere" => {
                    if let Some(k) = ["axis", "half_angle_deg"].iter().find(|k| t.contains_key(**k)) {
                        return Err(r.err(&format!("direction.{k}"), "only for kind = \"cone\""));
                    }
                    DirectionDist::Sphere
                }
                "cone" => {
                    let axis = match t.get("axis") {
                        None => None,
                        Some(v) => {
                            let a = Vec3::from_array(r.numbers::<3>("direction.axis", v)?);
                            Some(
                                a.try_normalize()
                                    .ok_or_else(|| r.err("direction.axis", "must not be zero"))?,
                            )
                        }
                    };
                    let v = t
                        .get("half_angle_deg")
                        .ok_or_else(|| r.err("direction.half_angle_deg", "missing (a cone needs it)"))?;
                    let deg = r.number("direction.half_angle_deg", v)?;
                    if !(deg > 0.0 && deg <= 180.0) {
                        return Err(r.err("direction.half_angle_deg", format!("{deg}: must be in (0, 180]")));
                    }
                    DirectionDist::Cone { axis, half_angle_rad: deg.to_radians() }
                }
                other => {
                    return Err(
                        r.err("direction.kind", format!("\"{other}\": must be \"sphere\" or \"cone\""))
                    );
                }
            };
        }

        if let Some(t) = r.table(&root, "distance", &["scale", "range_m"])? {
            spec.distance = match (t.get("scale"), t.get("range_m")) {
                (Some(_), Some(_)) => {
                    return Err(r.err("distance.range_m", "give scale or range_m, not both"));
                }
                (Some(v), None) => DistanceDist::Scale(r.range("distance.scale", v, 0.0, true)?),
                (None, Some(v)) => DistanceDist::Range(r.range("distance.range_m", v, 0.0, true)?),
                (None, None) => spec.distance,
            };
        }

        if let Some(v) = r.table(&root, "swarm", &["spread_scale"])?.and_then(|t| t.get("spread_scale")) {
            spec.spread_scale = r.range("swarm.spread_scale", v, 0.0, false)?;
        }

        if let Some(t) = r.table(&root, "defenders", &["jitter_m", "count"])? {
            if let Some(v) = t.get("jitter_m") {
                let j = r.number("defenders.jitter_m", v)?;
                if j < 0.0 || !(2.0 * j).is_finite() {
                    // The draw is uniform in [−j, j]: its width 2 j must be finite too.
                    return Err(r.err("defenders.jitter_m", format!("{j}: must be >= 0 and 2 j finite")));
                }
                spec.defender_jitter_m = j;
            }
            if let Some(v) = t.get("count") {
                let available = base.defenders.positions_m.len();
                let [lo, hi] = r.range("defenders.count", v, 1.0, false)?;
                if lo.fract() != 0.0 || hi.fract() != 0.0 {
                    return Err(r.err("defenders.count", format!("{v}: must be whole numbers")));
                }
                if hi > available as f64 {
                    return Err(r.err(
                        "defenders.count[1]",
                        format!(
                            "{hi}: must be <= the scenario's {available} defenders (the first n are used)"
                        ),
                    ));
                }
                spec.defender_count = Some([lo as usize, hi as usize]);
            }
        }

        if let Some(v) = r.table(&root, "attackers", &["models"])?.and_then(|t| t.get("models")) {
            let list = v
                .as_array()
                .filter(|a| !a.is_empty())
                .ok_or_else(|| r.err("attackers.models", "must be a non-empty list of model tables"))?;
            for (i, m) in list.iter().enumerate() {
                let field = format!("attackers.models[{i}]");
                let model = AttackerModel::deserialize(m.clone())
                    .map_err(|e| r.err(&field, e.message().replace('\n', " ")))?;
                model.check().map_err(|e| {
                    let e = e.within(&field);
                    r.err(&e.field, format!("{}: must be {}", e.value, e.allowed))
                })?;
                spec.attacker_models.push(model);
            }
        }

        if let Some(t) = r.table(&root, "noise", &["position_std_m", "velocity_std_mps"])? {
            let get = |k: &str| -> Result<[f64; 2], SweepError> {
                match t.get(k) {
                    Some(v) => r.range(&format!("noise.{k}"), v, 0.0, false),
                    None => Ok([0.0, 0.0]),
                }
            };
            spec.noise = Some(NoiseDist {
                position_std_m: get("position_std_m")?,
                velocity_std_mps: get("velocity_std_mps")?,
            });
        }

        if let Some(t) = r.table(&root, "faults", &["count", "at_s"])? {
            let count = match t.get("count") {
                None => [1, 1],
                Some(v) => {
                    let [lo, hi] = r.range("faults.count", v, 0.0, false)?;
                    if lo.fract() != 0.0 || hi.fract() != 0.0 {
                        return Err(r.err("faults.count", format!("{v}: must be whole numbers")));
                    }
                    // Every drawn team must have that many defenders to lose.
                    let smallest = spec.defender_count.map_or(base.defenders.positions_m.len(), |[lo, _]| lo);
                    if hi > smallest as f64 {
                        return Err(r.err(
                            "faults.count[1]",
                            format!("{hi}: must be <= the smallest team, {smallest} defenders"),
                        ));
                    }
                    [lo as usize, hi as usize]
                }
            };
            let at_s = match t.get("at_s") {
                None => [0.0, base.time.t_max_s],
                Some(v) => r.range("faults.at_s", v, 0.0, false)?,
            };
            spec.faults = Some(FaultDist { count, at_s });
        }
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn base() -> ScenarioConfig {
        Scenario::default_embedded().map(|s| s.config).unwrap_or_else(|e| panic!("{e}"))
    }

    fn error_of(text: &str) -> String {
        match SweepSpec::from_toml("s.toml", text, &base()) {
            Ok(spec) => panic!("accepted: {spec:?}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn empty_file_is_the_default_sweep() {
        let spec = SweepSpec::from_toml("s.toml", "", &base()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(spec, SweepSpec::default());
    }

    #[test]
    fn every_error_names_the_file_and_the_dotted_field() {
        assert!(error_of("[distance]\nscale = [1.3, 0.7]\n").starts_with("s.toml: distance.scale[1]: "));
        assert!(error_of("[distance]\nscale = [-1, 0.7]\n").starts_with("s.toml: distance.scale[0]: "));
        assert!(
            error_of("[distance]\nsclae = [1, 2]\n").starts_with("s.toml: distance.sclae: unknown field")
        );
        assert!(error_of("[swarm]\nspread_scale = \"x\"\n").starts_with("s.toml: swarm.spread_scale: "));
        assert!(error_of("[direction]\nkind = \"cone\"\n").starts_with("s.toml: direction.half_angle_deg: "));
        assert!(error_of("[direction]\nkind = \"ring\"\n").starts_with("s.toml: direction.kind: "));
        assert!(error_of("[defenders]\ncount = [10, 99]\n").starts_with("s.toml: defenders.count[1]: "));
        assert!(error_of("[defenders]\njitter_m = nan\n").starts_with("s.toml: defenders.jitter_m: "));
        assert!(error_of("[defenders]\njitter_m = 1e308\n").starts_with("s.toml: defenders.jitter_m: "));
        assert!(
            error_of("[attackers]\nmodels = [{ kind = \"teleport\" }]\n")
                .starts_with("s.toml: attackers.models[0]: ")
        );
        assert!(
            error_of("[noise]\nposition_std_m = [0.5, 0.1]\n")
                .starts_with("s.toml: noise.position_std_m[1]: ")
        );
        assert!(error_of("[faults]\ncount = [0, 21]\n").starts_with("s.toml: faults.count[1]: "));
        assert!(
            error_of("[defenders]\ncount = [18, 20]\n[faults]\ncount = [0, 19]\n")
                .starts_with("s.toml: faults.count[1]: ")
        );
        assert!(error_of("[faults]\ncount = [0.5, 1]\n").starts_with("s.toml: faults.count: "));
        assert!(error_of("[faults]\nat_s = [-1, 10]\n").starts_with("s.toml: faults.at_s[0]: "));
        assert!(error_of("[faults]\nmotor = 0.1\n").starts_with("s.toml: faults.motor: unknown field"));
        assert!(error_of("[wind]\n").starts_with("s.toml: wind: unknown section"));
        assert!(error_of("[distance\n").starts_with("s.toml: line 1: "));
    }

    #[test]
    fn faults_default_to_one_loss_over_the_whole_run() {
        let spec = SweepSpec::from_toml("s.toml", "[faults]\n", &base()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(spec.faults, Some(FaultDist { count: [1, 1], at_s: [0.0, base().time.t_max_s] }));
        let text = "[faults]\ncount = [0, 2]\nat_s = [20, 150.5]\n";
        let spec = SweepSpec::from_toml("s.toml", text, &base()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(spec.faults, Some(FaultDist { count: [0, 2], at_s: [20.0, 150.5] }));
    }

    #[test]
    fn a_cone_with_its_axis_is_read_in_radians() {
        let text = "[direction]\nkind = \"cone\"\naxis = [0, 0, 2]\nhalf_angle_deg = 90\n";
        let spec = SweepSpec::from_toml("s.toml", text, &base()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            spec.direction,
            DirectionDist::Cone { axis: Some(Vec3::Z), half_angle_rad: std::f64::consts::FRAC_PI_2 }
        );
    }

    #[test]
    fn every_example_sweep_file_is_accepted() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/sweeps");
        let mut n = 0;
        for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{dir}: {e}")) {
            let path = entry.unwrap_or_else(|e| panic!("{e}")).path();
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let name = path.display().to_string();
            SweepSpec::from_toml(&name, &text, &base()).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
        assert!(n >= 4, "{n} example sweep files");
    }
}
