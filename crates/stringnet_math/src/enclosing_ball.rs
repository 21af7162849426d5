//! The smallest ball enclosing a finite point set (exact, Welzl's algorithm).
//!
//! `B*(X) = argmin { ρ : ∃ c, |x − c| ≤ ρ ∀ x ∈ X }`. The ball is unique and determined by at most
//! four points of `X` on its boundary (its support). Used for "the defenders' bounding ball" that
//! the reactive attacker models steer around and for a cluster's enclosing radius, which must stay
//! within `ρ_ac` (paper §II: the swarm is enclosed by a ball of radius `ρ_ac`; `docs/paper_map.md`,
//! "Adversarial attackers, clusters, allocation (issue 10)").
//!
//! Algorithm: Welzl's recursion in Gärtner's move-to-front form, deterministic (no shuffle), on a
//! copy of the points. Degenerate supports (collinear triples, coplanar quadruples) fall back to
//! the smallest ball of a subset that holds every support point.
//!
//! # References
//! - E. Welzl, *Smallest enclosing disks (balls and ellipsoids)*, LNCS 555 (1991).
//! - B. Gärtner, *Fast and robust smallest enclosing balls*, ESA 1999 (move-to-front).

use crate::Vec3;

/// A ball: centre [m; world] and radius [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ball {
    /// Centre [m; world].
    pub centre_m: Vec3,
    /// Radius [m], ≥ 0.
    pub radius_m: f64,
}

impl Ball {
    /// Whether `p` is inside or on the ball, with a relative tolerance for rounding.
    pub fn contains(&self, p: Vec3) -> bool {
        p.distance(self.centre_m) <= self.radius_m * (1.0 + 1e-10) + 1e-9
    }
}

/// The smallest ball enclosing every point; `None` for an empty set or a non-finite point.
///
/// ```
/// use stringnet_math::{Vec3, enclosing_ball::min_enclosing_ball};
/// let pts = [Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.5, 0.0)];
/// let b = min_enclosing_ball(&pts).unwrap();
/// assert!((b.radius_m - 1.0).abs() < 1e-12 && b.centre_m.length() < 1e-12);
/// assert!(min_enclosing_ball(&[]).is_none());
/// ```
pub fn min_enclosing_ball(points_m: &[Vec3]) -> Option<Ball> {
    if points_m.is_empty() || points_m.iter().any(|p| !p.is_finite()) {
        return None;
    }
    let mut list = points_m.to_vec();
    let mut support = Vec::with_capacity(4);
    Some(move_to_front(&mut list, points_m.len(), &mut support))
}

/// Gärtner's move-to-front Welzl: the smallest ball of `list[..end]` with `support` on its boundary.
fn move_to_front(list: &mut [Vec3], end: usize, support: &mut Vec<Vec3>) -> Ball {
    let mut ball = ball_on_boundary(support);
    if support.len() == 4
        && let Some(b) = ball
    {
        return b;
    }
    for i in 0..end {
        let p = list[i];
        if ball.is_some_and(|b| b.contains(p)) {
            continue;
        }
        support.push(p);
        ball = Some(move_to_front(list, i, support));
        support.pop();
        list[..=i].rotate_right(1);
    }
    // `end > 0` or a non-empty support always gives a ball; the empty case never reaches here
    // through `min_enclosing_ball`.
    ball.unwrap_or(Ball { centre_m: Vec3::ZERO, radius_m: 0.0 })
}

/// The smallest ball with every point of `support` (0–4 points) on its boundary; `None` when empty.
fn ball_on_boundary(support: &[Vec3]) -> Option<Ball> {
    match *support {
        [] => None,
        [a] => Some(Ball { centre_m: a, radius_m: 0.0 }),
        [a, b] => Some(diametral(a, b)),
        [a, b, c] => Some(circumball(a, b, c).unwrap_or_else(|| fallback(support))),
        [a, b, c, d] => Some(circumsphere(a, b, c, d).unwrap_or_else(|| fallback(support))),
        _ => Some(fallback(support)),
    }
}

/// The ball with segment `ab` as a diameter.
fn diametral(a: Vec3, b: Vec3) -> Ball {
    Ball { centre_m: (a + b) * 0.5, radius_m: a.distance(b) * 0.5 }
}

/// The smallest ball through three points (their circumcircle); `None` when collinear.
fn circumball(a: Vec3, b: Vec3, c: Vec3) -> Option<Ball> {
    let (u, v) = (b - a, c - a);
    let n = u.cross(v);
    let n2 = n.length_squared();
    if n2 <= 1e-24 * u.length_squared().max(v.length_squared()).powi(2) {
        return None;
    }
    let offset = (v * u.length_squared() - u * v.length_squared()).cross(n) / (2.0 * n2);
    let centre_m = a + offset;
    let radius_m = offset.length().max(centre_m.distance(b)).max(centre_m.distance(c));
    Some(Ball { centre_m, radius_m })
}

/// The sphere through four points; `None` when coplanar.
fn circumsphere(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Option<Ball> {
    let (u, v, w) = (b - a, c - a, d - a);
    let det = u.dot(v.cross(w));
    let scale = u.length() * v.length() * w.length();
    if det.abs() <= 1e-12 * scale {
        return None;
    }
    let offset =
        (v.cross(w) * u.length_squared() + w.cross(u) * v.length_squared() + u.cross(v) * w.length_squared())
            / (2.0 * det);
    let centre_m = a + offset;
    let radius_m = [b, c, d].iter().fold(offset.length(), |r, p| r.max(centre_m.distance(*p)));
    Some(Ball { centre_m, radius_m })
}

/// Degenerate support: the smallest ball of a pair or triple that holds every support point.
fn fallback(support: &[Vec3]) -> Ball {
    let n = support.len();
    let mut best: Option<Ball> = None;
    let mut consider = |b: Ball| {
        if support.iter().all(|p| b.contains(*p)) && best.is_none_or(|x| b.radius_m < x.radius_m) {
            best = Some(b);
        }
    };
    for i in 0..n {
        for j in i + 1..n {
            consider(diametral(support[i], support[j]));
            for k in j + 1..n {
                if let Some(b) = circumball(support[i], support[j], support[k]) {
                    consider(b);
                }
            }
        }
    }
    best.unwrap_or_else(|| {
        // Unreachable for finite input (the farthest pair always holds collinear points); keep a
        // valid ball anyway: centroid and farthest point.
        let centre_m = support.iter().copied().sum::<Vec3>() / n.max(1) as f64;
        let radius_m = support.iter().fold(0.0_f64, |r, p| r.max(centre_m.distance(*p)));
        Ball { centre_m, radius_m }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: the smallest ball over every support of ≤ 4 points that holds all points.
    fn brute_force(points: &[Vec3]) -> f64 {
        let n = points.len();
        let mut best = f64::INFINITY;
        let mut try_ball = |b: Option<Ball>| {
            if let Some(b) = b
                && points.iter().all(|p| p.distance(b.centre_m) <= b.radius_m * (1.0 + 1e-9) + 1e-9)
            {
                best = best.min(b.radius_m);
            }
        };
        for i in 0..n {
            try_ball(Some(Ball { centre_m: points[i], radius_m: 0.0 }));
            for j in i + 1..n {
                try_ball(Some(diametral(points[i], points[j])));
                for k in j + 1..n {
                    try_ball(circumball(points[i], points[j], points[k]));
                    for l in k + 1..n {
                        try_ball(circumsphere(points[i], points[j], points[k], points[l]));
                    }
                }
            }
        }
        best
    }

    fn point() -> impl Strategy<Value = Vec3> {
        (-100.0..100.0_f64, -100.0..100.0_f64, -100.0..100.0_f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #[test]
        fn min_enclosing_ball_holds_every_point_and_is_minimal(points in prop::collection::vec(point(), 1..9)) {
            let b = min_enclosing_ball(&points).unwrap();
            for p in &points {
                prop_assert!(b.contains(*p), "{p:?} outside {b:?}");
            }
            let oracle = brute_force(&points);
            prop_assert!((b.radius_m - oracle).abs() <= 1e-7 * oracle.max(1.0), "{} vs {}", b.radius_m, oracle);
        }

        #[test]
        fn min_enclosing_ball_of_many_points_holds_them(points in prop::collection::vec(point(), 1..120)) {
            let b = min_enclosing_ball(&points).unwrap();
            prop_assert!(points.iter().all(|p| b.contains(*p)));
            // At least as small as the centroid ball.
            let c = points.iter().copied().sum::<Vec3>() / points.len() as f64;
            let r = points.iter().fold(0.0_f64, |r, p| r.max(c.distance(*p)));
            prop_assert!(b.radius_m <= r + 1e-9);
        }
    }

    #[test]
    fn degenerate_sets_give_the_right_ball() {
        // Collinear points: the ball of the extreme pair.
        let line: Vec<Vec3> = (0..7).map(|i| Vec3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
        let b = min_enclosing_ball(&line).unwrap();
        assert!((b.radius_m - line[0].distance(line[6]) / 2.0).abs() < 1e-9);
        // Coplanar square corners repeated.
        let sq = [Vec3::X, Vec3::Y, -Vec3::X, -Vec3::Y, Vec3::X, Vec3::Y];
        let b = min_enclosing_ball(&sq).unwrap();
        assert!((b.radius_m - 1.0).abs() < 1e-9 && b.centre_m.length() < 1e-9);
        // Regular tetrahedron: circumradius sqrt(3/8) for unit edges.
        let t = [
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ];
        let b = min_enclosing_ball(&t).unwrap();
        assert!((b.radius_m - 3.0_f64.sqrt()).abs() < 1e-9);
        assert!(min_enclosing_ball(&[Vec3::new(f64::NAN, 0.0, 0.0)]).is_none());
    }
}
