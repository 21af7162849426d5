//! Full runs of the bundled scenarios with the invariants of issue 5 checked at every step:
//! input and speed bounds, Condition 1 on attached edges, no attacker through an attached face
//! (judged in the face's moving frame), no attacker in `P`, defenders' separation, outcome, and
//! byte-identical outputs for the same seed.

use stringnet_math::Vec3;
use stringnet_math::avoidance::DEFENDER_MIN_SEPARATION_M;
use stringnet_math::enclosing_ball::min_enclosing_ball;
use stringnet_math::geometry::{point_crosses_moving_triangle, point_inside_closed_net};
use stringnet_sim::defence::DisbandReason;
use stringnet_sim::mission::{Event, Mission, Outcome};
use stringnet_sim::outcome::{AttackerFate, Fate};
use stringnet_sim::phases::enclosing::CENTRE_SPEED_FACTOR;
use stringnet_sim::phases::{Phase, PhaseName};
use stringnet_sim::recorder::Recorder;
use stringnet_sim::scenario::{BUNDLED, Scenario, load_scenario};
use stringnet_sim::world::NetState;

/// Defender–defender safety distance [m]: the authors' `rhoD_safe` (`docs/paper_map.md`).
const DEFENDER_SAFETY_M: f64 = 4.02;

/// `|v| < v̄` holds exactly in the dynamics; at full thrust for tens of seconds `tanh(λ0 t)` rounds
/// to 1 and RK4 lands within a few ulps of v̄, so the check allows that rounding and no more.
const SPEED_ROUNDING: f64 = 1.0 + 1e-12;

/// What a run did, with every invariant violation found along the way.
struct Checked {
    outcome: Outcome,
    violations: Vec<String>,
    contacts: u64,
    fates: Vec<AttackerFate>,
    in_safe_area_at_end: Vec<bool>,
    gathering_infeasible: bool,
    min_gap_to_p_m: f64,
    /// Whether the defence saw the swarm evade (and kept beaters).
    evasive: bool,
}

fn run_checked(name: &str) -> Checked {
    run_checked_scenario(load_scenario(name).expect("bundled scenario"))
}

fn run_checked_scenario(scenario: Scenario) -> Checked {
    run_checked_allowing(scenario, &[])
}

/// [`run_checked_scenario`], except that violations (warnings included) whose message contains
/// one of `allowed` (documented fallbacks and limitations) are not recorded.
fn run_checked_allowing(scenario: Scenario, allowed: &[&str]) -> Checked {
    let mut mission = Mission::new(scenario).expect("mission");
    let cfg = mission.scenario.config.clone();
    let (ud, ua) = (cfg.defenders.max_accel_mps2, cfg.attackers.max_accel_mps2);
    let (vd, va) =
        (mission.scenario.defender_limits.max_speed_mps(), mission.scenario.attacker_limits.max_speed_mps());
    let p = Vec3::from_array(cfg.protected_area.centre_m);
    let limit = cfg.stringnet.max_edge_m;
    // Teams whose slots are closer than the authors' safety distance (N ≳ 150 at the default
    // ratio) keep the fitted avoidance's R_min instead (docs/paper_map.md, "Mission structure").
    let safety_m = if mission.derived.geometry.formations.min_slot_separation_m() < DEFENDER_SAFETY_M + 1.0 {
        DEFENDER_MIN_SEPARATION_M
    } else {
        DEFENDER_SAFETY_M
    };
    let mut violations = Vec::new();
    let mut prev_attackers: Vec<Vec3> = mission.world.attackers.iter().map(|a| a.position_m).collect();
    let mut prev_defenders: Vec<Vec3> = mission.world.defenders.iter().map(|d| d.position_m).collect();
    let mut prev_net_states: Vec<NetState> = mission.world.teams.iter().map(|t| t.net.state).collect();
    // The enclosing centre of each team on the previous step, while it enclosed.
    let mut prev_enclosing_centres: Vec<Option<Vec3>> = Vec::new();
    let max_centre_step_m = CENTRE_SPEED_FACTOR * va * cfg.time.dt_s * (1.0 + 1e-9);
    let s_centre = Vec3::from_array(cfg.safe_area.centre_m);
    let mut contact_steps_before = 0;
    let mut last_contact_s = f64::NEG_INFINITY;
    let outcome = mission.run(|m, report| {
        let w = &m.world;
        let t = w.t_s;
        if w.metrics.net_contact_steps > contact_steps_before {
            last_contact_s = t;
        }
        contact_steps_before = w.metrics.net_contact_steps;
        let mut fail = |what: String| {
            if violations.len() < 20 && !allowed.iter().any(|a| what.contains(a)) {
                violations.push(format!("t = {t:.2}: {what}"));
            }
        };
        for (j, (d, u)) in w.defenders.iter().zip(&w.defender_inputs_mps2).enumerate() {
            if u.length() > ud * (1.0 + 1e-12) {
                fail(format!("defender {j} input {} > ū_d", u.length()));
            }
            if d.velocity_mps.length() > vd * SPEED_ROUNDING {
                fail(format!("defender {j} speed {} ≥ v̄_d", d.velocity_mps.length()));
            }
        }
        for (i, (a, u)) in w.attackers.iter().zip(&w.attacker_inputs_mps2).enumerate() {
            if u.length() > ua * (1.0 + 1e-12) {
                fail(format!("attacker {i} input {} > ū_a", u.length()));
            }
            // An attacker a net carries moves with the net's face (docs/paper_map.md, "Contacts
            // keep the state consistent"): within 1 s of a contact the bound is the defenders'
            // (drag brings it back below v̄_a).
            let bound = if t - last_contact_s <= 1.0 { vd } else { va };
            if a.velocity_mps.length() > bound * SPEED_ROUNDING {
                fail(format!("attacker {i} speed {} ≥ {bound}", a.velocity_mps.length()));
            }
            if a.position_m.distance(p) <= cfg.protected_area.radius_m {
                fail(format!("attacker {i} inside P"));
            }
        }
        for (j, a) in w.defenders.iter().enumerate() {
            for (k, b) in w.defenders.iter().enumerate().skip(j + 1) {
                if a.position_m.distance(b.position_m) < safety_m {
                    fail(format!("defenders {j} and {k} closer than {safety_m} m"));
                }
            }
        }
        let corners: Vec<Vec3> = w.defenders.iter().map(|d| d.position_m).collect();
        for (k, team) in w.teams.iter().enumerate() {
            let net = &team.net;
            for e in &net.topology.edges {
                let length = corners[e[0]].distance(corners[e[1]]);
                if length >= limit {
                    fail(format!("team {k}: attached edge {e:?} is {length:.2} m ≥ R̄_sb"));
                }
            }
            // No attacker through an attached face over this step, in the face's moving frame
            // (skipped on the step a net attaches: the net did not exist at the step's start).
            if net.state != NetState::None && Some(&net.state) == prev_net_states.get(k) {
                for (i, a) in w.attackers.iter().enumerate() {
                    for f in &net.topology.faces {
                        let tri0 = f.map(|l| prev_defenders[l]);
                        let tri1 = f.map(|l| corners[l]);
                        if point_crosses_moving_triangle(prev_attackers[i], a.position_m, tri0, tri1)
                            .is_some()
                        {
                            let holder = w.teams.iter().position(|t| {
                                t.id.0 != k && t.enclosed.contains(&i) && matches!(t.phase, Phase::Herding(_))
                            });
                            match holder {
                                Some(j) => fail(format!(
                                    "attacker {i}, held by team {j}, {CARRIED_THROUGH} face {f:?} of team {k}"
                                )),
                                None => fail(format!("attacker {i} crossed face {f:?} of team {k}")),
                            }
                        }
                    }
                }
            }
            if net.state == NetState::Closed {
                for &i in &team.enclosed {
                    let inside =
                        point_inside_closed_net(w.attackers[i].position_m, &corners, &net.topology.faces);
                    if !inside {
                        fail(format!("attacker {i} enclosed by team {k} is outside its closed net"));
                    }
                }
            }
            // State consistency: every member holds its own slot of the team's formation (a net
            // with a hole after a loss holds all but one), and no lost defender is in a team.
            let mut slots = team.slot_of_member.clone();
            slots.sort_unstable();
            slots.dedup();
            let n_slots = m.team_geometry(team.id).map_or(0, |g| g.formations.n);
            if slots.len() != team.members.len() || slots.iter().any(|&l| l >= n_slots) {
                fail(format!("team {k}: slot assignment is not one slot per member"));
            }
            if team.members.iter().chain(&team.reserves).any(|&j| w.defence.lost[j]) {
                fail(format!("team {k} keeps a lost defender"));
            }
            // The enclosing slots never jump: their centre moves at most CENTRE_SPEED_FACTOR v̄_a.
            if let (Phase::Enclosing(e), Some(Some(before))) = (&team.phase, prev_enclosing_centres.get(k)) {
                let step_m = e.centre_m.distance(*before);
                if step_m > max_centre_step_m {
                    fail(format!("team {k}: enclosing centre moved {step_m:.3} m in one step"));
                }
            }
        }
        // Fates agree with the state: a herded attacker is in S and held by the team named.
        for (i, f) in w.fates.iter().enumerate() {
            if f.id != i {
                fail(format!("fate {i} names attacker {}", f.id));
            }
            if f.fate == Fate::Herded {
                let held = f.team.and_then(|t| w.teams.get(t.0)).is_some_and(|t| t.enclosed.contains(&i));
                if !held || w.attackers[i].position_m.distance(s_centre) >= cfg.safe_area.radius_m {
                    fail(format!("attacker {i} is herded but not in S inside its team's net"));
                }
            }
        }
        for e in &report.events {
            if let Event::EdgeViolation { .. } | Event::Warning { .. } = e {
                fail(format!("event {e:?}"));
            }
        }
        prev_attackers = w.attackers.iter().map(|a| a.position_m).collect();
        prev_defenders = corners;
        prev_net_states = w.teams.iter().map(|t| t.net.state).collect();
        prev_enclosing_centres = w
            .teams
            .iter()
            .map(|t| match &t.phase {
                Phase::Enclosing(e) => Some(e.centre_m),
                _ => None,
            })
            .collect();
    });
    let s = Vec3::from_array(cfg.safe_area.centre_m);
    Checked {
        outcome,
        violations,
        contacts: mission.world.metrics.net_contacts,
        fates: mission.world.fates.clone(),
        in_safe_area_at_end: mission
            .world
            .attackers
            .iter()
            .map(|a| a.position_m.distance(s) < cfg.safe_area.radius_m)
            .collect(),
        gathering_infeasible: mission.world.gathering_infeasible,
        min_gap_to_p_m: mission.world.metrics.min_attacker_gap_to_p_m,
        evasive: mission.world.defence.evasive,
    }
}

fn assert_herded_cleanly(name: &str) -> Checked {
    let c = run_checked(name);
    assert!(c.violations.is_empty(), "{name}: invariants violated:\n{}", c.violations.join("\n"));
    assert_eq!(c.outcome, Outcome::Herded, "{name}");
    assert!(c.fates.iter().all(|f| f.fate == Fate::Herded), "{name}: not every attacker herded");
    assert!(c.in_safe_area_at_end.iter().all(|e| *e), "{name}: not all inside S at the end");
    // None of the non-adversarial swarms evades: no team keeps beaters, the runs are the paper's
    // closed loop as before (docs/paper_map.md, "Beaters").
    assert!(!c.evasive, "{name}: seen to evade");
    c
}

#[test]
fn default_scenario_is_herded_with_every_invariant_held() {
    let c = assert_herded_cleanly("default");
    assert!(!c.gathering_infeasible);
}

#[test]
fn straight_to_goal_attackers_press_on_the_net_but_never_pass_it() {
    let c = assert_herded_cleanly("straight-to-goal");
    assert!(c.contacts > 0, "non-risk-averse attackers must touch the net");
}

#[test]
fn attackers_from_above_are_herded() {
    assert_herded_cleanly("from-above");
}

#[test]
fn attackers_from_below_are_herded() {
    assert_herded_cleanly("from-below");
}

#[test]
fn head_on_attackers_are_herded() {
    assert_herded_cleanly("head-on");
}

#[test]
fn close_start_is_flagged_infeasible_and_still_herded() {
    let c = assert_herded_cleanly("close-start");
    assert!(c.gathering_infeasible, "the close start must be flagged gathering_infeasible");
}

#[test]
fn twelve_defenders_herd_four_attackers() {
    assert_herded_cleanly("twelve-vs-four");
}

#[test]
fn s_behind_p_is_herded_around_p() {
    // issue 9: with S on the far side of P the closed net was driven straight through P.
    let c = assert_herded_cleanly("s-behind-p");
    assert!(c.min_gap_to_p_m > 10.0, "closest approach to P {} m", c.min_gap_to_p_m);
}

#[test]
fn minimum_team_is_herded_with_condition_1_at_every_step() {
    let scenario = load_scenario("minimum-team").expect("bundled");
    assert_eq!(scenario.n_defenders(), scenario.min_defenders, "the fewest the validator accepts");
    assert_herded_cleanly("minimum-team");
}

#[test]
fn swarm_beyond_sensing_range_is_waited_for_then_herded() {
    // issue 9: a swarm outside the sensing range at t = 0 was refused.
    let mission = Mission::new(load_scenario("beyond-sensing").expect("bundled")).expect("accepted");
    assert!(!mission.world.swarm_sensed, "no attacker may be sensed at t = 0");
    assert!(mission.world.teams[0].plan.is_none(), "no gathering plan before the swarm is sensed");
    assert_herded_cleanly("beyond-sensing");
}

/// The default scenario's TOML with 13 defenders on the grid (R_rel(13) ρ_sn ≥ R̄_sb at the default
/// ratio: the net is formed by 12, one is a reserve).
fn default_with_thirteen_defenders() -> String {
    let mut text = BUNDLED[0].1.to_owned();
    let start = text.find("[defenders]").expect("section");
    let from = start + text[start..].find("positions_m = [").expect("positions");
    let to = from + text[from..].find("\n]\n").expect("end") + 3;
    let positions: String =
        (0..13).map(|k| format!("  [{}.0, {}.0, 20.0],\n", 45 + 15 * (k / 4), -25 + 15 * (k % 4))).collect();
    text.replace_range(from..to, &format!("positions_m = [\n{positions}]\n"));
    text
}

#[test]
fn a_team_whose_sphere_breaks_condition_1_keeps_reserves() {
    // 13 defenders at the default ratio: R_rel(13) ρ_sn ≥ R̄_sb, so the net is formed by 12.
    let text = default_with_thirteen_defenders();
    let scenario = Scenario::from_toml("thirteen", &text).expect("13 defenders are accepted");
    let mission = Mission::new(scenario.clone()).expect("mission");
    let team = &mission.world.teams[0];
    assert_eq!((team.members.len(), team.reserves.len()), (12, 1));
    let c = run_checked_scenario(scenario);
    assert!(c.violations.is_empty(), "{}", c.violations.join("\n"));
    assert_eq!(c.outcome, Outcome::Herded);
}

/// The thirteen-defender team (12 in the net, 1 reserve) losing a member of its closed net while
/// it herds: the reserve takes the slot and the whole closed net attaches again.
#[test]
fn a_reserve_takes_the_slot_of_a_defender_lost_from_a_closed_net() {
    let mut text = default_with_thirteen_defenders();
    text.push_str("\n[[faults]]\ndefender = 5\nat_s = 85.0\n");
    let scenario = Scenario::from_toml("thirteen-with-a-fault", &text).expect("scenario");
    let mut mission = Mission::new(scenario.clone()).expect("mission");
    let mut lost_at = None;
    let mut reattached_at = None;
    mission.run(|_, report| {
        for e in &report.events {
            match e {
                Event::DefenderLost { t_s, defender: 5, team: Some(_) } => lost_at = Some(*t_s),
                Event::NetAttached { t_s, state: NetState::Closed, .. } if lost_at.is_some() => {
                    reattached_at.get_or_insert(*t_s);
                }
                _ => {}
            }
        }
    });
    let team = mission.world.teams.iter().find(|t| !t.members.is_empty()).expect("a team");
    assert!(
        lost_at.is_some() && reattached_at.is_some(),
        "lost at {lost_at:?}, re-attached at {reattached_at:?}"
    );
    assert!(!team.has_defender(5) && team.members.contains(&12) && team.reserves.is_empty());
    let c = run_checked_scenario(scenario);
    assert!(c.violations.is_empty(), "{}", c.violations.join("\n"));
    assert_eq!(c.outcome, Outcome::Herded);
}

#[test]
fn two_defenders_lost_mid_mission_are_replaced_and_the_swarm_is_herded() {
    let scenario = load_scenario("two-defenders-lost").expect("bundled");
    let mut mission = Mission::new(scenario).expect("mission");
    let mut kinds = Vec::new();
    mission.run(|_, report| {
        for e in &report.events {
            match e {
                Event::DefenderLost { .. } => kinds.push("lost"),
                Event::TeamDisbanded { .. } => kinds.push("disbanded"),
                Event::TeamFormed { .. } => kinds.push("formed"),
                _ => {}
            }
        }
    });
    // The first loss (seeking/enclosing) re-forms the team with the 19 left; the second (closed
    // net, no reserve) leaves a hole.
    assert_eq!(kinds, ["lost", "disbanded", "formed", "lost"]);
    assert_eq!(mission.world.defence.lost.iter().filter(|l| **l).count(), 2);
    assert_herded_cleanly("two-defenders-lost");
}

/// The adversarial scenarios the closed-loop defence herds, with every invariant (of every team's
/// net) held at every step.
fn adversarial(name: &str) -> Scenario {
    let path = format!("{}/../../scenarios/adversarial/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    load_scenario(&path).expect("adversarial scenario")
}

/// A stalled phase is a warning with a documented fallback, part of the closed loop against the
/// adversarial swarms; every other invariant holds.
const STALL_WARNING: &str = "made no progress";

/// A known limitation (`docs/paper_map.md`, "Adversarial table"): two herding teams' nets that
/// meet in `S` pass through each other (nets stop attackers, not defenders), and an attacker one
/// of them holds is carried through the other's face.
const CARRIED_THROUGH: &str = "carried through another net:";

fn assert_adversarial_herded(name: &str) -> Mission {
    let c = run_checked_allowing(adversarial(name), &[STALL_WARNING, CARRIED_THROUGH]);
    assert!(c.violations.is_empty(), "{name}: invariants violated:\n{:?}", c.violations);
    assert_eq!(c.outcome, Outcome::Herded, "{name}");
    assert!(c.fates.iter().all(|f| f.fate == Fate::Herded), "{name}: not every attacker herded");
    let mut mission = Mission::new(adversarial(name)).expect("mission");
    mission.run(|_, _| {});
    mission
}

/// The evading swarm of the bundled scenarios that the defence does not herd yet (`altitude`,
/// since the incumbents' reserves are released: it climbs out of the sensing zone;
/// `docs/paper_map.md`, "Adversarial table") is held off: no attacker reaches `P` or gets through a
/// net, every bound and Condition 1 held (with the known limitation [`CARRIED_THROUGH`] of several
/// nets in `S`, as for every multi-team run).
#[test]
fn an_evading_swarm_not_yet_herded_is_held_off_with_every_invariant_held() {
    let c = run_checked_allowing(adversarial("altitude"), &[STALL_WARNING, CARRIED_THROUGH]);
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    assert_eq!(c.outcome, Outcome::Timeout);
    assert!(c.min_gap_to_p_m > 0.0);
}

/// The bundled `evade` is herded with every invariant held (`docs/paper_map.md`, "Adversarial
/// table"; a timeout before the eighth session's close test and incumbent teams).
#[test]
fn an_evading_swarm_is_herded() {
    assert_adversarial_herded("evade");
}

/// A net designed for a part of the swarm closes on that part once every member is inside it and
/// the part's smallest enclosing ball is within ρ_ac, also when that ball is wider than the radius
/// the net was designed for: the close test's bound is ρ_ac, and whether the part fits the net is
/// the insideness test's to say (`docs/paper_map.md`, "The close test's spread"). Every invariant
/// holds. The fixture is the battery episode whose net, refused at 133.5 s before, re-sought.
#[test]
fn a_part_wider_than_its_nets_design_is_closed_on_once_every_member_is_inside() {
    let scenario = || Scenario::from_toml("part-close", include_str!("data/part-close.toml")).expect("valid");
    let c = run_checked_allowing(scenario(), &[STALL_WARNING, CARRIED_THROUGH]);
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    let mut mission = Mission::new(scenario()).expect("mission");
    let mut wider_closes = 0;
    mission.run(|m, report| {
        for e in &report.events {
            let Event::PhaseChanged { team, to: PhaseName::Herding, .. } = e else { continue };
            let t = &m.world.teams[team.0];
            let held: Vec<Vec3> = t.enclosed.iter().map(|&i| m.world.attackers[i].position_m).collect();
            // A net closed on a part out of sight holds nothing ("Empty closed nets").
            let Some(ball) = min_enclosing_ball(&held) else { continue };
            if ball.radius_m > t.design.swarm_radius_m {
                wider_closes += 1;
            }
        }
    });
    assert!(wider_closes > 0, "no net closed on a part wider than its design: the test tests nothing");
}

/// `World::free_out_of_sight` lists exactly the free attackers outside the sensing zone (a ball of
/// `defenders.sensing_radius_m` around `P`'s centre): the bundled `altitude` ends with its free
/// attackers out of sight above it; stopped at 150 s, its free attackers are all in sight.
#[test]
fn the_free_attackers_out_of_sight_are_the_free_ones_outside_the_sensing_zone() {
    let text = include_str!("../../../scenarios/adversarial/altitude.toml");
    let early = text.replace("t_max_s = 600.0", "t_max_s = 150.0");
    for (name, text, some_beyond) in [("altitude", text, true), ("altitude-150s", early.as_str(), false)] {
        let scenario = Scenario::from_toml(name, text).expect("valid");
        let (centre_m, radius_m) = (
            Vec3::from_array(scenario.config.protected_area.centre_m),
            scenario.config.defenders.sensing_radius_m,
        );
        let mut mission = Mission::new(scenario).expect("mission");
        mission.run(|_, _| {});
        let w = &mission.world;
        let beyond: Vec<usize> = (0..w.attackers.len())
            .filter(|&i| {
                w.fates[i].fate == Fate::Free && w.attackers[i].position_m.distance(centre_m) > radius_m
            })
            .collect();
        assert_eq!(w.free_out_of_sight(), beyond, "{name}");
        let free = w.fates.iter().filter(|f| f.fate == Fate::Free).count();
        assert!(free > 0 && beyond.is_empty() != some_beyond, "{name}: beyond {beyond:?} of {free} free");
    }
}

/// `World::free_in_closed_net` lists exactly the free attackers inside an attached closed net of a
/// team (checked on the net's faces at the end): the bundled `evade` stopped at 400 s holds
/// attacker 3 in a closed net on its way to `S`; the bundled `altitude` ends with no free attacker
/// in a net.
#[test]
fn the_free_attackers_in_a_closed_net_are_the_free_ones_inside_one() {
    let stopped = include_str!("../../../scenarios/adversarial/evade.toml")
        .replace("t_max_s = 600.0", "t_max_s = 400.0");
    let altitude = include_str!("../../../scenarios/adversarial/altitude.toml");
    for (name, text, some_held) in [("evade-400s", stopped.as_str(), true), ("altitude", altitude, false)] {
        let mut mission = Mission::new(Scenario::from_toml(name, text).expect("valid")).expect("mission");
        mission.run(|_, _| {});
        let w = &mission.world;
        let corners: Vec<Vec3> = w.defenders.iter().map(|d| d.position_m).collect();
        let in_a_net = |p: Vec3| {
            w.teams.iter().any(|t| {
                !t.members.is_empty()
                    && t.net.state == NetState::Closed
                    && point_inside_closed_net(p, &corners, &t.net.topology.faces)
            })
        };
        let inside: Vec<usize> = (0..w.attackers.len())
            .filter(|&i| w.fates[i].fate == Fate::Free && in_a_net(w.attackers[i].position_m))
            .collect();
        assert_eq!(w.free_in_closed_net(), inside, "{name}");
        assert_eq!(!inside.is_empty(), some_held, "{name}: {inside:?}");
    }
}

/// `World::free_untaken` lists the free attackers in sight and in no closed net whose cluster no
/// team takes. In the fixture (a swarm split in three groups against 13 defenders) two teams take
/// two groups and every defender is in one of them, so the third group, attackers 1 and 4, is
/// left: each is free, in sight, outside every closed net, and in a tracked cluster that no team
/// names. The bundled `altitude` (its free attackers out of sight) and `evade` (herded) list none.
#[test]
fn the_free_attackers_no_team_takes_are_those_of_a_cluster_without_a_team() {
    let altitude = include_str!("../../../scenarios/adversarial/altitude.toml");
    let evade = include_str!("../../../scenarios/adversarial/evade.toml");
    let too_few = include_str!("data/too-few.toml");
    for (name, text, expected) in
        [("too-few", too_few, vec![1, 4]), ("altitude", altitude, vec![]), ("evade", evade, vec![])]
    {
        let mut mission = Mission::new(Scenario::from_toml(name, text).expect("valid")).expect("mission");
        mission.run(|_, _| {});
        let w = &mission.world;
        let untaken = w.free_untaken();
        assert_eq!(untaken, expected, "{name}");
        let corners: Vec<Vec3> = w.defenders.iter().map(|d| d.position_m).collect();
        let zone = w.perception.zone();
        for &i in &untaken {
            let a = w.attackers[i].position_m;
            assert_eq!(w.fates[i].fate, Fate::Free, "{name}: attacker {i}");
            assert!(zone.contains(a), "{name}: attacker {i} out of sight");
            assert!(
                !w.teams.iter().any(|t| !t.members.is_empty()
                    && t.net.state == NetState::Closed
                    && point_inside_closed_net(a, &corners, &t.net.topology.faces)),
                "{name}: attacker {i} in a closed net"
            );
            let cluster = w.defence.clusters.iter().find(|c| c.members.contains(&i)).expect("tracked");
            assert!(
                !w.teams.iter().any(|t| !t.members.is_empty() && t.cluster == Some(cluster.id)),
                "{name}"
            );
        }
        if name == "too-few" {
            // Too few defenders: every one of them is in a team.
            let in_a_team = |j: usize| w.teams.iter().any(|t| !t.members.is_empty() && t.has_defender(j));
            assert!((0..w.defenders.len()).all(in_a_team), "a spare defender was left");
        }
    }
}

/// A herded fate says where the attacker is when the run ends, so an attacker no longer held is
/// `released` and free again, with every invariant held at every step (a herded attacker in `S`
/// inside its team's net; an enclosed one inside its closed net's faces):
/// - `holed-net.toml`: eight of the closed net's 20 defenders are lost while it herds and no
///   reserve fills their slots. Attackers 0, 1, 2, 4 and 5 get out through the holes
///   (`escaped_net`); attacker 3 stays held.
/// - `small-s.toml`: `S` (15 m) is smaller than the net (ρ_sn ≈ 74 m); attacker 5, herded on
///   arrival, is carried out of `S` (`left_safe_area`).
///
/// Before releases existed both runs kept these attackers `herded` or "in a closed net".
#[test]
fn an_attacker_no_longer_held_is_released_and_free() {
    use stringnet_sim::outcome::ReleaseReason;
    let holed = include_str!("data/holed-net.toml");
    let small_s = include_str!("data/small-s.toml");
    for (name, text, reason, expected) in [
        ("holed-net", holed, ReleaseReason::EscapedNet, vec![0, 1, 2, 4, 5]),
        ("small-s", small_s, ReleaseReason::LeftSafeArea, vec![5]),
    ] {
        let scenario = Scenario::from_toml(name, text).expect("valid");
        let checked = run_checked_scenario(scenario.clone());
        assert!(checked.violations.is_empty(), "{name}: {:#?}", checked.violations);
        assert_eq!(checked.outcome, Outcome::Timeout, "{name}");
        let mut mission = Mission::new(scenario).expect("mission");
        let mut released = Vec::new();
        mission.run(|m, report| {
            for e in &report.events {
                if let Event::Released { attacker, reason: r, team, .. } = e {
                    assert_eq!(*r, reason, "{name}: attacker {attacker}");
                    // Out of its net; or still in it, out of `S`.
                    let enclosed = m.world.teams[team.0].enclosed.contains(attacker);
                    let s_centre = Vec3::from_array(m.scenario.config.safe_area.centre_m);
                    let in_s = m.world.attackers[*attacker].position_m.distance(s_centre)
                        < m.scenario.config.safe_area.radius_m;
                    assert_eq!((enclosed, in_s), (r == &ReleaseReason::LeftSafeArea, false), "{name}");
                    assert_eq!(m.world.fates[*attacker].fate, Fate::Free, "{name}: attacker {attacker}");
                    released.push(*attacker);
                }
            }
        });
        released.sort_unstable();
        assert_eq!(released, expected, "{name}");
        for &i in &expected {
            assert_eq!(mission.world.fates[i].fate, Fate::Free, "{name}: attacker {i} at the end");
        }
    }
}

/// Every `team_disbanded` says why, and every reason comes out of a bundled run: the evading swarms
/// (`evade`, `altitude`) give the first evasion, clusters gone and left unserved, and an empty
/// closed net; `two-defenders-lost` a defender lost before its net closed. Each is checked against
/// the state: a cluster said to be gone is no longer tracked, one left unserved still is; an empty
/// net's team herded nothing the step before; a defender lost comes in the same step as its
/// `defender_lost`; and the evasion is noted once per run, so its disbandings share one time. A
/// `team_disbanded` of an older checkpoint, without a reason or with `cluster_outgrown` (no longer
/// given: a team goes on while its cluster is tracked), still loads.
#[test]
fn every_disband_reason_comes_out_of_a_bundled_run_and_holds() {
    let mut seen: Vec<DisbandReason> = Vec::new();
    for scenario in
        [adversarial("evade"), adversarial("altitude"), load_scenario("two-defenders-lost").expect("bundled")]
    {
        let mut mission = Mission::new(scenario).expect("mission");
        let mut herding_nothing: Vec<bool> = Vec::new();
        let mut evasion_at_s: Option<f64> = None;
        mission.run(|m, report| {
            let lost_now = report.events.iter().any(|e| matches!(e, Event::DefenderLost { .. }));
            for e in &report.events {
                let Event::TeamDisbanded { t_s, team, reason } = e else { continue };
                let reason = reason.expect("a new run records every reason");
                let t = &m.world.teams[team.0];
                let cluster = t.cluster.and_then(|c| m.world.defence.cluster(c));
                let holds = match reason {
                    DisbandReason::ClusterGone => cluster.is_none(),
                    DisbandReason::ClusterOutgrown => false,
                    DisbandReason::ClusterUnserved => cluster.is_some(),
                    DisbandReason::EmptyNet => herding_nothing.get(team.0).copied().unwrap_or(false),
                    DisbandReason::DefenderLost => lost_now,
                    DisbandReason::Evasion => *evasion_at_s.get_or_insert(*t_s) == *t_s,
                };
                assert!(holds, "t = {t_s}: team {} disbanded for {reason:?}", team.0);
                if !seen.contains(&reason) {
                    seen.push(reason);
                }
            }
            herding_nothing = m.world.teams.iter().map(|t| t.herds_nothing()).collect();
        });
    }
    use DisbandReason::*;
    for reason in [EmptyNet, Evasion, DefenderLost, ClusterGone, ClusterUnserved] {
        assert!(seen.contains(&reason), "{reason:?} never came out; seen {seen:?}");
    }
    let old: Event = serde_json::from_str(r#"{"kind":"team_disbanded","t_s":56.0,"team":0}"#).expect("loads");
    assert!(matches!(old, Event::TeamDisbanded { reason: None, .. }));
    let outgrown = r#"{"kind":"team_disbanded","t_s":56.0,"team":0,"reason":"cluster_outgrown"}"#;
    let old: Event = serde_json::from_str(outgrown).expect("loads");
    assert!(matches!(old, Event::TeamDisbanded { reason: Some(DisbandReason::ClusterOutgrown), .. }));
}

/// An evading swarm (the bundled `evade`; the table's `evade`/`close-start` until the eighth
/// session, a timeout now) is herded by teams that go on through its splits (`docs/paper_map.md`, "Incumbent teams"): some
/// team that has not committed is kept through a re-allocation, and some new team is formed from
/// the reserves (the beaters) of a team that goes on, rather than every team being re-formed.
#[test]
fn an_evading_swarm_is_herded_by_teams_kept_through_its_splits() {
    let scenario = || adversarial("evade");
    let c = run_checked_allowing(scenario(), &[STALL_WARNING, CARRIED_THROUGH]);
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    assert_eq!(c.outcome, Outcome::Herded);
    assert!(c.fates.iter().all(|f| f.fate == Fate::Herded), "not every attacker herded");
    let mut mission = Mission::new(scenario()).expect("mission");
    let (mut kept_through, mut from_reserves) = (0, 0);
    // Each active team's reserves after the previous step.
    let mut reserves_before: Vec<(usize, Vec<usize>)> = Vec::new();
    mission.run(|m, report| {
        let formed: Vec<(usize, &[usize])> = report
            .events
            .iter()
            .filter_map(|e| match e {
                Event::TeamFormed { team, defenders, .. } => Some((team.0, defenders.as_slice())),
                _ => None,
            })
            .collect();
        if let Some(&(first_new, _)) = formed.first() {
            let goes_on = |k: usize| m.world.teams[k].is_active();
            kept_through += m.world.teams[..first_new]
                .iter()
                .filter(|t| t.is_active() && matches!(t.phase, Phase::Gathering(_) | Phase::Seeking(_)))
                .count();
            from_reserves += formed
                .iter()
                .filter(|(_, defenders)| {
                    reserves_before
                        .iter()
                        .any(|(k, r)| goes_on(*k) && defenders.iter().any(|j| r.contains(j)))
                })
                .count();
        }
        reserves_before = m
            .world
            .teams
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_active() && !t.reserves.is_empty())
            .map(|(k, t)| (k, t.reserves.clone()))
            .collect();
    });
    assert!(mission.world.defence.evasive, "it evades");
    assert!(kept_through > 0, "no uncommitted team went on through a re-allocation");
    assert!(from_reserves > 0, "no team was formed from the reserves of a team that goes on");
}

#[test]
fn a_swarm_split_in_two_is_taken_by_two_teams() {
    let m = assert_adversarial_herded("split-2");
    let herding: Vec<_> = m.world.teams.iter().filter(|t| !t.members.is_empty()).collect();
    assert_eq!(herding.len(), 2, "two teams herd");
    let mut held: Vec<usize> = herding.iter().flat_map(|t| t.enclosed.iter().copied()).collect();
    held.sort_unstable();
    assert_eq!(held, (0..6).collect::<Vec<_>>(), "between them they hold every attacker once");
}

#[test]
fn a_swarm_split_in_three_is_taken_by_three_teams() {
    let m = assert_adversarial_herded("split-3");
    assert_eq!(m.world.teams.iter().filter(|t| !t.members.is_empty()).count(), 3);
}

#[test]
fn a_scripted_red_team_is_herded() {
    let m = assert_adversarial_herded("scripted");
    assert!(!m.world.defence.evasive, "its groups fly their waypoints: no evasion seen");
}

#[test]
fn a_feinting_swarm_is_beaten_into_the_net() {
    let m = assert_adversarial_herded("feint");
    // It recedes from the seeking net out of reach: the defence sees it evade and re-forms its
    // team with beaters behind the swarm (docs/paper_map.md, "Beaters").
    assert!(m.world.defence.evasive, "the feint must be seen to evade");
    let herding: Vec<_> = m.world.teams.iter().filter(|t| !t.members.is_empty()).collect();
    assert!(!herding.is_empty(), "a team herds");
    assert!(herding.iter().all(|t| t.design.beaters > 0 && !t.reserves.is_empty()), "it kept beaters");
}

#[test]
fn a_swarm_that_presses_on_the_closed_net_is_herded() {
    let m = assert_adversarial_herded("press");
    assert!(!m.world.defence.evasive, "it flies straight at P: no evasion seen");
}

#[test]
#[ignore = "large team, about 2 min in the optimised test profile: run by .ci/run with --ignored"]
fn large_100v50_is_herded() {
    assert_herded_cleanly("large-100v50");
}

#[test]
#[ignore = "large team, about 2 min in the optimised test profile: run by .ci/run with --ignored"]
fn large_200v100_is_herded() {
    assert_herded_cleanly("large-200v100");
}

#[test]
fn every_bundled_scenario_has_a_test() {
    let tested = [
        "default",
        "straight-to-goal",
        "from-above",
        "from-below",
        "head-on",
        "close-start",
        "twelve-vs-four",
        "s-behind-p",
        "minimum-team",
        "beyond-sensing",
        "large-100v50",
        "large-200v100",
        "two-defenders-lost",
    ];
    let bundled: Vec<&str> = BUNDLED.iter().map(|(n, _)| *n).collect();
    assert_eq!(bundled, tested);
}

#[test]
fn noisy_perception_is_still_herded() {
    // The 2D code's measurement noise: 0.3 m in position, 0.12 m/s in velocity.
    let text = BUNDLED[0].1.replace(
        "sensing_radius_m = 1000.0\n",
        "sensing_radius_m = 1000.0\nnoise = { position_std_m = 0.3, velocity_std_mps = 0.12 }\n",
    );
    assert_ne!(text, BUNDLED[0].1);
    for seed in [1, 2] {
        let mut scenario = Scenario::from_toml("noisy", &text).expect("valid");
        scenario.config.seed = seed;
        let c = run_checked_scenario(scenario);
        assert!(c.violations.is_empty(), "seed {seed}: {}", c.violations.join("\n"));
        assert_eq!(c.outcome, Outcome::Herded, "seed {seed}");
    }
}

fn run_files(name: &str) -> stringnet_sim::recorder::RunFiles {
    let mut mission = Mission::new(load_scenario(name).expect("bundled")).expect("mission");
    let mut recorder = Recorder::new(&mission, true);
    let outcome = mission.run(|m, r| recorder.observe(m, r));
    recorder.finish(&mission, outcome, 0.0)
}

#[test]
fn same_seed_gives_byte_identical_outputs() {
    let a = run_files("straight-to-goal");
    let b = run_files("straight-to-goal");
    assert_eq!(a, b);
    assert!(a.trajectory_csv.lines().count() > 1000);
}

/// `net.json` follows every change of a net: at every step, each team's latest interval has the
/// edges, faces and held attackers of its attached net, also after a lost defender takes its edges
/// and faces and after an attacker gets out through the hole (the fixture `holed-net.toml` and the
/// bundled `two-defenders-lost`). Before, the interval kept the lost defender's edges (409 m long
/// in `two-defenders-lost`) until the next attach.
#[test]
fn net_json_follows_losses_and_escapes() {
    use stringnet_sim::recorder::NetInterval;
    let holed = Scenario::from_toml("holed-net", include_str!("data/holed-net.toml")).expect("valid");
    for scenario in [holed, load_scenario("two-defenders-lost").expect("bundled")] {
        let name = scenario.config.name.clone();
        let mut mission = Mission::new(scenario).expect("mission");
        let mut recorder = Recorder::new(&mission, false);
        let mut attached = Vec::new();
        let outcome = mission.run(|m, r| {
            recorder.observe(m, r);
            for t in m.world.teams.iter().filter(|t| t.net.state != NetState::None) {
                let held = if t.net.state == NetState::Closed { t.enclosed.clone() } else { Vec::new() };
                attached.push((
                    m.world.t_s,
                    t.id,
                    t.net.topology.edges.clone(),
                    t.net.topology.faces.clone(),
                    held,
                ));
            }
        });
        let files = recorder.finish(&mission, outcome, 0.0);
        let nets: Vec<NetInterval> = serde_json::from_str(&files.net_json).expect("net.json parses");
        let lost = nets.iter().any(|n| {
            n.state == NetState::Closed
                && n.edges.len() < nets.iter().map(|m| m.edges.len()).max().unwrap_or(0)
        });
        assert!(lost, "{name}: no interval of a net with a hole");
        let dt_s = mission.scenario.config.time.dt_s;
        let mut checked = 0;
        for (t_s, team, edges, faces, held) in &attached {
            // An interval starts at its event's time: the start of the step for an attach or a
            // loss, its end for an escape. The states of the one step that could be either way
            // are skipped.
            let ours = || nets.iter().filter(|n| n.team == *team);
            if ours().any(|n| n.t_from > t_s - dt_s && n.t_from <= *t_s) {
                continue;
            }
            checked += 1;
            let interval = ours()
                .rfind(|n| n.t_from <= *t_s && *t_s <= n.t_to)
                .unwrap_or_else(|| panic!("{name}: team {team:?} at {t_s} s has no interval"));
            assert_eq!(
                (&interval.edges, &interval.faces, &interval.attackers),
                (edges, faces, held),
                "{name}: team {team:?} at {t_s} s"
            );
        }
        assert!(checked > attached.len() * 9 / 10, "{name}: {checked} of {} states checked", attached.len());
    }
}

/// A closed net that holds no attacker (closed on a cluster that had left the sensing zone, its
/// estimate coasting on) frees its defenders at the next re-plan: the team is disbanded and its
/// defenders re-allocated, instead of herding the empty net to the end (`docs/paper_map.md`,
/// "Empty closed nets"). The scenario is a battery episode where a team closes on nothing at
/// 429.3 s (before the orphaning, such a net was herded empty to the end).
#[test]
fn a_closed_net_that_holds_nothing_frees_its_defenders_at_the_next_replan() {
    use stringnet_sim::defence::REPLAN_PERIOD_S;
    let text = include_str!("data/empty-close.toml");
    let mut mission =
        Mission::new(Scenario::from_toml("empty-close", text).expect("valid")).expect("mission");
    let dt_s = mission.scenario.config.time.dt_s;
    let mut empty_since_s: Vec<Option<f64>> = Vec::new();
    let (mut empty_closes, mut longest_empty_s) = (0, 0.0_f64);
    mission.run(|m, _| {
        empty_since_s.resize(m.world.teams.len(), None);
        for (k, t) in m.world.teams.iter().enumerate() {
            let empty = t.is_active() && matches!(t.phase, Phase::Herding(_)) && t.enclosed.is_empty();
            match (empty, empty_since_s[k]) {
                (true, None) => {
                    empty_closes += 1;
                    empty_since_s[k] = Some(m.world.t_s);
                }
                (true, Some(t0)) => longest_empty_s = longest_empty_s.max(m.world.t_s - t0),
                (false, _) => empty_since_s[k] = None,
            }
        }
    });
    assert!(empty_closes >= 1, "the scenario no longer closes a net on nothing: it tests nothing");
    assert!(
        longest_empty_s <= REPLAN_PERIOD_S + dt_s,
        "an empty closed net herded for {longest_empty_s:.2} s (at most one re-plan period)"
    );
}

/// When a re-clustering changes who is in an enclosing team's cluster, the team's estimate jumps
/// (28 m in one step in the fixture), but the enclosing centre follows it at most
/// [`CENTRE_SPEED_FACTOR`] v̄_a fast (`docs/paper_map.md`, "Enclosing"), so the members keep up with
/// their slots and Condition 1 holds; the swarm is herded with every invariant held. Before, the
/// centre jumped with the estimate and an edge of the fixture's team 10 reached 86.5 m.
#[test]
fn an_enclosing_centre_does_not_jump_with_its_clusters_estimate() {
    let scenario =
        || Scenario::from_toml("centre-jump", include_str!("data/centre-jump.toml")).expect("valid");
    let c = run_checked_allowing(scenario(), &[STALL_WARNING, CARRIED_THROUGH]);
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    assert_eq!(c.outcome, Outcome::Herded);
    let mut mission = Mission::new(scenario()).expect("mission");
    let va = mission.scenario.attacker_limits.max_speed_mps();
    let max_step_m = CENTRE_SPEED_FACTOR * va * mission.scenario.config.time.dt_s;
    let mut previous: Vec<Option<Vec3>> = Vec::new();
    let mut largest_jump_m: f64 = 0.0;
    mission.run(|m, _| {
        let estimates: Vec<Option<Vec3>> = m
            .world
            .teams
            .iter()
            .map(|t| matches!(t.phase, Phase::Enclosing(_)).then_some(t.estimate.centre_m))
            .collect();
        for (now, before) in estimates.iter().zip(&previous) {
            if let (Some(a), Some(b)) = (now, before) {
                largest_jump_m = largest_jump_m.max(a.distance(*b));
            }
        }
        previous = estimates;
    });
    assert!(
        largest_jump_m > 10.0 * max_step_m,
        "no enclosing team's estimate jumped ({largest_jump_m:.2} m at most): the test tests nothing"
    );
}

/// A swarm that splits inside a closing net leaves the team its net while every part is still in
/// the net's sphere (`docs/paper_map.md`, "A split inside the net"); when the close test then
/// fails, the sphere morphs back to the hemisphere before the team seeks again, so Condition 1
/// holds on the way back as on the way in ("Re-seeking"). The scenario is the battery episode
/// where a sphere went straight back to the plane and stretched four edges past R̄_sb.
#[test]
fn a_failed_close_morphs_back_to_the_hemisphere_with_condition_1_held() {
    let text = include_str!("data/reseek.toml");
    let mut mission = Mission::new(Scenario::from_toml("reseek", text).expect("valid")).expect("mission");
    let mut events = Vec::new();
    mission.run(|_, r| events.extend(r.events.iter().cloned()));
    let violations = events.iter().filter(|e| matches!(e, Event::EdgeViolation { .. })).count();
    assert_eq!(violations, 0, "Condition 1 broken {violations} times");
    let reseeks: Vec<(f64, _)> = events
        .iter()
        .filter_map(|e| match e {
            Event::ReSeek { t_s, team } => Some((*t_s, *team)),
            _ => None,
        })
        .collect();
    assert!(!reseeks.is_empty(), "the scenario no longer fails a close test: it tests nothing");
    for (t0, team) in reseeks {
        let back = events.iter().find_map(|e| match e {
            Event::PhaseChanged { t_s, team: k, from: PhaseName::Enclosing, to: PhaseName::Seeking }
                if *k == team && *t_s >= t0 =>
            {
                Some(*t_s)
            }
            _ => None,
        });
        let back = back.expect("the team seeks again");
        assert!(back - t0 >= 10.0, "seeking again {:.2} s after the failed close: no morph back", back - t0);
    }
}

/// After a failed close and the morph back, the net unfolds from the hemisphere to the plane
/// (`docs/paper_map.md`, "Re-seeking") with Condition 1 held. The scenario is a battery episode
/// where, going straight from the hemisphere back to the plane, an edge grows to 85.3 m.
#[test]
fn a_net_seeking_again_unfolds_to_the_plane_with_condition_1_held() {
    let text = include_str!("data/unfold.toml");
    let mut mission = Mission::new(Scenario::from_toml("unfold", text).expect("valid")).expect("mission");
    let (mut violations, mut unfolding_steps) = (0, 0);
    mission.run(|m, r| {
        violations += r.events.iter().filter(|e| matches!(e, Event::EdgeViolation { .. })).count();
        unfolding_steps += m
            .world
            .teams
            .iter()
            .filter(|t| matches!(&t.phase, Phase::Seeking(s) if s.unfold_start_s.is_some()))
            .count();
    });
    assert!(unfolding_steps > 0, "no team sought again after a failed close: it tests nothing");
    assert_eq!(violations, 0, "Condition 1 broken {violations} times");
}

/// A `press` swarm that re-clusters into two parts while it pushes on the closing net stays in
/// that net: the team is not re-allocated while every part is inside its sphere, and the swarm
/// is herded (`docs/paper_map.md`, "A split inside the net"). Before, the split disbanded the team,
/// dropped its net and the swarm breached at 94.7 s.
#[test]
fn a_swarm_that_splits_inside_the_closing_net_is_kept_and_herded() {
    let text = include_str!("data/press-split.toml");
    let c = run_checked_scenario(Scenario::from_toml("press-split", text).expect("valid"));
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    assert_eq!(c.outcome, Outcome::Herded);
}

/// A cluster that no team or reserve can take is kept from `P` by a herding net, which holds
/// between it and `P` instead of herding on (`docs/paper_map.md`, "Guarding"): the run ends
/// without a breach, every invariant held. The scenario is the battery episode where two teams of
/// 13 defenders closed on two groups of a swarm split in three and the third breached at 266.8 s.
#[test]
fn a_herding_net_guards_p_against_a_group_nobody_can_take() {
    let text = include_str!("data/guard.toml");
    let mut mission = Mission::new(Scenario::from_toml("guard", text).expect("valid")).expect("mission");
    let mut guarding = Vec::new();
    let outcome = mission.run(|_, r| {
        guarding.extend(r.events.iter().filter(|e| matches!(e, Event::Guarding { .. })).cloned());
    });
    assert!(!guarding.is_empty(), "no team guarded: the scenario tests nothing");
    assert_ne!(outcome, Outcome::Breached);
    // A seeking team stalls on its way (a documented fallback), not the guard.
    let c = run_checked_allowing(
        Scenario::from_toml("guard", text).expect("valid"),
        &[STALL_WARNING, CARRIED_THROUGH],
    );
    assert!(c.violations.is_empty(), "invariants violated:\n{:?}", c.violations);
    assert!(c.min_gap_to_p_m > 0.0);
}
