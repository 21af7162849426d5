//! One deterministic run per outcome (`herded`, `breached`, `timeout`, `non_finite`) and per event
//! kind (phase change, net attached, contact, Condition 1 violation, stalled-phase warning; the
//! closed loop's team formed, team disbanded, re-planned and morph started), and a
//! checkpoint resumed bit for bit, also within the attackers' decision period (`docs/paper_map.md`, "Outcomes and fates", "Checkpoints").

use stringnet_math::Vec3;
use stringnet_sim::checkpoint::Checkpoint;
use stringnet_sim::mission::{Event, Mission, Outcome};
use stringnet_sim::outcome::Fate;
use stringnet_sim::phases::PhaseName;
use stringnet_sim::recorder::Recorder;
use stringnet_sim::scenario::{Scenario, load_scenario};
use stringnet_sim::world::NetState;

fn default_with(edit: impl Fn(&mut String)) -> Scenario {
    let mut text = load_scenario_text("default");
    edit(&mut text);
    Scenario::from_toml("edited", &text).expect("valid edited scenario")
}

fn load_scenario_text(name: &str) -> String {
    let (_, text) = stringnet_sim::scenario::BUNDLED.iter().find(|(n, _)| *n == name).expect("bundled");
    (*text).to_owned()
}

fn events_of(mission: &mut Mission) -> (Outcome, Vec<Event>) {
    let mut events = Vec::new();
    let outcome = mission.run(|_, r| events.extend(r.events.iter().cloned()));
    (outcome, events)
}

#[test]
fn default_run_is_herded_with_phase_and_net_events() {
    let mut mission = Mission::new(load_scenario("default").expect("bundled")).expect("mission");
    let (outcome, events) = events_of(&mut mission);
    assert_eq!(outcome, Outcome::Herded);
    assert!(mission.world.fates.iter().all(|f| f.fate == Fate::Herded && f.t_s.is_some()));
    let phases: Vec<PhaseName> = events
        .iter()
        .filter_map(|e| if let Event::PhaseChanged { to, .. } = e { Some(*to) } else { None })
        .collect();
    assert_eq!(phases, [PhaseName::Seeking, PhaseName::Enclosing, PhaseName::Herding]);
    let nets: Vec<NetState> = events
        .iter()
        .filter_map(|e| if let Event::NetAttached { state, .. } = e { Some(*state) } else { None })
        .collect();
    assert_eq!(nets, [NetState::Open, NetState::Closed]);
}

#[test]
fn an_attacker_that_reaches_p_breaches_and_ends_the_run_at_once() {
    // Straight-to-goal attackers starting 30 m outside P: no defence can gather in time.
    let scenario = default_with(|t| {
        *t = t.replace("[-450.0, 100.0, 150.0]", "[70.0, 0.0, 0.0]");
        t.push_str("\n[attackers.model]\nkind = \"straight_to_goal\"\n");
    });
    let mut mission = Mission::new(scenario).expect("mission");
    let (outcome, events) = events_of(&mut mission);
    assert_eq!(outcome, Outcome::Breached);
    let breached: Vec<usize> =
        mission.world.fates.iter().filter(|f| f.fate == Fate::Breached).map(|f| f.id).collect();
    assert_eq!(breached, [0]);
    assert!(mission.world.t_s < 30.0, "ends at once, at {} s", mission.world.t_s);
    assert!(matches!(events.last(), Some(Event::Finished { outcome: Outcome::Breached, .. })));
}

#[test]
fn t_max_ends_the_run_with_timeout_and_every_attacker_free() {
    let scenario = default_with(|t| *t = t.replace("t_max_s = 600.0", "t_max_s = 20.0"));
    let mut mission = Mission::new(scenario).expect("mission");
    let (outcome, _) = events_of(&mut mission);
    assert_eq!(outcome, Outcome::Timeout);
    assert!((mission.world.t_s - 20.0).abs() < 1e-9);
    assert!(mission.world.fates.iter().all(|f| f.fate == Fate::Free && f.t_s.is_none()));
}

#[test]
fn a_non_finite_state_ends_the_run_with_non_finite() {
    let mut mission = Mission::new(load_scenario("default").expect("bundled")).expect("mission");
    for _ in 0..10 {
        mission.step();
    }
    mission.world.attackers[2].velocity_mps = Vec3::new(f64::NAN, 0.0, 0.0);
    let report = mission.step();
    assert_eq!(report.finished, Some(Outcome::NonFinite));
    assert_eq!(mission.step(), Default::default(), "a finished mission does nothing");
}

#[test]
fn net_contacts_are_events_with_their_team() {
    let mut mission = Mission::new(load_scenario("straight-to-goal").expect("bundled")).expect("mission");
    let (outcome, events) = events_of(&mut mission);
    assert_eq!(outcome, Outcome::Herded);
    let onsets = events.iter().filter(|e| matches!(e, Event::Contact { .. })).count() as u64;
    assert!(onsets > 0);
    assert_eq!(onsets, mission.world.metrics.net_contacts);
    assert!(mission.world.metrics.net_contact_steps >= onsets);
}

#[test]
fn a_stretched_attached_edge_is_an_edge_violation_event() {
    let mut mission = Mission::new(load_scenario("default").expect("bundled")).expect("mission");
    while mission.world.teams[0].net.state != NetState::Open {
        mission.step();
    }
    let [j, k] = mission.world.teams[0].net.topology.edges[0];
    let away = mission.world.defenders[k].position_m - mission.world.defenders[j].position_m;
    mission.world.defenders[k].position_m += 200.0 * away.normalize();
    let report = mission.step();
    let violations: Vec<&Event> =
        report.events.iter().filter(|e| matches!(e, Event::EdgeViolation { .. })).collect();
    assert!(!violations.is_empty(), "{:?}", report.events);
    assert!(mission.world.metrics.edge_violations >= 1);
}

#[test]
fn a_stalled_phase_raises_a_warning_and_takes_its_fallback() {
    // With a 0.5 s stall time the slow final approach of gathering counts as no progress: the
    // warning is raised and the open net attaches within b_d (the fallback); the run goes on.
    let scenario =
        default_with(|t| *t = t.replace("record_every_s = 0.1", "record_every_s = 0.1\nstall_s = 0.5"));
    let mut mission = Mission::new(scenario).expect("mission");
    let (outcome, events) = events_of(&mut mission);
    let warnings: Vec<&String> = events
        .iter()
        .filter_map(|e| if let Event::Warning { message, .. } = e { Some(message) } else { None })
        .collect();
    assert!(
        warnings.iter().any(|m| m.contains("made no progress") && m.contains("fallback")),
        "{warnings:?}"
    );
    assert_eq!(mission.world.metrics.warnings, warnings.len() as u64);
    assert!(matches!(outcome, Outcome::Herded | Outcome::Timeout | Outcome::Breached), "{outcome:?}");
}

/// `name` run through, and again with a checkpoint (through JSON) once its clock reaches
/// `checkpoint_s` and resumed: the same recorded run.
fn assert_resumes_bit_for_bit(name: &str, checkpoint_s: f64) {
    let run_all = |mut m: Mission, mut rec: Recorder| {
        let outcome = m.run(|m, r| rec.observe(m, r));
        rec.finish(&m, outcome, 0.0)
    };
    let scenario = load_scenario(name).expect("bundled");
    let mission = Mission::new(scenario.clone()).expect("mission");
    let recorder = Recorder::new(&mission, true);
    let uninterrupted = run_all(mission, recorder);

    let mut mission = Mission::new(scenario).expect("mission");
    let mut recorder = Recorder::new(&mission, true);
    while mission.world.t_s < checkpoint_s {
        let report = mission.step();
        recorder.observe(&mission, &report);
    }
    let text = serde_json::to_string(&(mission.checkpoint(), &recorder)).expect("serialises");
    drop(mission);
    let (checkpoint, recorder): (Checkpoint, Recorder) = serde_json::from_str(&text).expect("parses");
    let resumed = run_all(Mission::resume(checkpoint).expect("resumes"), recorder);
    assert_eq!(resumed, uninterrupted, "{name}");
}

#[test]
fn a_checkpoint_resumes_bit_for_bit() {
    // Into herding, with net contacts under way.
    assert_resumes_bit_for_bit("straight-to-goal", 120.0);
}

#[test]
fn a_checkpoint_within_the_attackers_decision_period_resumes_bit_for_bit() {
    // Step 6003: three steps into a hold of the leader–follower swarm's 10-step decision period.
    assert_resumes_bit_for_bit("default", 60.025);
}

#[test]
fn the_leader_follower_swarm_holds_its_commands_between_decisions() {
    let mut mission = Mission::new(load_scenario("default").expect("bundled")).expect("mission");
    let mut decided = Vec::new();
    for step in 0..40 {
        mission.step();
        let inputs = mission.world.attacker_inputs_mps2.clone();
        if step % 10 == 0 {
            assert_ne!(Some(&inputs), decided.last(), "step {step}: a new decision");
            decided.push(inputs);
        } else {
            assert_eq!(Some(&inputs), decided.last(), "step {step}: held");
        }
    }
}

/// The closed loop's event kinds each come out of a run: the scripted red team's groups make
/// clusters that teams are formed for, disbanded and re-planned against (`team_formed`,
/// `team_disbanded`, `replanned` with its reason), and every closing net starts its morph
/// (`morph_started`) before it attaches closed. (`re_seek`, `guarding` and `defender_lost` come
/// from their own runs in `tests/mission.rs`.)
#[test]
fn the_closed_loops_event_kinds_are_produced() {
    let path = format!("{}/../../scenarios/adversarial/scripted.toml", env!("CARGO_MANIFEST_DIR"));
    let mut mission = Mission::new(load_scenario(&path).expect("scenario")).expect("mission");
    let (outcome, events) = events_of(&mut mission);
    assert_eq!(outcome, Outcome::Herded);
    let teams = mission.world.teams.len();
    let formed: Vec<_> = events
        .iter()
        .filter_map(|e| match e {
            Event::TeamFormed { team, .. } => Some(team.0),
            _ => None,
        })
        .collect();
    assert!(formed.len() >= 2 && formed.iter().all(|&k| k < teams), "teams formed: {formed:?}");
    assert!(events.iter().any(|e| matches!(e, Event::TeamDisbanded { team, .. } if team.0 < teams)));
    assert!(events.iter().any(
        |e| matches!(e, Event::Replanned { reason, .. } if reason == "off_course" || reason == "fell_behind")
    ));
    // Every closed net of a team started its morph first.
    for e in &events {
        if let Event::NetAttached { t_s, team, state: NetState::Closed, .. } = e {
            let morph = events.iter().find_map(|m| match m {
                Event::MorphStarted { t_s: t0, team: k } if k == team => Some(*t0),
                _ => None,
            });
            assert!(morph.is_some_and(|t0| t0 < *t_s), "team {team:?} closed at {t_s} s without a morph");
        }
    }
}

/// A world that has already ended steps no more: `run` returns its outcome at once, without a step
/// (a checkpoint edited to hold an outcome hung `resume`: every step returned an empty report, and
/// `run` waited for one that finishes).
#[test]
fn running_a_world_that_has_ended_returns_its_outcome_at_once() {
    let mut mission = Mission::new(load_scenario("default").expect("bundled")).expect("mission");
    mission.world.outcome = Some(Outcome::Timeout);
    let mut steps = 0;
    assert_eq!(mission.run(|_, _| steps += 1), Outcome::Timeout);
    assert_eq!((steps, mission.world.steps), (0, 0));
}
