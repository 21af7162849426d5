//! Rewards of the learning environments (docs/paper_map.md, "Python bindings (issue 13)").
//!
//! Attackers (each agent its own): progress toward `P` over the control step,
//! `(g_before − g_after) / 100 m` with `g` the attacker's distance to `P`'s surface, plus `+1` when
//! the episode ends `breached` and `−1` when it ends `herded`. Defenders (one team reward, given to
//! every defender): minus the attackers' mean progress, `+1` at `herded`, `−1` at `breached`.
//! `timeout` and the other outcomes add nothing.

/// Metres of progress toward `P` worth one unit of reward.
pub const PROGRESS_SCALE_M: f64 = 100.0;

/// How the episode ended, for the terminal reward.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terminal {
    /// Not ended, or ended with neither side winning (`timeout`, …).
    None,
    /// An attacker entered `P` (`breached`).
    AttackersWon,
    /// The swarm was herded into `S` (`herded`).
    DefendersWon,
}

/// The rewards of one control step: `n` values (the learning agents), from each attacker's gap
/// to `P` before and after the step.
pub fn step_rewards(
    attackers_learn: bool,
    n: usize,
    gaps_before_m: &[f64],
    gaps_after_m: &[f64],
    terminal: Terminal,
) -> Vec<f64> {
    let progress: Vec<f64> =
        gaps_before_m.iter().zip(gaps_after_m).map(|(b, a)| (b - a) / PROGRESS_SCALE_M).collect();
    let attackers_bonus = match terminal {
        Terminal::None => 0.0,
        Terminal::AttackersWon => 1.0,
        Terminal::DefendersWon => -1.0,
    };
    if attackers_learn {
        (0..n).map(|i| progress.get(i).copied().unwrap_or(0.0) + attackers_bonus).collect()
    } else {
        let mean =
            if progress.is_empty() { 0.0 } else { progress.iter().sum::<f64>() / progress.len() as f64 };
        vec![-mean - attackers_bonus; n]
    }
}
