//! The four phases of 3D-StringNet herding (paper §IV): the `Phase` of a team and the dispatch of
//! its guards, transitions, references, steering and integration to the phase's own module.
//!
//! 1. [`gathering`] — time-optimal straight-line references to the planar formation facing the
//!    attackers (paper §IV-1).
//! 2. [`seeking`] — the plane as a virtual rigid body driven toward the future hemisphere apex
//!    `r_ac − ρ_sn ẑ_body`, attitude by the quaternion regulator (paper eqs. 8–9).
//! 3. [`enclosing`] — hemisphere around the swarm with a ratchet centre, then the morph to the
//!    sphere (paper §IV-3, `docs/paper_map.md` "Enclosing").
//! 4. [`herding`] — a virtual agent carries the rigid sphere into `S` (paper §IV-4).
//!
//! Guards read the snapshot only ([`PhaseContext`]); a transition is applied at the step boundary
//! and re-plans once.

pub mod enclosing;
pub mod gathering;
pub mod herding;
pub mod seeking;
pub mod stall;

pub use enclosing::{Enclosing, closing_tolerance_m, ratchet_centre, smoothstep};
pub use gathering::Gathering;
pub use herding::{Herding, herding_accel};
pub use seeking::Seeking;

use crate::agent::AgentState;
use crate::derived::Derived;
use crate::mission::Event;
use crate::perception::{SensedAttacker, SwarmEstimate};
use crate::scenario::Scenario;
use crate::team::Team;
use crate::team_geometry::TeamGeometry;
use crate::tracking::Reference;
use serde::{Deserialize, Serialize};
use stringnet_math::dynamics::TimeStep;
use stringnet_math::{Quat, Vec3};

/// The phase names as written in outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseName {
    /// Phase 1.
    Gathering,
    /// Phase 2.
    Seeking,
    /// Phase 3.
    Enclosing,
    /// Phase 4.
    Herding,
    /// The run has ended.
    Done,
}

impl PhaseName {
    /// The name as written in `trajectory.csv` and `events.json`.
    pub fn as_str(self) -> &'static str {
        match self {
            PhaseName::Gathering => "gathering",
            PhaseName::Seeking => "seeking",
            PhaseName::Enclosing => "enclosing",
            PhaseName::Herding => "herding",
            PhaseName::Done => "done",
        }
    }
}

/// A team's phase and its state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "name", rename_all = "snake_case")]
pub enum Phase {
    /// Phase 1.
    Gathering(Gathering),
    /// Phase 2: the virtual rigid body.
    Seeking(Seeking),
    /// Phase 3.
    Enclosing(Enclosing),
    /// Phase 4.
    Herding(Herding),
    /// Finished.
    Done,
}

impl Phase {
    /// The phase's name.
    pub fn name(&self) -> PhaseName {
        match self {
            Phase::Gathering(_) => PhaseName::Gathering,
            Phase::Seeking(_) => PhaseName::Seeking,
            Phase::Enclosing(_) => PhaseName::Enclosing,
            Phase::Herding(_) => PhaseName::Herding,
            Phase::Done => PhaseName::Done,
        }
    }
}

/// A phase transition decided from the snapshot, applied at the step boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// The open net attaches; the plane becomes a virtual body.
    ToSeeking,
    /// The one-sided seeking end test passed; the hemisphere forms around the swarm.
    ToEnclosing,
    /// Every defender is within `b_close` of its hemisphere slot: the morph to the sphere begins.
    StartMorph,
    /// The closed net attaches; the herding agent takes over.
    ToHerding,
    /// The closed net would not hold every member of the cluster: the sphere morphs back to the
    /// hemisphere (`docs/paper_map.md`, "Re-seeking").
    Reopen,
    /// The sphere is back to the hemisphere: it becomes a plane body again and seeks
    /// (`docs/paper_map.md`, "Closed-loop defence").
    ReSeek,
    /// After a defender's loss every member is at its new slot: the whole closed net attaches again.
    Remeshed,
}

/// What a phase may read: the frozen snapshot of the step and what was derived once.
#[derive(Debug, Clone, Copy)]
pub struct PhaseContext<'a> {
    /// The validated scenario.
    pub scenario: &'a Scenario,
    /// What was derived from it once.
    pub derived: &'a Derived,
    /// The team's net geometry.
    pub geometry: &'a TeamGeometry,
    /// Simulated time [s] at the start of the step.
    pub t_s: f64,
    /// The defenders' estimate of the team's attackers (its cluster; the whole swarm for the
    /// paper's one team).
    pub estimate: SwarmEstimate,
    /// Every defender's state [world], by defender id.
    pub defenders: &'a [AgentState],
    /// Every attacker's state [world], by attacker id.
    pub attackers: &'a [AgentState],
    /// What the defenders sense of the team's cluster (its members only).
    pub cluster_sensed: &'a [SensedAttacker],
    /// By attacker id: held by a closed net or no longer free (what a closing net may not take).
    pub held: &'a [bool],
    /// Where in `S` the team would herd its cluster if it closed now (`S`'s centre for the one
    /// team; spread apart for several, `docs/paper_map.md`, "Closed-loop defence").
    pub herding_goal_m: Vec3,
    /// Where the team guards `P` instead of herding on, if it does (a herding team, against a
    /// cluster nobody else can take; `docs/paper_map.md`, "Guarding").
    pub guard_point_m: Option<Vec3>,
}

/// The formation's centre as written in `trajectory.csv` (role `centre`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CentreState {
    /// Position [m; world].
    pub position_m: Vec3,
    /// Velocity [m/s; world].
    pub velocity_mps: Vec3,
    /// Commanded acceleration [m/s²; world].
    pub accel_cmd_mps2: Vec3,
    /// Attitude `world_from_body`.
    pub world_from_body: Quat,
}

/// Buffers the enclosing references reuse every step (not state).
#[derive(Debug, Clone, Default)]
pub struct SlotScratch {
    /// Slots at the current azimuth scale [m; body].
    pub slots_in_body: Vec<Vec3>,
    /// Slots a little behind it on the morph (for the slots' velocity) [m; body].
    pub slots_behind_in_body: Vec<Vec3>,
}

/// Watches the team's progress in its phase; on the step the phase stalls (no progress for
/// `time.stall_s`) returns the `warning` that says so and which fallback the guard now takes.
pub fn watch_progress(team: &mut Team, ctx: &PhaseContext<'_>) -> Option<Event> {
    let progress_m = match &team.phase {
        Phase::Gathering(g) => g.progress_m(team, ctx)?,
        Phase::Seeking(s) => s.progress_m(ctx),
        Phase::Enclosing(e) => e.progress_m(team, ctx),
        // A team at its goal in S holds it (waiting for the other teams), and a team that guards
        // holds its guard point: not a stall.
        Phase::Herding(h)
            if ctx.guard_point_m.is_some()
                || h.position_m.distance(h.goal_m) <= ctx.scenario.config.stringnet.tracking_error_m =>
        {
            return None;
        }
        Phase::Herding(h) => h.position_m.distance(h.goal_m),
        Phase::Done => return None,
    };
    let stall_s = ctx.scenario.config.time.stall_s;
    if !team.stall.observe(progress_m, ctx.t_s, stall_s) {
        return None;
    }
    let fallback = match &team.phase {
        Phase::Gathering(_) => "the open net attaches once every member is within b_d of its slot",
        Phase::Seeking(_) => "enclosing begins from where the plane is",
        Phase::Enclosing(e) if e.morph_start_s.is_none() => "the morph to the sphere begins",
        _ => "none (the phase goes on)",
    };
    Some(Event::Warning {
        t_s: ctx.t_s,
        message: format!(
            "team {}: {} made no progress ({:.1} m) for {stall_s} s; fallback: {fallback}",
            team.id.0,
            team.phase.name().as_str(),
            team.stall.best_m.unwrap_or(progress_m),
        ),
    })
}

/// The team's phase guard: `Some` when the phase ends (or changes its state) at this step.
pub fn guard(team: &Team, ctx: &PhaseContext<'_>) -> Option<Transition> {
    match &team.phase {
        Phase::Gathering(g) => g.guard(team, ctx),
        Phase::Seeking(s) => s.guard(team, ctx),
        Phase::Enclosing(e) => e.guard(team, ctx),
        Phase::Herding(h) => h.guard(team, ctx),
        Phase::Done => None,
    }
}

/// Applies `transition` at the step boundary: attaches nets, sets up the next phase's state and
/// records the phase's entry time.
pub fn apply(team: &mut Team, transition: Transition, ctx: &PhaseContext<'_>, events: &mut Vec<Event>) {
    let t = ctx.t_s;
    let next = match (&team.phase, transition) {
        (Phase::Gathering(_), Transition::ToSeeking) => {
            let Some(plan) = &team.plan else { return };
            let seeking = Seeking::from_plan(plan);
            team.attach_net(crate::world::NetState::Open, &ctx.geometry.formations, t, events);
            Phase::Seeking(seeking)
        }
        (Phase::Seeking(s), Transition::ToEnclosing) => Phase::Enclosing(s.to_enclosing(ctx)),
        (Phase::Enclosing(e), Transition::StartMorph) => {
            events.push(Event::MorphStarted { t_s: t, team: team.id });
            Phase::Enclosing(e.with_morph_started(t))
        }
        (Phase::Enclosing(e), Transition::Reopen) => {
            events.push(Event::ReSeek { t_s: t, team: team.id });
            Phase::Enclosing(e.with_reopen_started(t))
        }
        (Phase::Enclosing(e), Transition::ReSeek) => {
            Phase::Seeking(Seeking::from_enclosing(e, ctx.geometry.rho_sn_m, t))
        }
        (Phase::Herding(_), Transition::Remeshed) => {
            team.attach_net(crate::world::NetState::Closed, &ctx.geometry.formations, t, events);
            team.remesh_pending = false;
            return;
        }
        (Phase::Enclosing(e), Transition::ToHerding) => {
            let herding = e.to_herding(t, ctx.herding_goal_m);
            let committed = e.committed.clone();
            team.attach_net(crate::world::NetState::Closed, &ctx.geometry.formations, t, events);
            team.record_enclosure(ctx.defenders, ctx.attackers, ctx.held, &committed, t, events);
            team.phase_times.closed = Some(t);
            Phase::Herding(herding)
        }
        _ => return,
    };
    let (from, to) = (team.phase.name(), next.name());
    team.stall = stall::StallMonitor::new(t);
    if from != to {
        events.push(Event::PhaseChanged { t_s: t, team: team.id, from, to });
        team.phase_times.enter(to, t);
    }
    team.phase = next;
}

/// The virtual formation's own command for this step (before the defenders' references, so the
/// slots' acceleration feedforward is this step's).
pub fn steer(team: &mut Team, ctx: &PhaseContext<'_>) {
    match &mut team.phase {
        Phase::Seeking(s) => s.steer(ctx),
        Phase::Enclosing(e) => e.steer(ctx),
        Phase::Herding(h) => h.steer(ctx),
        Phase::Gathering(_) | Phase::Done => {}
    }
}

/// Each team member's reference for this step into `refs` (indexed by defender id).
pub fn write_references(
    team: &Team,
    ctx: &PhaseContext<'_>,
    scratch: &mut SlotScratch,
    refs: &mut [Reference],
) {
    match &team.phase {
        Phase::Gathering(g) => g.write_references(team, ctx, refs),
        Phase::Seeking(s) => s.write_references(team, ctx, refs),
        Phase::Enclosing(e) => e.write_references(team, ctx, scratch, refs),
        Phase::Herding(h) => h.write_references(team, ctx, refs),
        Phase::Done => {}
    }
}

/// Advances the phase's own virtual body (seeking) or agent (herding) by one step.
pub fn integrate(phase: &mut Phase, drag_coeff: f64, dt: TimeStep) {
    match phase {
        Phase::Seeking(s) => s.integrate(drag_coeff, dt),
        Phase::Herding(h) => h.integrate(drag_coeff, dt),
        Phase::Gathering(_) | Phase::Enclosing(_) | Phase::Done => {}
    }
}

/// The team's formation centre for `trajectory.csv`: the gathering centre, the virtual body, the
/// enclosing centre or the herding agent (after the end: where it was when the run ended).
pub fn centre(team: &Team) -> CentreState {
    let fixed = |position_m, velocity_mps, world_from_body| CentreState {
        position_m,
        velocity_mps,
        accel_cmd_mps2: Vec3::ZERO,
        world_from_body,
    };
    match &team.phase {
        Phase::Gathering(_) | Phase::Done => match (&team.last_centre, &team.plan) {
            (Some(c), _) => *c,
            (None, Some(plan)) => fixed(plan.centre_m, Vec3::ZERO, plan.world_from_body),
            // Holding before the swarm is sensed: no formation yet.
            (None, None) => fixed(Vec3::ZERO, Vec3::ZERO, Quat::IDENTITY),
        },
        Phase::Seeking(s) => s.centre(),
        Phase::Enclosing(e) => fixed(e.centre_m, e.centre_velocity_mps, e.world_from_body),
        Phase::Herding(h) => h.centre(),
    }
}
