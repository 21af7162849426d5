//! The geometry rules of issue 9 across team sizes at the default ratio (`docs/paper_map.md`,
//! "Geometry rules (issue 9)"): slots that the fitted avoidance leaves alone, and Condition 1
//! along the hemisphere → sphere morph.

use rayon::prelude::*;
use stringnet_math::Vec3;
use stringnet_math::avoidance::{
    AvoidanceParams, DEFENDER_MIN_SEPARATION_M, avoidance_accel, potential_gradient_clipped,
};
use stringnet_math::formation::{Formations, formations};
use stringnet_math::min_defenders::{StartRule, min_defenders, stored_r_rel_table};

/// The default scenario: `ρ_sn` (conservative rule, ρ_ac = 45 m, b_d = 10 m), `R̄_sb`, the
/// plane's edge margin (so `k_pl = (R̄_sb − 4 m)/R_hs^max`) and the defenders' input bound.
const RHO_SN_M: f64 = 73.557;
const MAX_EDGE_M: f64 = 84.6;
const PLANE_EDGE_MARGIN_M: f64 = 4.0;
/// The tracker's feedback bound `ū1 + ū2 ≤ 0.2 ū_d` (ū_d = 21 m/s²): what pulls a defender
/// toward its slot once its reference has arrived.
const TRACKER_FEEDBACK_MPS2: f64 = 0.2 * 21.0;

fn default_formations(n: usize) -> Formations {
    let f = formations(n, RHO_SN_M, 1.0).unwrap_or_else(|e| panic!("N = {n}: {e}"));
    let k_pl = (MAX_EDGE_M - PLANE_EDGE_MARGIN_M) / f.hemisphere_max_edge_m();
    f.with_k_pl(k_pl).unwrap_or_else(|e| panic!("N = {n}: {e}"))
}

fn max_edge(slots: &[Vec3], edges: &[[usize; 2]]) -> f64 {
    edges.iter().map(|&[j, k]| slots[j].distance(slots[k])).fold(0.0, f64::max)
}

/// Claim: at every team size in `sizes` the fitted avoidance exerts exactly zero force between
/// any two slots of the plane, the hemisphere and the sphere, the slots are farther apart than
/// the physical minimum, and at that minimum the repulsion (about 20 m/s², close to ū_d) far
/// exceeds the tracker's feedback bound, so the tracking that holds a defender at its slot
/// cannot hold two defenders closer.
/// Returns the sizes whose slots are closer than the physical minimum (checked no further).
fn check_fitted_avoidance(sizes: std::ops::RangeInclusive<usize>) -> Vec<usize> {
    let too_close = std::sync::Mutex::new(Vec::new());
    let failures: Vec<String> = sizes
        .into_par_iter()
        .filter_map(|n| {
            let f = default_formations(n);
            let separation_m = f.min_slot_separation_m();
            if separation_m <= DEFENDER_MIN_SEPARATION_M {
                too_close.lock().map(|mut v| v.push(n)).ok()?;
                return AvoidanceParams::fitted_to_slots(separation_m)
                    .is_ok()
                    .then(|| format!("N = {n}: fitted to slots {separation_m:.3} m apart"));
            }
            let p = match AvoidanceParams::fitted_to_slots(separation_m) {
                Ok(p) => p,
                Err(e) => return Some(format!("N = {n}: {e}")),
            };
            for slots in [&f.plane_in_body, &f.hemisphere_in_body, &f.sphere_in_body] {
                for (i, a) in slots.iter().enumerate() {
                    for b in &slots[i + 1..] {
                        let u = avoidance_accel(*a, Vec3::ZERO, *b, Vec3::ZERO, &p);
                        if u != Vec3::ZERO {
                            return Some(format!("N = {n}: {u} between slots {a} and {b}"));
                        }
                    }
                }
            }
            let push =
                -p.gain_mu * potential_gradient_clipped(DEFENDER_MIN_SEPARATION_M, &p.shape, p.clip_nu);
            (p.blend_inner_m < DEFENDER_MIN_SEPARATION_M || push < 4.0 * TRACKER_FEEDBACK_MPS2)
                .then(|| format!("N = {n}: inner {} m, push {push} m/s² at the minimum", p.blend_inner_m))
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
    let mut too_close = too_close.into_inner().unwrap_or_default();
    too_close.sort_unstable();
    too_close
}

#[test]
fn fitted_avoidance_is_silent_at_the_slots_for_every_team_size_up_to_200() {
    assert_eq!(check_fitted_avoidance(4..=200), Vec::<usize>::new());
}

/// The sizes without a stored Thomson configuration (each is minimised from the spiral, ~40 s
/// of CPU for all of them): run by `.ci/run`. Sixteen of them have two planar slots closer than
/// the physical minimum (down to 1.60 m at N = 485): no avoidance range can serve them at
/// `R̄_sb` = 84.6 m (`docs/paper_map.md`, "Geometry rules (issue 9)"); every other size passes.
#[test]
#[ignore = "slow: builds 300 formations without stored configurations; .ci/run runs it"]
fn fitted_avoidance_is_silent_at_the_slots_for_every_team_size_201_to_500() {
    let expected = [346, 357, 405, 415, 428, 436, 442, 448, 461, 463, 480, 482, 483, 485, 489, 497];
    assert_eq!(check_fitted_avoidance(201..=500), expected);
}

/// The root cause of the gathering deadlock (`docs/paper_map.md`): with the default blending
/// range (15 m) two planar slots of a 90-defender team lie well inside it, so the default
/// avoidance pushes a defender sitting on its slot.
#[test]
fn default_avoidance_pushes_defenders_off_the_planar_slots_of_90() {
    let f = default_formations(90);
    let d = AvoidanceParams::defender_default();
    let separation_m = f.min_slot_separation_m();
    assert!(separation_m < 0.5 * d.blend_outer_m, "{separation_m}");
    let strongest = f
        .plane_in_body
        .iter()
        .enumerate()
        .flat_map(|(i, a)| f.plane_in_body[i + 1..].iter().map(move |b| (*a, *b)))
        .map(|(a, b)| avoidance_accel(a, Vec3::ZERO, b, Vec3::ZERO, &d).length())
        .fold(0.0, f64::max);
    assert!(strongest > 1.0, "{strongest} m/s²");
}

/// Claim: at every team size the validator accepts in 4..=200 (at least Algorithm 1's minimum,
/// own closed net meeting Condition 1), every open-net edge along the morph (`s` sampled over
/// `[½, 1]`) is below `R̄_sb` and at most the longer of the hemisphere's and the sphere's
/// longest edge; [`Formations::max_edge_during_morph_m`] is the sampled maximum.
#[test]
fn open_net_edges_stay_within_the_end_formations_through_the_morph() {
    let minimum = min_defenders(MAX_EDGE_M, RHO_SN_M, StartRule::Table, 500).unwrap().n_defenders;
    let accepted: Vec<usize> = stored_r_rel_table()
        .iter()
        .filter(|r| r.n >= minimum && r.n <= 200 && r.r_max_rel * RHO_SN_M < MAX_EDGE_M)
        .map(|r| r.n)
        .collect();
    assert_eq!(accepted.first(), Some(&12));
    assert!(!accepted.contains(&13) && !accepted.contains(&17));
    let failures: Vec<String> = accepted
        .par_iter()
        .filter_map(|&n| {
            let f = default_formations(n);
            let bound = f.hemisphere_max_edge_m().max(f.sphere_max_edge_m());
            let reported = f.max_edge_during_morph_m();
            let mut sampled: f64 = 0.0;
            for k in 0..=200 {
                let s = 0.5 + 0.5 * f64::from(k) / 200.0;
                sampled = sampled.max(max_edge(&f.slots_at_azimuth_scale(s), &f.open_net.edges));
            }
            let ok = sampled < MAX_EDGE_M && sampled <= bound + 1e-9 && (reported - sampled).abs() < 1e-9;
            (!ok).then(|| format!("N = {n}: sampled {sampled}, reported {reported}, bound {bound}"))
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The cause of the Condition-1 breaks during the morph at the minimum team: the slots, not
/// the path, are too fast. Over the 15 s smoothstep the fastest slot of 12 defenders moves at
/// about 10 m/s, the defenders' terminal speed (`sqrt(21/0.2)` ≈ 10.25 m/s), and the peak falls
/// as `1/T`.
#[test]
fn morph_slot_speed_reaches_the_defenders_terminal_speed_over_15_s() {
    let f = default_formations(12);
    let v15 = f.max_slot_speed_during_morph_mps(15.0);
    assert!((9.5..10.25).contains(&v15), "{v15}");
    assert!((f.max_slot_speed_during_morph_mps(30.0) - 0.5 * v15).abs() < 1e-12);
    // The bound is the smoothstep's peak rate times the largest |∂ξ/∂s|: check by differences.
    let (t, h) = (7.5, 1e-4);
    let slots_at = |time: f64| {
        let x: f64 = time / 15.0;
        f.slots_at_azimuth_scale(0.5 + 0.5 * x * x * (3.0 - 2.0 * x))
    };
    let (a, b) = (slots_at(t - h), slots_at(t + h));
    let fastest = a.iter().zip(&b).map(|(p, q)| p.distance(*q) / (2.0 * h)).fold(0.0, f64::max);
    assert!((fastest - v15).abs() < 1e-3 * v15, "{fastest} vs {v15}");
    assert_eq!(f.max_slot_speed_during_morph_mps(0.0), f64::INFINITY);
    // The duration that keeps the fastest slot at half the terminal speed, and its inverse.
    let t_half = f.morph_duration_for_slot_speed_s(0.5 * 10.25);
    assert!((f.max_slot_speed_during_morph_mps(t_half) - 0.5 * 10.25).abs() < 1e-9);
    assert!((29.0..30.0).contains(&t_half), "{t_half}");
    assert_eq!(f.morph_duration_for_slot_speed_s(0.0), f64::INFINITY);
}

/// Two defenders tracking slots `separation_m` apart from `starts` with a PD law whose feedback
/// is saturated at the tracker's bound (drag compensated), plus `params`' avoidance, the total
/// capped at ū_d = 21 m/s² (RK4, 0.01 s, 60 s). Returns the closest approach and the larger
/// final distance from a slot.
fn two_defenders(separation_m: f64, starts: [Vec3; 2], params: &AvoidanceParams) -> (f64, f64) {
    use stringnet_math::dynamics::{rk4_step, saturate};
    let slots = [Vec3::ZERO, Vec3::new(separation_m, 0.0, 0.0)];
    let (mut r, mut v) = (starts, [Vec3::ZERO; 2]);
    let mut closest = r[0].distance(r[1]);
    for _ in 0..6000 {
        let mut u = [Vec3::ZERO; 2];
        for i in 0..2 {
            let feedback = saturate(-0.5 * (r[i] - slots[i]) - v[i], TRACKER_FEEDBACK_MPS2);
            let drag_compensation = 0.2 * v[i].length() * v[i];
            let avoid = avoidance_accel(r[i], v[i], r[1 - i], v[1 - i], params);
            u[i] = saturate(feedback + drag_compensation + avoid, 21.0);
        }
        for i in 0..2 {
            (r[i], v[i]) = rk4_step(r[i], v[i], u[i], 0.2, 0.01);
        }
        closest = closest.min(r[0].distance(r[1]));
    }
    (closest, r[0].distance(slots[0]).max(r[1].distance(slots[1])))
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Claim: with the avoidance fitted to the slots (3.16 m, the closest at N ≤ 345, up to
    /// 15 m), two defenders from anywhere within 20 m of their slots settle on them (no
    /// deadlock) and never come closer than the physical minimum.
    #[test]
    fn fitted_avoidance_lets_neighbours_settle_without_touching(
        separation_m in 3.16..15.0f64,
        a in (-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64),
        b in (-20.0..20.0f64, -20.0..20.0f64, -5.0..5.0f64),
    ) {
        let starts = [Vec3::new(a.0, a.1, a.2), Vec3::new(separation_m + b.0, b.1, b.2)];
        proptest::prop_assume!(starts[0].distance(starts[1]) > DEFENDER_MIN_SEPARATION_M);
        let p = AvoidanceParams::fitted_to_slots(separation_m).unwrap();
        let (closest, miss) = two_defenders(separation_m, starts, &p);
        proptest::prop_assert!(closest >= DEFENDER_MIN_SEPARATION_M, "closest {}", closest);
        proptest::prop_assert!(miss < 0.01, "{} m off the slot", miss);
    }
}

/// The deadlock itself: with the default avoidance, two defenders on slots 6.9 m apart (the
/// closest pair at N = 90) settle more than the 2 m arrival tolerance off their slots.
#[test]
fn default_avoidance_holds_neighbours_off_slots_6_9_m_apart() {
    let starts = [Vec3::new(-10.0, 3.0, 0.0), Vec3::new(17.0, -2.0, 1.0)];
    let (_, miss) = two_defenders(6.9, starts, &AvoidanceParams::defender_default());
    assert!(miss > 2.0, "{miss}");
}
