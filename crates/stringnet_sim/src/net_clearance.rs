//! Clearance certificates of the net contacts (`docs/performance.md`, "Net clearance"): at the end
//! of a step without contact, the smallest distance `D` between an attacker and an attached face
//! (exact closest points), with the attackers' and the faces' corners' positions then. While every
//! attacker has since moved at most `A` and every corner at most `C` (at both ends of a step) with
//! `A + C < D − margin` (checked as `A, C ≤ (D − margin)/2`), no attacker path of the step can come within the margin of a face: a
//! point of the moving triangle is a fixed convex combination of its corners, each within `C` of
//! where it was, and the path's points lie within `A` of the attacker's certified position
//! (convexity of the distance). The contact resolver then has nothing to do, and says so in a few
//! hundred instructions instead of testing every face's box.
//!
//! The margin (ten times the skin, 1e-5 of the net's extent and 1e-8 of the coordinates) is ten
//! times the face-box cull's (`net_contact`), far above the crossing test's tolerance and the
//! round-off of the distances: a crossing puts the attacker in the face's plane inside the closed
//! triangle (barycentric weights ≥ −1e-9), so within a few 1e-9 of the face's size of it. The
//! certificate is scratch, not state: with none the resolver runs its full test, with the same
//! result, so a resumed checkpoint or a fresh resolver gives the same run bit for bit.

use stringnet_math::Vec3;
use stringnet_math::geometry::closest_point_on_triangle;

/// Steps between two attempts to certify while certificates do not last (doubled up to
/// [`MAX_RETRY_STEPS`] after each that held fewer steps than it, reset after one that held longer).
const MIN_RETRY_STEPS: u32 = 4;
/// The longest wait between two attempts [steps].
const MAX_RETRY_STEPS: u32 = 64;

/// The certificate and when to try the next one.
#[derive(Debug, Clone, Default)]
pub struct NetClearance {
    /// The faces certified (a certificate is for these faces only).
    faces: Vec<[usize; 3]>,
    /// The corners the faces name, ascending, and their positions [m; world] at the certificate.
    corner_ids: Vec<usize>,
    corners_m: Vec<Vec3>,
    /// The attackers' positions [m; world] at the certificate.
    attackers_m: Vec<Vec3>,
    /// `D − margin` [m]: the sum of the attackers' and the corners' largest moves the certificate
    /// allows (none when not positive).
    allowed_m: f64,
    valid: bool,
    /// Steps the current certificate has held.
    held_steps: u32,
    steps_until_retry: u32,
    retry_steps: u32,
}

impl NetClearance {
    /// Whether the certificate proves that no path `before_m[i] → after_m[i]` comes near a face of
    /// `faces` moving `corners_before_m → corners_after_m` over this step.
    pub fn proves_no_contact(
        &mut self,
        faces: &[[usize; 3]],
        corners_before_m: &[Vec3],
        corners_after_m: &[Vec3],
        before_m: &[Vec3],
        after_m: &[Vec3],
    ) -> bool {
        if !self.valid
            || faces != self.faces.as_slice()
            || before_m.len() != self.attackers_m.len()
            || after_m.len() != self.attackers_m.len()
        {
            self.valid = false;
            return false;
        }
        // Half the allowance each for the attackers' and the corners' moves; a missing or
        // non-finite position fails the comparison.
        let half_sq = 0.25 * self.allowed_m * self.allowed_m;
        let within = |c: &Vec3, p: Option<&Vec3>| p.is_some_and(|p| p.distance_squared(*c) <= half_sq);
        let holds =
            self.attackers_m.iter().zip(before_m.iter().zip(after_m)).all(|(c, (p0, p1))| {
                p0.distance_squared(*c) <= half_sq && p1.distance_squared(*c) <= half_sq
            }) && self
                .corner_ids
                .iter()
                .zip(&self.corners_m)
                .all(|(&j, c)| within(c, corners_after_m.get(j)) && within(c, corners_before_m.get(j)));
        if holds {
            self.held_steps += 1;
        } else {
            self.expire();
        }
        holds
    }

    /// Whether a certificate is held now.
    pub fn is_held(&self) -> bool {
        self.valid
    }

    /// After a step the full test resolved (`contact_free` when it found no contact): certify the
    /// end of the step anew, when an attempt is due. `corners_m` and `attackers_m` are the
    /// positions at the end of the step.
    pub fn after_full_test(
        &mut self,
        faces: &[[usize; 3]],
        corners_m: &[Vec3],
        attackers_m: &[Vec3],
        skin_m: f64,
        contact_free: bool,
    ) {
        if self.steps_until_retry > 0 {
            self.steps_until_retry -= 1;
            return;
        }
        if !(contact_free && self.certify(faces, corners_m, attackers_m, skin_m)) {
            self.back_off(false);
        }
    }

    /// After a failed attempt or a certificate that did not outlast the wait before it: wait
    /// twice as long for the next attempt; after one that did, the shortest wait.
    fn back_off(&mut self, lasted: bool) {
        self.retry_steps = if lasted {
            MIN_RETRY_STEPS
        } else {
            (2 * self.retry_steps).clamp(MIN_RETRY_STEPS, MAX_RETRY_STEPS)
        };
        self.steps_until_retry = self.retry_steps;
    }

    fn expire(&mut self) {
        self.valid = false;
        self.back_off(self.held_steps >= self.retry_steps);
    }

    /// A certificate for the end of a contact-free step; whether one with a positive allowance was made.
    fn certify(
        &mut self,
        faces: &[[usize; 3]],
        corners_m: &[Vec3],
        attackers_m: &[Vec3],
        skin_m: f64,
    ) -> bool {
        self.valid = false;
        self.held_steps = 0;
        self.corner_ids.clear();
        self.corner_ids.extend(faces.iter().flatten().copied());
        self.corner_ids.sort_unstable();
        self.corner_ids.dedup();
        if self.corner_ids.last().is_some_and(|&j| j >= corners_m.len()) {
            return false; // a face naming a missing corner: the full test decides
        }
        self.corners_m.clear();
        self.corners_m.extend(self.corner_ids.iter().map(|&j| corners_m[j]));
        let (mut lo, mut hi) = (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY));
        for p in self.corners_m.iter().chain(attackers_m) {
            if !p.is_finite() {
                return false;
            }
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let mut clearance_m = f64::INFINITY;
        for a in attackers_m {
            for &[j, k, l] in faces {
                let (x, _) = closest_point_on_triangle(*a, corners_m[j], corners_m[k], corners_m[l]);
                clearance_m = clearance_m.min(a.distance(x));
            }
        }
        let margin_m = 10.0
            * (skin_m + 1e-6 * (hi - lo).max_element() + 1e-9 * (1.0 + lo.abs().max(hi.abs()).max_element()));
        self.allowed_m = clearance_m - margin_m;
        if !(self.allowed_m > 0.0 && self.allowed_m.is_finite()) {
            return false;
        }
        self.faces.clear();
        self.faces.extend_from_slice(faces);
        self.attackers_m.clear();
        self.attackers_m.extend_from_slice(attackers_m);
        self.valid = true;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regular tetrahedron net around the origin (inscribed sphere 5.77 m).
    fn net() -> (Vec<[usize; 3]>, Vec<Vec3>) {
        let corners = vec![
            Vec3::new(10.0, 10.0, 10.0),
            Vec3::new(10.0, -10.0, -10.0),
            Vec3::new(-10.0, 10.0, -10.0),
            Vec3::new(-10.0, -10.0, 10.0),
        ];
        (vec![[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], corners)
    }

    #[test]
    fn a_certificate_holds_while_the_moves_fit_its_clearance_and_not_after() {
        let (faces, corners) = net();
        let attacker = [Vec3::ZERO];
        let mut c = NetClearance::default();
        c.after_full_test(&faces, &corners, &attacker, 1e-3, true);
        assert!(c.is_held());
        // The inscribed sphere's radius 20/(2·sqrt(3)) ≈ 5.77 m less the margin: 5.76 m, half of
        // it 2.88 m for each side.
        assert!((c.allowed_m - 10.0 / 3f64.sqrt()).abs() < 0.02, "{}", c.allowed_m);
        let moved = [Vec3::new(2.5, 0.0, 0.0)];
        assert!(c.proves_no_contact(&faces, &corners, &corners, &attacker, &moved));
        let corners_moved: Vec<Vec3> = corners.iter().map(|p| *p + Vec3::new(-2.8, 0.0, 0.0)).collect();
        assert!(
            c.proves_no_contact(&faces, &corners, &corners_moved, &attacker, &moved),
            "2.5 m, 2.8 m < 2.88 m"
        );
        let corners_moved: Vec<Vec3> = corners.iter().map(|p| *p + Vec3::new(-3.0, 0.0, 0.0)).collect();
        assert!(!c.proves_no_contact(&faces, &corners, &corners_moved, &attacker, &moved), "3 m > 2.88 m");
        assert!(!c.is_held());
        assert!(!c.proves_no_contact(&faces, &corners, &corners, &attacker, &attacker), "expired");
    }

    #[test]
    fn other_faces_a_missing_or_non_finite_position_void_the_certificate() {
        let (faces, corners) = net();
        let attacker = [Vec3::ZERO];
        for case in 0..4 {
            let mut c = NetClearance::default();
            c.after_full_test(&faces, &corners, &attacker, 1e-3, true);
            let proved = match case {
                0 => c.proves_no_contact(&faces[..3], &corners, &corners, &attacker, &attacker),
                1 => c.proves_no_contact(&faces, &corners[..3], &corners, &attacker, &attacker),
                2 => c.proves_no_contact(&faces, &corners, &corners, &attacker, &[Vec3::NAN]),
                _ => c.proves_no_contact(&faces, &corners, &corners, &[], &[]),
            };
            assert!(!proved, "case {case}");
        }
        // A step with contact, a face naming a missing corner or a non-finite position: no
        // certificate.
        let mut c = NetClearance::default();
        c.after_full_test(&faces, &corners, &attacker, 1e-3, false);
        assert!(!c.is_held());
        let mut c = NetClearance::default();
        c.after_full_test(&[[0, 1, 9]], &corners, &attacker, 1e-3, true);
        assert!(!c.is_held());
        let mut c = NetClearance::default();
        c.after_full_test(&faces, &corners, &[Vec3::INFINITY], 1e-3, true);
        assert!(!c.is_held());
    }

    #[test]
    fn attempts_back_off_while_certificates_do_not_last() {
        let (faces, corners) = net();
        let mut c = NetClearance::default();
        // Pressed on a face (0.1 mm off it): no useful clearance, and the next attempts wait.
        let on_face = [Vec3::new(10.0 / 3.0, 10.0 / 3.0, -10.0 / 3.0) * (1.0 - 1e-5)];
        let mut attempts = 0;
        for _ in 0..100 {
            attempts += usize::from(c.steps_until_retry == 0);
            c.after_full_test(&faces, &corners, &on_face, 1e-3, true);
            assert!(!c.is_held());
        }
        // The first attempt, then after waits of 4, 8, 16 and 32 steps (the next after 64).
        assert_eq!(attempts, 5, "{attempts}");
    }
}
