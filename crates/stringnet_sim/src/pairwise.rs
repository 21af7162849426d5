//! Reusable buffers of a step's pairwise terms (`docs/performance.md`, "Spatial grid"): the
//! avoidance's buffers (its sweep along `x` or its uniform hash grid), the defender–defender
//! avoidance terms and the closest-pair sweep's order. Rebuildable at
//! any time (not part of the state); allocation-free once warmed up.

use stringnet_math::Vec3;
use stringnet_math::avoidance::{AvoidanceParams, PairwiseBuffers, avoidance_accels_pairwise};
use stringnet_math::spatial_grid::closest_pair_sq;

/// Up to this many defenders the avoidance terms use the sweep along `x`; above it, the grid
/// (measured by callgrind over the first seconds of the large scenarios: the grid costs more at
/// 100 defenders, 5 % less at 200; `docs/performance.md`).
pub const BRUTE_FORCE_MAX_AGENTS: usize = 150;

/// The buffers; see the module docs.
#[derive(Debug, Clone, Default)]
pub struct PairwiseScratch {
    avoidance_buffers: PairwiseBuffers,
    avoidance_mps2: Vec<Vec3>,
    /// Defender ids sorted by `x`, kept between steps for the closest-pair sweep.
    closest_pair_order: Vec<usize>,
}

impl PairwiseScratch {
    /// Every defender's avoidance term `u_col` [m/s²; world] by defender id
    /// (`stringnet_math::avoidance::avoidance_accels_pairwise`).
    pub fn avoidance(
        &mut self,
        positions_m: &[Vec3],
        velocities_mps: &[Vec3],
        params: &AvoidanceParams,
    ) -> &[Vec3] {
        avoidance_accels_pairwise(
            positions_m,
            velocities_mps,
            params,
            BRUTE_FORCE_MAX_AGENTS,
            &mut self.avoidance_buffers,
            &mut self.avoidance_mps2,
        );
        &self.avoidance_mps2
    }

    /// The smallest squared distance between two of `positions_m` below `bound_sq`, else
    /// `bound_sq` (`stringnet_math::spatial_grid::closest_pair_sq`).
    pub fn closest_pair_sq(&mut self, positions_m: &[Vec3], bound_sq: f64) -> f64 {
        closest_pair_sq(positions_m, bound_sq, &mut self.closest_pair_order)
    }
}
