//! Gathering planner (paper §IV-1; design §B7; design "The four phases" 1): where on the attackers'
//! expected path the defenders form the planar open net, and which defender takes which slot.
//!
//! Expected path (obstacle-free): the straight segment from the attackers' centre of mass
//! `r_ac` to `r_p`, `𝒫(γ) = r_ac + γ ê`, `ê = (r_p − r_ac)/Γ`, `Γ = |r_p − r_ac|`. The formation
//! centred at `𝒫(γ)` faces the attackers: `world_from_body` is the shortest arc taking body `+z`
//! to `−ê`, and the goals are `ξ_l = 𝒫(γ) + R(q) ξ^{pl}_l` (paper §IV-1). With
//!
//! - the attackers' arrival bound `T_a(γ) = (γ − ρ_ac)/v̄_a` (design §B7.1, design),
//! - the defenders' time `T_d(γ) = min_a max_j T(|r_dj − ξ_{a(j)}(γ)|)`, `T` the time-optimal
//!   rest-to-rest time (paper eq. 12) at the planning bound `margin · ū_d`,
//! - the lead `L(γ) = T_a(γ) − T_d(γ)`,
//!
//! the planner returns the smallest γ (farthest from `P`) with `L(γ) ≥ ΔT_g`, over
//! `γ ∈ [ρ_ac, Γ − (ρ_p + k_pl ρ_sn + clearance)]` (the keep-out keeps the disk off `P`). When no γ
//! qualifies it returns the γ of largest lead and `feasible = false` (`gathering_infeasible`).
//! The assignment at the chosen γ is the bottleneck assignment on the times, ties broken by the
//! total time ([`crate::assignment`]).
//!
//! # The search (certified scan)
//! `L` is not monotone in general, so the planner does not bisect blindly. Because the
//! orientation is the same at every γ, each goal moves at unit speed with γ, hence the bottleneck
//! distance `d*(γ) = min_a max_j |r_dj − ξ_{a(j)}(γ)|` is 1-Lipschitz. On an interval `[a, b]`
//! this gives the upper bound
//!
//! `L(γ) ≤ T_a(b) − T(max(0, (d*(a) + d*(b) − (b − a))/2))` for every `γ ∈ [a, b]`,
//!
//! since `T` is increasing. The planner scans `[γ_lo, γ_hi]` left to right on a uniform grid
//! (`scan_intervals`), discards intervals whose bound is below `ΔT_g`, and bisects the others
//! (left half first) down to `tolerance_m`. The first evaluated γ with `L ≥ ΔT_g` is returned.
//! Guarantee: no γ smaller than the returned one qualifies, except inside windows narrower than
//! `tolerance_m` (default 0.1 m) and, at the crossing itself, by less than `tolerance_m`.
//! When nothing qualifies the same bound drives a branch and bound for `max L` (intervals whose
//! bound cannot beat the best lead by more than `lead_tolerance_s` are dropped, down to a width of
//! `1e-6` m), so the returned lead is within `lead_tolerance_s` of the largest.
//! During the search `T_d` is evaluated as `T(d*)` with `d*²` the bottleneck value of the
//! squared-distance matrix — exact, since `T` is increasing — so only the final plan computes
//! the time matrix.
//!
//! # References
//! - Zhang, Chipade, Panagou, *Herding an adversarial swarm in three-dimensional spaces*, ACC 2021,
//!   §IV-1 (gathering), eq. 12 (time-optimal `T`).
//! - Chipade, Panagou, *Multiagent planning and control for swarm herding in 2-D obstacle
//!   environments under bounded inputs*, IEEE T-RO 2021, Algorithm 1 (the iterative MIQP search).

use crate::assignment::{AssignmentWorkspace, CostMatrix};
use crate::param::{ParamError, non_negative, positive};
use crate::time_optimal::rest_to_rest_time_s;
use crate::{Quat, Vec3};
use thiserror::Error;

/// Why a gathering plan could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GatheringError {
    /// A parameter outside its range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// No defenders, or more defenders than slots.
    #[error("{defenders} defenders for {slots} slots: need 1 <= defenders <= slots")]
    Counts {
        /// Number of defenders.
        defenders: usize,
        /// Number of slots.
        slots: usize,
    },
    /// A defender position, a slot or a centre is not finite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// The attackers start inside the keep-out (or at `r_p`): no centre on the path keeps the
    /// disk off `P`.
    #[error(
        "no room on the expected path: length {path_length_m} m is shorter than the keep-out {keep_out_m} m"
    )]
    NoRoomOnPath {
        /// `Γ = |r_p − r_ac|`.
        path_length_m: f64,
        /// `ρ_p + k_pl ρ_sn + clearance`.
        keep_out_m: f64,
    },
}

/// The attackers' expected path: the straight segment `r_ac → r_p` (design §B7.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpectedPath {
    /// `r_ac`, the attackers' centre of mass [m; world].
    pub start_m: Vec3,
    /// `ê`, unit vector from `r_ac` toward `r_p` [world].
    pub direction: Vec3,
    /// `Γ = |r_p − r_ac|` [m].
    pub length_m: f64,
}

impl ExpectedPath {
    /// `𝒫(γ) = r_ac + γ ê` [m; world].
    pub fn point_at(&self, gamma_m: f64) -> Vec3 {
        self.start_m + gamma_m * self.direction
    }
}

/// The straight expected path from `attackers_centre_m` to `protected_centre_m`; `None` when they
/// coincide or are not finite.
///
/// ```
/// use stringnet_math::{Vec3, gathering::expected_path_straight};
/// let p = expected_path_straight(Vec3::new(-300.0, 0.0, 400.0), Vec3::ZERO).unwrap();
/// assert_eq!(p.length_m, 500.0);
/// assert!((p.point_at(250.0) - Vec3::new(-150.0, 0.0, 200.0)).length() < 1e-12);
/// ```
pub fn expected_path_straight(attackers_centre_m: Vec3, protected_centre_m: Vec3) -> Option<ExpectedPath> {
    let delta = protected_centre_m - attackers_centre_m;
    let length_m = delta.length();
    if !length_m.is_finite() || length_m <= 0.0 {
        return None;
    }
    Some(ExpectedPath { start_m: attackers_centre_m, direction: delta / length_m, length_m })
}

/// Attackers' arrival bound at the point at distance `gamma_m` along the path:
/// `T_a = (γ − ρ_ac)/v̄_a` (design; the paper's §V bound with `|r − r_df| = γ`).
///
/// ```
/// use stringnet_math::gathering::attackers_arrival_bound_s;
/// assert_eq!(attackers_arrival_bound_s(345.0, 45.0, 6.0), 50.0);
/// ```
pub fn attackers_arrival_bound_s(gamma_m: f64, attackers_radius_m: f64, attackers_max_speed_mps: f64) -> f64 {
    (gamma_m - attackers_radius_m) / attackers_max_speed_mps
}

/// The formation attitude facing the attackers: the shortest-arc rotation taking body `+z` to the
/// unit vector from `centre_m` toward `attackers_centre_m` (the twist about body `z` is free; this
/// is the one with no twist relative to world `+z`). `None` when the points coincide.
///
/// ```
/// use stringnet_math::{Vec3, gathering::facing_attackers_world_from_body};
/// let q = facing_attackers_world_from_body(Vec3::ZERO, Vec3::new(-10.0, 0.0, 0.0)).unwrap();
/// assert!((q * Vec3::Z - Vec3::NEG_X).length() < 1e-12);
/// ```
pub fn facing_attackers_world_from_body(centre_m: Vec3, attackers_centre_m: Vec3) -> Option<Quat> {
    let los = (attackers_centre_m - centre_m).try_normalize()?;
    Some(Quat::from_rotation_arc(Vec3::Z, los))
}

/// Minimum distance from `r_p` to the gathering centre: `ρ_p + k_pl ρ_sn + clearance` (design).
///
/// ```
/// use stringnet_math::gathering::gathering_keep_out_m;
/// assert_eq!(gathering_keep_out_m(40.0, 60.0, 10.0), 110.0);
/// ```
pub fn gathering_keep_out_m(protected_radius_m: f64, plane_radius_m: f64, clearance_m: f64) -> f64 {
    protected_radius_m + plane_radius_m + clearance_m
}

/// Reusable evaluator of the defenders' time to a formation: the exact best (bottleneck)
/// assignment max time. Keeps its buffers between calls (for searches such as the dominance
/// region's).
#[derive(Debug, Clone, Default)]
pub struct FormationTimer {
    workspace: AssignmentWorkspace,
    cost: CostMatrix,
    slots_world: Vec<Vec3>,
}

impl FormationTimer {
    /// A timer with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bottleneck value of the squared distances from `defenders_m` to `slots_world`
    /// (`min_a max_j |r_j − ξ_a(j)|²`); `None` when counts are wrong or an input is not finite.
    fn bottleneck_squared_distance(&mut self, defenders_m: &[Vec3]) -> Option<f64> {
        let slots = &self.slots_world;
        let m = slots.len();
        self.cost.refill(defenders_m.len(), m, |j, l| defenders_m[j].distance_squared(slots[l])).ok()?;
        if self.cost.rows() == 0 {
            return None;
        }
        let v = self.workspace.bottleneck_value(&self.cost)?;
        v.is_finite().then_some(v)
    }

    /// `T_d`: the max over defenders of the time-optimal rest-to-rest time to their slot in the
    /// formation `centre_m + world_from_body · slots_in_body`, under the best (bottleneck)
    /// assignment, with input bound `planning_accel_mps2` (already including any margin) and
    /// drag `drag_coeff`. Same value as [`defenders_time_to_formation_s`].
    pub fn time_s(
        &mut self,
        defenders_m: &[Vec3],
        slots_in_body: &[Vec3],
        centre_m: Vec3,
        world_from_body: Quat,
        planning_accel_mps2: f64,
        drag_coeff: f64,
    ) -> Option<f64> {
        self.slots_world.clear();
        self.slots_world.extend(slots_in_body.iter().map(|&s| centre_m + world_from_body * s));
        let d2 = self.bottleneck_squared_distance(defenders_m)?;
        Some(rest_to_rest_time_s(d2.sqrt(), planning_accel_mps2, drag_coeff))
    }
}

/// `T_d(R_d, F(centre, q))` (paper §V): the exact best-assignment max time for the defenders at
/// `defenders_m` (from rest) to reach the formation `centre_m + world_from_body · slots_in_body`
/// (at rest), with input bound `planning_accel_mps2` (already including the planning margin) and
/// drag `drag_coeff`. The best assignment minimises the max distance, hence the max time, since
/// `T(d)` is increasing. `None` when there are no defenders, more defenders than slots, or a
/// non-finite input.
///
/// ```
/// use stringnet_math::{Quat, Vec3, gathering::defenders_time_to_formation_s};
/// use stringnet_math::time_optimal::rest_to_rest_time_s;
/// let defenders = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(10.0, 0.0, 0.0)];
/// let slots = [Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0)];
/// // Centre at (5, 0, 100): each defender flies straight up to the slot above its side.
/// let t = defenders_time_to_formation_s(&defenders, &slots, Vec3::new(5.0, 0.0, 100.0), Quat::IDENTITY, 16.8, 0.2)
///     .unwrap();
/// let d = (16.0_f64 + 100.0 * 100.0).sqrt();
/// assert!((t - rest_to_rest_time_s(d, 16.8, 0.2)).abs() < 1e-12);
/// ```
pub fn defenders_time_to_formation_s(
    defenders_m: &[Vec3],
    slots_in_body: &[Vec3],
    centre_m: Vec3,
    world_from_body: Quat,
    planning_accel_mps2: f64,
    drag_coeff: f64,
) -> Option<f64> {
    FormationTimer::new().time_s(
        defenders_m,
        slots_in_body,
        centre_m,
        world_from_body,
        planning_accel_mps2,
        drag_coeff,
    )
}

/// What the planner needs to know (SI units, world frame).
#[derive(Debug, Clone, Copy)]
pub struct GatheringProblem<'a> {
    /// Defender positions at planning time (at rest) [m; world].
    pub defenders_m: &'a [Vec3],
    /// The planar formation's slots `ξ^{pl}_l` [m; body], e.g. `formation::formations(..).plane`.
    pub plane_slots_in_body: &'a [Vec3],
    /// Attackers' centre of mass `r_ac` [m; world].
    pub attackers_centre_m: Vec3,
    /// Protected area centre `r_p` [m; world].
    pub protected_centre_m: Vec3,
    /// Protected area radius `ρ_p` [m].
    pub protected_radius_m: f64,
    /// Attackers' formation radius `ρ_ac` [m].
    pub attackers_radius_m: f64,
    /// Attackers' top speed `v̄_a = sqrt(ū_a / C_D)` [m/s].
    pub attackers_max_speed_mps: f64,
    /// Defenders' input bound `ū_d` [m/s²] (the margin is applied by the planner).
    pub defenders_max_accel_mps2: f64,
    /// Drag coefficient `C_D` [1/m].
    pub drag_coeff: f64,
    /// Radius of the planar formation `k_pl ρ_sn` [m] (for the keep-out).
    pub plane_radius_m: f64,
}

/// Planner settings; every default is stated on its field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GatheringSettings {
    /// Planning margin on `ū_d`, in (0, 1]: references are planned at `margin · ū_d`. Default 0.8.
    pub planning_margin: f64,
    /// Required lead `ΔT_g` [s]. Default 16.
    pub lead_time_s: f64,
    /// Clearance added to `ρ_p + k_pl ρ_sn` in the keep-out [m]. Default 10.
    pub keep_out_clearance_m: f64,
    /// Tolerance on γ [m]. Default 0.1.
    pub tolerance_m: f64,
    /// Tolerance on the lead in the infeasible branch and bound [s]. Default 0.001.
    pub lead_tolerance_s: f64,
    /// Number of intervals of the initial uniform scan. Default 32.
    pub scan_intervals: usize,
}

impl Default for GatheringSettings {
    fn default() -> Self {
        Self {
            planning_margin: 0.8,
            lead_time_s: 16.0,
            keep_out_clearance_m: 10.0,
            tolerance_m: 0.1,
            lead_tolerance_s: 1e-3,
            scan_intervals: 32,
        }
    }
}

/// The gathering plan.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GatheringPlan {
    /// Chosen distance along the expected path from `r_ac` [m].
    pub gamma_m: f64,
    /// Gathering centre `r_df^g = 𝒫(γ)` [m; world].
    pub centre_m: Vec3,
    /// Formation attitude (body `+z` toward `r_ac`).
    pub world_from_body: Quat,
    /// Goal of each defender (its slot in world) [m; world], indexed by defender.
    pub goals_m: Vec<Vec3>,
    /// Slot index of each defender.
    pub slot_of_defender: Vec<usize>,
    /// Planned (time-optimal, at the margin) travel time of each defender to its goal [s].
    pub arrival_times_s: Vec<f64>,
    /// `T_d`: the latest planned arrival [s].
    pub latest_arrival_s: f64,
    /// Sum of the planned arrival times [s].
    pub total_time_s: f64,
    /// `T_a(γ)` [s].
    pub attackers_arrival_s: f64,
    /// `T_a − T_d` [s].
    pub lead_s: f64,
    /// `lead_s ≥ ΔT_g`; false means the run is `gathering_infeasible`.
    pub feasible: bool,
    /// Allowed range of γ `[γ_lo, γ_hi]` [m] (`γ_hi` from the keep-out).
    pub gamma_range_m: (f64, f64),
    /// Number of centres evaluated by the search.
    pub candidates_evaluated: usize,
}

/// Smallest interval the infeasible branch and bound splits [m] (guarantees termination where the
/// bound is loose, i.e. near a zero bottleneck distance, where `T'` is unbounded).
const MIN_WIDTH_M: f64 = 1e-6;

/// Gathering planner with reusable buffers.
#[derive(Debug, Clone, Default)]
pub struct GatheringPlanner {
    workspace: AssignmentWorkspace,
    cost: CostMatrix,
    slots_rel: Vec<Vec3>,
    evaluated: usize,
}

/// One evaluated candidate: γ, bottleneck distance, lead.
#[derive(Debug, Clone, Copy)]
struct Sample {
    gamma_m: f64,
    distance_m: f64,
    lead_s: f64,
}

/// Everything fixed during one search.
struct SearchContext {
    start_m: Vec3,
    direction: Vec3,
    attackers_radius_m: f64,
    attackers_max_speed_mps: f64,
    planning_accel_mps2: f64,
    drag_coeff: f64,
}

impl SearchContext {
    fn t_a(&self, gamma_m: f64) -> f64 {
        attackers_arrival_bound_s(gamma_m, self.attackers_radius_m, self.attackers_max_speed_mps)
    }

    fn t(&self, distance_m: f64) -> f64 {
        rest_to_rest_time_s(distance_m, self.planning_accel_mps2, self.drag_coeff)
    }

    /// Upper bound of the lead on `[a, b]` from the 1-Lipschitz bottleneck distance.
    fn lead_bound(&self, a: Sample, b: Sample) -> f64 {
        let d_min = (0.5 * (a.distance_m + b.distance_m - (b.gamma_m - a.gamma_m))).max(0.0);
        self.t_a(b.gamma_m) - self.t(d_min)
    }
}

fn validate(problem: &GatheringProblem<'_>, settings: &GatheringSettings) -> Result<(), GatheringError> {
    non_negative("protected_radius_m", problem.protected_radius_m)?;
    non_negative("attackers_radius_m", problem.attackers_radius_m)?;
    positive("attackers_max_speed_mps", problem.attackers_max_speed_mps)?;
    positive("defenders_max_accel_mps2", problem.defenders_max_accel_mps2)?;
    positive("drag_coeff", problem.drag_coeff)?;
    non_negative("plane_radius_m", problem.plane_radius_m)?;
    let margin = settings.planning_margin;
    if !(margin > 0.0 && margin <= 1.0) {
        return Err(ParamError::new("planning_margin", margin, "in (0, 1]").into());
    }
    non_negative("lead_time_s", settings.lead_time_s)?;
    non_negative("keep_out_clearance_m", settings.keep_out_clearance_m)?;
    positive("tolerance_m", settings.tolerance_m)?;
    positive("lead_tolerance_s", settings.lead_tolerance_s)?;
    if settings.scan_intervals == 0 {
        return Err(ParamError::new("scan_intervals", 0, ">= 1").into());
    }
    let (n, m) = (problem.defenders_m.len(), problem.plane_slots_in_body.len());
    if n == 0 || n > m {
        return Err(GatheringError::Counts { defenders: n, slots: m });
    }
    if !problem.defenders_m.iter().all(|p| p.is_finite()) {
        return Err(GatheringError::NonFinite { what: "a defender position" });
    }
    if !problem.plane_slots_in_body.iter().all(|p| p.is_finite()) {
        return Err(GatheringError::NonFinite { what: "a plane slot" });
    }
    if !problem.attackers_centre_m.is_finite() {
        return Err(GatheringError::NonFinite { what: "the attackers' centre" });
    }
    if !problem.protected_centre_m.is_finite() {
        return Err(GatheringError::NonFinite { what: "the protected centre" });
    }
    Ok(())
}

impl GatheringPlanner {
    /// A planner with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bottleneck distance and lead for the formation centred at `𝒫(γ)`; the slots relative to
    /// the centre are in `self.slots_rel`.
    fn evaluate(
        &mut self,
        ctx: &SearchContext,
        defenders_m: &[Vec3],
        gamma_m: f64,
    ) -> Result<Sample, GatheringError> {
        self.evaluated += 1;
        let centre = ctx.start_m + gamma_m * ctx.direction;
        let slots = &self.slots_rel;
        let non_finite = GatheringError::NonFinite { what: "a distance" };
        self.cost
            .refill(defenders_m.len(), slots.len(), |j, l| defenders_m[j].distance_squared(centre + slots[l]))
            .map_err(|_| non_finite.clone())?;
        let d2 = self.workspace.bottleneck_value(&self.cost).ok_or(non_finite)?;
        let distance_m = d2.sqrt();
        Ok(Sample { gamma_m, distance_m, lead_s: ctx.t_a(gamma_m) - ctx.t(distance_m) })
    }

    /// The leftmost qualifying sample in `(a, b]` (`a` fails), refining left half first; `None`
    /// when the bound rules the interval out down to the tolerance.
    fn first_qualifying(
        &mut self,
        ctx: &SearchContext,
        defenders_m: &[Vec3],
        settings: &GatheringSettings,
        a: Sample,
        b: Sample,
    ) -> Result<Option<Sample>, GatheringError> {
        let passes = |s: Sample| s.lead_s >= settings.lead_time_s;
        let mid_m = 0.5 * (a.gamma_m + b.gamma_m);
        // Also stop where floating point cannot split the interval (γ of 10¹⁶ m and more), or the
        // recursion would never end.
        if b.gamma_m - a.gamma_m <= settings.tolerance_m
            || !(a.gamma_m < mid_m && mid_m < b.gamma_m)
            || ctx.lead_bound(a, b) < settings.lead_time_s
        {
            return Ok(passes(b).then_some(b));
        }
        let mid = self.evaluate(ctx, defenders_m, mid_m)?;
        if let Some(s) = self.first_qualifying(ctx, defenders_m, settings, a, mid)? {
            return Ok(Some(s));
        }
        self.first_qualifying(ctx, defenders_m, settings, mid, b)
    }

    /// Branch and bound for the largest lead on `[a, b]`, updating `best`.
    fn refine_max(
        &mut self,
        ctx: &SearchContext,
        defenders_m: &[Vec3],
        settings: &GatheringSettings,
        a: Sample,
        b: Sample,
        best: &mut Sample,
    ) -> Result<(), GatheringError> {
        let mid_m = 0.5 * (a.gamma_m + b.gamma_m);
        if b.gamma_m - a.gamma_m <= MIN_WIDTH_M
            || !(a.gamma_m < mid_m && mid_m < b.gamma_m)
            || ctx.lead_bound(a, b) <= best.lead_s + settings.lead_tolerance_s
        {
            return Ok(());
        }
        let mid = self.evaluate(ctx, defenders_m, mid_m)?;
        if mid.lead_s > best.lead_s || (mid.lead_s == best.lead_s && mid.gamma_m < best.gamma_m) {
            *best = mid;
        }
        self.refine_max(ctx, defenders_m, settings, a, mid, best)?;
        self.refine_max(ctx, defenders_m, settings, mid, b, best)
    }

    /// Plans the gathering (see the module docs for the search and its guarantee).
    ///
    /// ```
    /// use stringnet_math::{Vec3, gathering::{GatheringPlanner, GatheringProblem, GatheringSettings}};
    /// let defenders = [Vec3::new(0.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0)];
    /// let slots = [Vec3::new(-5.0, 0.0, 0.0), Vec3::new(5.0, 0.0, 0.0)];
    /// let problem = GatheringProblem {
    ///     defenders_m: &defenders,
    ///     plane_slots_in_body: &slots,
    ///     attackers_centre_m: Vec3::new(-600.0, 0.0, 0.0),
    ///     protected_centre_m: Vec3::ZERO,
    ///     protected_radius_m: 40.0,
    ///     attackers_radius_m: 45.0,
    ///     attackers_max_speed_mps: 6.0,
    ///     defenders_max_accel_mps2: 21.0,
    ///     drag_coeff: 0.2,
    ///     plane_radius_m: 5.0,
    /// };
    /// let plan = GatheringPlanner::new().plan(&problem, &GatheringSettings::default()).unwrap();
    /// assert!(plan.feasible && plan.lead_s >= 16.0);
    /// assert!(plan.centre_m.x < -55.0); // outside the keep-out
    /// ```
    pub fn plan(
        &mut self,
        problem: &GatheringProblem<'_>,
        settings: &GatheringSettings,
    ) -> Result<GatheringPlan, GatheringError> {
        validate(problem, settings)?;
        let keep_out_m = gathering_keep_out_m(
            problem.protected_radius_m,
            problem.plane_radius_m,
            settings.keep_out_clearance_m,
        );
        let path = expected_path_straight(problem.attackers_centre_m, problem.protected_centre_m)
            .ok_or(GatheringError::NoRoomOnPath { path_length_m: 0.0, keep_out_m })?;
        let gamma_hi = path.length_m - keep_out_m;
        if gamma_hi < 0.0 {
            return Err(GatheringError::NoRoomOnPath { path_length_m: path.length_m, keep_out_m });
        }
        let gamma_lo = problem.attackers_radius_m.min(gamma_hi);
        let world_from_body = Quat::from_rotation_arc(Vec3::Z, -path.direction);
        self.slots_rel.clear();
        self.slots_rel.extend(problem.plane_slots_in_body.iter().map(|&s| world_from_body * s));
        let ctx = SearchContext {
            start_m: path.start_m,
            direction: path.direction,
            attackers_radius_m: problem.attackers_radius_m,
            attackers_max_speed_mps: problem.attackers_max_speed_mps,
            planning_accel_mps2: settings.planning_margin * problem.defenders_max_accel_mps2,
            drag_coeff: problem.drag_coeff,
        };
        self.evaluated = 0;
        let defenders = problem.defenders_m;
        // Scan left to right; the first qualifying γ wins.
        let k = settings.scan_intervals;
        let mut grid = Vec::with_capacity(k + 1);
        grid.push(self.evaluate(&ctx, defenders, gamma_lo)?);
        let mut chosen = (grid[0].lead_s >= settings.lead_time_s).then_some(grid[0]);
        if gamma_hi > gamma_lo {
            for i in 1..=k {
                if chosen.is_some() {
                    break;
                }
                let gamma =
                    if i == k { gamma_hi } else { gamma_lo + (gamma_hi - gamma_lo) * i as f64 / k as f64 };
                let b = self.evaluate(&ctx, defenders, gamma)?;
                let a = grid[grid.len() - 1];
                grid.push(b);
                chosen = self.first_qualifying(&ctx, defenders, settings, a, b)?;
            }
        }
        let best = match chosen {
            Some(s) => s,
            None => {
                // Infeasible: branch and bound for the largest lead (ties: the smaller γ).
                let mut best = grid[0];
                for s in &grid {
                    if s.lead_s > best.lead_s {
                        best = *s;
                    }
                }
                for w in 1..grid.len() {
                    self.refine_max(&ctx, defenders, settings, grid[w - 1], grid[w], &mut best)?;
                }
                best
            }
        };
        let evaluated = self.evaluated;
        self.finish(problem, settings, &ctx, world_from_body, best.gamma_m, (gamma_lo, gamma_hi), evaluated)
    }

    /// The plan at the chosen γ: bottleneck assignment on the time matrix, ties by total time.
    #[allow(clippy::too_many_arguments)]
    fn finish(
        &mut self,
        problem: &GatheringProblem<'_>,
        settings: &GatheringSettings,
        ctx: &SearchContext,
        world_from_body: Quat,
        gamma_m: f64,
        gamma_range_m: (f64, f64),
        candidates_evaluated: usize,
    ) -> Result<GatheringPlan, GatheringError> {
        let centre_m = ctx.start_m + gamma_m * ctx.direction;
        let goals: Vec<Vec3> = self.slots_rel.iter().map(|&s| centre_m + s).collect();
        let defenders = problem.defenders_m;
        self.cost
            .refill(defenders.len(), goals.len(), |j, l| ctx.t(defenders[j].distance(goals[l])))
            .map_err(|_| GatheringError::NonFinite { what: "a travel time" })?;
        let a = self
            .workspace
            .bottleneck(&self.cost)
            .ok_or(GatheringError::NonFinite { what: "a travel time" })?;
        let arrival_times_s: Vec<f64> =
            a.slot_of.iter().enumerate().map(|(j, &l)| self.cost.get(j, l)).collect();
        let attackers_arrival_s = ctx.t_a(gamma_m);
        let lead_s = attackers_arrival_s - a.max_cost;
        Ok(GatheringPlan {
            gamma_m,
            centre_m,
            world_from_body,
            goals_m: a.slot_of.iter().map(|&l| goals[l]).collect(),
            slot_of_defender: a.slot_of,
            arrival_times_s,
            latest_arrival_s: a.max_cost,
            total_time_s: a.total_cost,
            attackers_arrival_s,
            lead_s,
            feasible: lead_s >= settings.lead_time_s,
            gamma_range_m,
            candidates_evaluated,
        })
    }
}

/// Plans the gathering with a fresh [`GatheringPlanner`].
pub fn plan_gathering(
    problem: &GatheringProblem<'_>,
    settings: &GatheringSettings,
) -> Result<GatheringPlan, GatheringError> {
    GatheringPlanner::new().plan(problem, settings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment::bottleneck_assignment;

    /// A planar disk placeholder (sunflower) of `n` slots within `radius_m` in the body x–y plane.
    fn disk_slots(n: usize, radius_m: f64) -> Vec<Vec3> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let r = radius_m * ((i as f64 + 0.5) / n as f64).sqrt();
                let a = golden * i as f64;
                Vec3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    }

    /// The default scenario's defenders: 5 × 4 grid at z = 20 m.
    fn default_defenders() -> Vec<Vec3> {
        let mut d = Vec::new();
        for x in [45.0, 60.0, 75.0, 90.0, 105.0] {
            for y in [-22.5, -7.5, 7.5, 22.5] {
                d.push(Vec3::new(x, y, 20.0));
            }
        }
        d
    }

    /// The default scenario's attackers' centre: the leader and 5 followers at 25 m.
    fn default_attackers_centre() -> Vec3 {
        let leader = Vec3::new(-450.0, 100.0, 150.0);
        let offsets = [Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z, Vec3::X];
        (offsets.iter().map(|o| leader + 25.0 * *o).sum::<Vec3>() + leader) / 6.0
    }

    fn problem<'a>(
        defenders: &'a [Vec3],
        slots: &'a [Vec3],
        r_ac: Vec3,
        plane_radius_m: f64,
    ) -> GatheringProblem<'a> {
        GatheringProblem {
            defenders_m: defenders,
            plane_slots_in_body: slots,
            attackers_centre_m: r_ac,
            protected_centre_m: Vec3::ZERO,
            protected_radius_m: 40.0,
            attackers_radius_m: 45.0,
            attackers_max_speed_mps: (7.2f64 / 0.2).sqrt(),
            defenders_max_accel_mps2: 21.0,
            drag_coeff: 0.2,
            plane_radius_m,
        }
    }

    /// Independent lead: the bottleneck assignment on the time matrix at centre 𝒫(γ).
    fn lead_by_time_matrix(p: &GatheringProblem<'_>, s: &GatheringSettings, gamma: f64) -> f64 {
        let path = expected_path_straight(p.attackers_centre_m, p.protected_centre_m).unwrap();
        let c = path.point_at(gamma);
        let q = facing_attackers_world_from_body(c, p.attackers_centre_m).unwrap();
        let u = s.planning_margin * p.defenders_max_accel_mps2;
        let cost = CostMatrix::from_fn(p.defenders_m.len(), p.plane_slots_in_body.len(), |j, l| {
            rest_to_rest_time_s(p.defenders_m[j].distance(c + q * p.plane_slots_in_body[l]), u, p.drag_coeff)
        })
        .unwrap();
        let t_d = bottleneck_assignment(&cost).unwrap().max_cost;
        attackers_arrival_bound_s(gamma, p.attackers_radius_m, p.attackers_max_speed_mps) - t_d
    }

    /// Checks the search guarantee by dense sampling (step 0.05 m): nothing left of the returned
    /// γ (by more than the tolerance) qualifies; if infeasible, nothing beats the returned lead.
    fn assert_search_guarantee(p: &GatheringProblem<'_>, s: &GatheringSettings, plan: &GatheringPlan) {
        let (lo, hi) = plan.gamma_range_m;
        let steps = ((hi - lo) / 0.05).ceil() as usize;
        for i in 0..=steps {
            let g = (lo + i as f64 * 0.05).min(hi);
            let lead = lead_by_time_matrix(p, s, g);
            if plan.feasible {
                if g < plan.gamma_m - s.tolerance_m {
                    assert!(lead < s.lead_time_s, "γ = {g} qualifies (lead {lead}) left of {}", plan.gamma_m);
                }
            } else {
                assert!(
                    lead <= plan.lead_s + s.lead_tolerance_s + 1e-9,
                    "γ = {g}: lead {lead} > {}",
                    plan.lead_s
                );
            }
        }
    }

    fn assert_plan_consistent(p: &GatheringProblem<'_>, s: &GatheringSettings, plan: &GatheringPlan) {
        let keep_out = gathering_keep_out_m(p.protected_radius_m, p.plane_radius_m, s.keep_out_clearance_m);
        assert!(plan.centre_m.distance(p.protected_centre_m) >= keep_out - 1e-9);
        assert!(
            (plan.world_from_body * Vec3::Z).dot((p.attackers_centre_m - plan.centre_m).normalize())
                > 1.0 - 1e-12
        );
        let mut seen = vec![false; p.plane_slots_in_body.len()];
        for (j, &l) in plan.slot_of_defender.iter().enumerate() {
            assert!(!seen[l]);
            seen[l] = true;
            let goal = plan.centre_m + plan.world_from_body * p.plane_slots_in_body[l];
            assert!(goal.distance(plan.goals_m[j]) < 1e-9);
        }
        let lead = lead_by_time_matrix(p, s, plan.gamma_m);
        assert!((lead - plan.lead_s).abs() < 1e-9);
        assert_eq!(plan.feasible, plan.lead_s >= s.lead_time_s);
        let latest = plan.arrival_times_s.iter().copied().fold(0.0, f64::max);
        assert_eq!(latest, plan.latest_arrival_s);
    }

    #[test]
    fn default_scenario_plan_is_feasible_and_farthest() {
        // The real 20-point plane: ρ_sn = sqrt((45 + 10)² + 84.6²/3), k_pl = (84.6 − 4)/R_hs^max.
        let defenders = default_defenders();
        let rho_sn = (55.0f64.powi(2) + 84.6f64.powi(2) / 3.0).sqrt();
        let f = crate::formation::formations(20, rho_sn, 1.0).unwrap();
        let k_pl = (84.6 - 4.0) / f.hemisphere_max_edge_m();
        let slots = f.with_k_pl(k_pl).unwrap().plane_in_body;
        let p = problem(&defenders, &slots, default_attackers_centre(), k_pl * rho_sn);
        let s = GatheringSettings::default();
        let plan = plan_gathering(&p, &s).unwrap();
        assert!(plan.feasible, "{plan:?}");
        assert!(plan.lead_s >= 16.0 && plan.lead_s < 16.2, "lead {}", plan.lead_s);
        assert!(plan.candidates_evaluated < 80, "{} evaluations", plan.candidates_evaluated);
        assert_plan_consistent(&p, &s, &plan);
        assert_search_guarantee(&p, &s, &plan);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

        /// The search's claim: no centre farther from P (by more than the tolerance) has the
        /// required lead; when none has it, no centre beats the returned lead.
        #[test]
        fn search_returns_farthest_qualifying_centre(
            n in 1usize..=6,
            seed in proptest::prelude::any::<u64>(),
            lead in 0.0f64..30.0,
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut v = |s: f64| Vec3::new(rng.random_range(-s..s), rng.random_range(-s..s), rng.random_range(-s..s));
            let defenders: Vec<Vec3> = (0..n).map(|_| v(300.0)).collect();
            let slots: Vec<Vec3> = (0..n).map(|_| v(30.0) * Vec3::new(1.0, 1.0, 0.0)).collect();
            let r_ac = v(600.0);
            let p = problem(&defenders, &slots, r_ac, 30.0);
            let s = GatheringSettings { lead_time_s: lead, ..GatheringSettings::default() };
            if let Ok(plan) = plan_gathering(&p, &s) {
                assert_plan_consistent(&p, &s, &plan);
                assert_search_guarantee(&p, &s, &plan);
            }
        }
    }

    #[test]
    fn non_monotone_lead_finds_the_first_window() {
        // Attackers faster than the (margined) defenders: v̄_a = 12 m/s vs 9.17 m/s. One
        // defender sits beside the path 300 m from the attackers: the lead peaks near γ = 300 and
        // falls on both sides, so a bisection on [γ_lo, γ_hi] that moves toward P when the lead is
        // short would miss the window.
        let defenders = [Vec3::new(-700.0, 30.0, 0.0)];
        let slots = [Vec3::ZERO];
        let mut p = problem(&defenders, &slots, Vec3::new(-1000.0, 0.0, 0.0), 5.0);
        p.attackers_max_speed_mps = 12.0;
        p.attackers_radius_m = 10.0;
        let s = GatheringSettings { lead_time_s: 10.0, ..GatheringSettings::default() };
        let plan = plan_gathering(&p, &s).unwrap();
        assert!(plan.feasible, "{plan:?}");
        assert!(plan.gamma_m < 300.0, "γ = {}", plan.gamma_m);
        let far_lead = lead_by_time_matrix(&p, &s, plan.gamma_range_m.1);
        assert!(far_lead < s.lead_time_s, "the far end must fail for this test to mean anything");
        assert_plan_consistent(&p, &s, &plan);
        assert_search_guarantee(&p, &s, &plan);
    }

    #[test]
    fn infeasible_plan_keeps_out_and_maximises_lead() {
        let defenders = default_defenders();
        let slots = disk_slots(20, 73.56);
        // Attackers 260 m from P on the far side from the defenders.
        let p = problem(&defenders, &slots, Vec3::new(-200.0, 80.0, 150.0), 73.56);
        let s = GatheringSettings::default();
        let plan = plan_gathering(&p, &s).unwrap();
        assert!(!plan.feasible);
        assert!(plan.candidates_evaluated < 120, "{} evaluations", plan.candidates_evaluated);
        assert_plan_consistent(&p, &s, &plan);
        assert_search_guarantee(&p, &s, &plan);
    }

    #[test]
    fn no_room_and_bad_inputs_are_errors() {
        let defenders = default_defenders();
        let slots = disk_slots(20, 73.56);
        let s = GatheringSettings::default();
        let p = problem(&defenders, &slots, Vec3::new(-100.0, 0.0, 0.0), 73.56);
        assert!(matches!(plan_gathering(&p, &s), Err(GatheringError::NoRoomOnPath { .. })));
        let p = problem(&defenders, &slots[..19], Vec3::new(-500.0, 0.0, 0.0), 73.56);
        assert!(matches!(plan_gathering(&p, &s), Err(GatheringError::Counts { defenders: 20, slots: 19 })));
        let p = problem(&defenders, &slots, Vec3::new(-500.0, 0.0, 0.0), 73.56);
        let bad = GatheringSettings { planning_margin: 1.5, ..s };
        let e = plan_gathering(&p, &bad).unwrap_err();
        assert!(e.to_string().starts_with("planning_margin = 1.5"), "{e}");
    }

    #[test]
    fn formation_time_is_the_exact_bottleneck_time() {
        let defenders = default_defenders();
        let slots = disk_slots(20, 73.56);
        let mut timer = FormationTimer::new();
        for (i, centre) in
            [Vec3::new(-200.0, 40.0, 60.0), Vec3::new(75.0, 0.0, 20.0), Vec3::new(0.0, 0.0, 300.0)]
                .into_iter()
                .enumerate()
        {
            let q = Quat::from_rotation_arc(Vec3::Z, Vec3::new(1.0, i as f64, -2.0).normalize());
            let cost = CostMatrix::from_fn(20, 20, |j, l| {
                rest_to_rest_time_s(defenders[j].distance(centre + q * slots[l]), 16.8, 0.2)
            })
            .unwrap();
            let exact = bottleneck_assignment(&cost).unwrap().max_cost;
            let t = timer.time_s(&defenders, &slots, centre, q, 16.8, 0.2).unwrap();
            assert!((t - exact).abs() < 1e-12 * exact, "{t} vs {exact}");
            assert_eq!(Some(t), defenders_time_to_formation_s(&defenders, &slots, centre, q, 16.8, 0.2));
        }
        assert_eq!(
            defenders_time_to_formation_s(&defenders, &slots[..3], Vec3::ZERO, Quat::IDENTITY, 16.8, 0.2),
            None
        );
    }
}
