//! Reusable buffers of a step's pairwise terms (`docs/performance.md`, "Pair list"): the
//! defenders' Verlet pair list, shared by the defender–defender avoidance and the closest-pair
//! metric, the avoidance terms and the closest-pair sweep's order. Rebuildable at any time (not
//! part of the state: any contents give the same terms to the last bit); allocation-free once
//! warmed up.

use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, avoidance_accels_over_pairs};
use stringnet_math::pair_list::PairList;
use stringnet_math::spatial_grid::closest_pair_sq;

/// The pair list's skin [m]: pairs within the avoidance's blending range plus this are listed,
/// and the list is rebuilt once a defender has moved half of it (at `v̄_d` ≈ 10 m/s and the
/// default step, every 25 steps or more). Larger lists more pairs per step, smaller rebuilds more
/// often; any value gives the same terms (`docs/performance.md`).
pub const PAIR_LIST_SKIN_M: f64 = 5.0;

/// The buffers; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct PairwiseScratch {
    list: PairList,
    avoidance_mps2: Vec<Vec3>,
    /// Defender ids sorted by `x`, kept between steps for the closest-pair sweep.
    closest_pair_order: Vec<usize>,
}

impl PairwiseScratch {
    /// Every defender's avoidance term `u_col` [m/s²; world] by defender id
    /// (`stringnet_math::avoidance::avoidance_accels_over_pairs` over the pair list).
    pub fn avoidance(
        &mut self,
        positions_m: &[Vec3],
        velocities_mps: &[Vec3],
        params: &AvoidanceParams,
    ) -> &[Vec3] {
        let pairs = self.list.pairs(positions_m, params.blend_outer_m, PAIR_LIST_SKIN_M);
        avoidance_accels_over_pairs(positions_m, velocities_mps, params, pairs, &mut self.avoidance_mps2);
        &self.avoidance_mps2
    }

    /// The smallest squared distance between two of `positions_m` below `bound_sq`, else
    /// `bound_sq`, to the last bit (a minimum does not depend on the order). Within the
    /// avoidance's blending range (`params`, the list's cut-off) the pair list holds every pair
    /// that can be below the bound; beyond it, the sweep along `x`
    /// (`stringnet_math::spatial_grid::closest_pair_sq`).
    pub fn closest_pair_sq(&mut self, positions_m: &[Vec3], bound_sq: f64, params: &AvoidanceParams) -> f64 {
        let cutoff_m = params.blend_outer_m;
        if bound_sq > cutoff_m * cutoff_m || bound_sq.is_nan() {
            return closest_pair_sq(positions_m, bound_sq, &mut self.closest_pair_order);
        }
        self.list
            .pairs(positions_m, cutoff_m, PAIR_LIST_SKIN_M)
            .iter()
            .fold(bound_sq, |closest_sq, &(i, j)| {
                closest_sq.min(positions_m[i].distance_squared(positions_m[j]))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Claim: along a motion, the closest pair below the running bound through the pair list
        /// equals the sweep's (and so the double loop's) to the last bit, whether the bound is
        /// within the list's cut-off or not.
        #[test]
        fn closest_pair_through_the_list_equals_the_sweep(
            start in prop::collection::vec((-40.0..40.0f64, -40.0..40.0f64, -15.0..15.0f64), 2..40),
            moves in prop::collection::vec(prop::collection::vec((-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64), 40), 1..40),
        ) {
            let mut points: Vec<Vec3> = start.iter().map(|&(x, y, z)| Vec3::new(x, y, z)).collect();
            let params = AvoidanceParams::defender_default();
            let (mut scratch, mut order) = (PairwiseScratch::default(), Vec::new());
            let mut bound_sq = f64::INFINITY;
            for step in moves {
                for (p, &(x, y, z)) in points.iter_mut().zip(&step) {
                    *p += Vec3::new(x, y, z);
                }
                let sweep = closest_pair_sq(&points, bound_sq, &mut order);
                let listed = scratch.closest_pair_sq(&points, bound_sq, &params);
                prop_assert_eq!(listed.to_bits(), sweep.to_bits());
                bound_sq = sweep;
            }
        }
    }
}
