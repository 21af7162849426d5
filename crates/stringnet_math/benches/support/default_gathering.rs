//! The default scenario's gathering instance (design "Default scenario"), shared by the gathering
//! benches and the comparison example.

// Each bench or example uses a different subset of these fields.
#![allow(dead_code)]

use stringnet_math::Vec3;
use stringnet_math::formation::formations;
use stringnet_math::gathering::GatheringProblem;

/// Inputs of the default scenario's gathering plan.
pub struct DefaultGathering {
    /// 20 defenders at rest on the 5 × 4 grid at z = 20 m [m; world].
    pub defenders: Vec<Vec3>,
    /// Planar formation slots (real plane, `k_pl = (R̄_sb − 4)/R_hs^max`) [m; body].
    pub slots: Vec<Vec3>,
    /// Attackers' centre of mass [m; world].
    pub attackers_centre: Vec3,
    /// `k_pl ρ_sn` [m].
    pub plane_radius_m: f64,
    /// `ρ_sn` [m].
    pub rho_sn_m: f64,
    /// `k_pl`.
    pub k_pl: f64,
}

impl DefaultGathering {
    /// Builds the instance (the 20-point Thomson plane from `formation::formations`).
    pub fn new() -> Self {
        let mut defenders = Vec::new();
        for x in [45.0, 60.0, 75.0, 90.0, 105.0] {
            for y in [-22.5, -7.5, 7.5, 22.5] {
                defenders.push(Vec3::new(x, y, 20.0));
            }
        }
        let leader = Vec3::new(-450.0, 100.0, 150.0);
        let followers = [Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z, Vec3::X].map(|o| leader + 25.0 * o);
        let attackers_centre = (leader + followers.iter().sum::<Vec3>()) / 6.0;
        let (rho_ac, b_d, r_sb) = (45.0_f64, 10.0_f64, 84.6_f64);
        let rho_sn_m = ((rho_ac + b_d).powi(2) + r_sb * r_sb / 3.0).sqrt();
        let f = formations(20, rho_sn_m, 1.0).expect("20-point formations");
        let k_pl = (r_sb - 4.0) / f.hemisphere_max_edge_m();
        let f = f.with_k_pl(k_pl).expect("k_pl > 0");
        Self {
            defenders,
            slots: f.plane_in_body,
            attackers_centre,
            plane_radius_m: k_pl * rho_sn_m,
            rho_sn_m,
            k_pl,
        }
    }

    /// The planner's problem for this instance.
    pub fn problem(&self) -> GatheringProblem<'_> {
        GatheringProblem {
            defenders_m: &self.defenders,
            plane_slots_in_body: &self.slots,
            attackers_centre_m: self.attackers_centre,
            protected_centre_m: Vec3::ZERO,
            protected_radius_m: 40.0,
            attackers_radius_m: 45.0,
            attackers_max_speed_mps: (7.2_f64 / 0.2).sqrt(),
            defenders_max_accel_mps2: 21.0,
            drag_coeff: 0.2,
            plane_radius_m: self.plane_radius_m,
        }
    }
}
