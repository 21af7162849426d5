//! The sampled trajectory of a run, kept as numbers until a writer turns it into `trajectory.csv`
//! (here) or `trajectory.parquet` (the CLI): one row per agent per sample, in the order and with
//! the values that `docs/paper_map.md` ("What a run writes") lists. The CSV text is built straight
//! into a byte buffer with [`crate::fixed_decimal`], no `core::fmt` per field
//! (`docs/paper_map.md`, "Outputs and performance (issue 14)").

use crate::fixed_decimal::{push_fixed, push_u64};
use crate::phases::PhaseName;
use serde::{Deserialize, Serialize};
use std::io::Write;

/// The CSV header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str = "t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz\n";

/// Decimals of `t` in `trajectory.csv`.
pub const TIME_PLACES: u32 = 2;
/// Decimals of positions, velocities and inputs.
pub const STATE_PLACES: u32 = 4;
/// Decimals of the attitude quaternion.
pub const ATTITUDE_PLACES: u32 = 6;

/// What a row describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// An attacker.
    Attacker,
    /// A defender.
    Defender,
    /// A team's formation centre (the virtual body).
    Centre,
}

impl Role {
    /// The name in the `role` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Attacker => "attacker",
            Role::Defender => "defender",
            Role::Centre => "centre",
        }
    }
}

/// One row of the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryRow {
    /// Sample time [s].
    pub t_s: f64,
    /// The mission's phase (the earliest of the teams').
    pub phase: PhaseName,
    /// What the row describes.
    pub role: Role,
    /// Attacker, defender or team id.
    pub id: usize,
    /// Position [m; world].
    pub position_m: [f64; 3],
    /// Velocity [m/s; world].
    pub velocity_mps: [f64; 3],
    /// Commanded acceleration [m/s²; world].
    pub input_mps2: [f64; 3],
    /// `world_from_body` as `[w, x, y, z]` (the centre's attitude; `None` for agents).
    pub world_from_body: Option<[f64; 4]>,
}

/// Rows are formatted into a buffer of about this size before each write.
const CHUNK_BYTES: usize = 1 << 20;

/// The sampled rows of a run, in sample order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Every row, sample by sample.
    pub rows: Vec<TrajectoryRow>,
}

impl Trajectory {
    /// Writes `trajectory.csv` (header and rows) to `out` in chunks of about 1 MiB.
    pub fn write_csv<W: Write>(&self, mut out: W) -> std::io::Result<()> {
        let mut buf = Vec::with_capacity(CHUNK_BYTES + 512);
        buf.extend_from_slice(TRAJECTORY_HEADER.as_bytes());
        for row in &self.rows {
            push_row(&mut buf, row);
            if buf.len() >= CHUNK_BYTES {
                out.write_all(&buf)?;
                buf.clear();
            }
        }
        out.write_all(&buf)?;
        out.flush()
    }

    /// `trajectory.csv` as one string.
    pub fn to_csv(&self) -> String {
        let mut bytes = Vec::with_capacity(TRAJECTORY_HEADER.len() + 140 * self.rows.len());
        // Writing into a Vec cannot fail.
        let _ = self.write_csv(&mut bytes);
        // Every byte written is ASCII or a phase/role name, so this is valid UTF-8.
        String::from_utf8(bytes).unwrap_or_default()
    }
}

/// Appends one CSV line: `t` with 2 decimals, the state with 4, the attitude with 6.
pub fn push_row(buf: &mut Vec<u8>, row: &TrajectoryRow) {
    push_fixed::<TIME_PLACES>(buf, row.t_s);
    buf.push(b',');
    buf.extend_from_slice(row.phase.as_str().as_bytes());
    buf.push(b',');
    buf.extend_from_slice(row.role.as_str().as_bytes());
    buf.push(b',');
    push_u64(buf, row.id as u64);
    for v in row.position_m.iter().chain(&row.velocity_mps).chain(&row.input_mps2) {
        buf.push(b',');
        push_fixed::<STATE_PLACES>(buf, *v);
    }
    match row.world_from_body {
        Some(q) => {
            for v in q {
                buf.push(b',');
                push_fixed::<ATTITUDE_PLACES>(buf, v);
            }
        }
        None => buf.extend_from_slice(b",,,,"),
    }
    buf.push(b'\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::fmt::Write as _;

    /// The row formatting `trajectory.csv` had before issue 14 (one `format!` per row), kept only
    /// here as the oracle of the byte buffer writer.
    fn oracle_row(csv: &mut String, row: &TrajectoryRow) {
        let [x, y, z] = row.position_m;
        let [vx, vy, vz] = row.velocity_mps;
        let [ux, uy, uz] = row.input_mps2;
        let _ = write!(
            csv,
            "{:.2},{},{},{},{x:.4},{y:.4},{z:.4},{vx:.4},{vy:.4},{vz:.4},{ux:.4},{uy:.4},{uz:.4}",
            row.t_s,
            row.phase.as_str(),
            row.role.as_str(),
            row.id
        );
        let _ = match row.world_from_body {
            Some([w, qx, qy, qz]) => writeln!(csv, ",{w:.6},{qx:.6},{qy:.6},{qz:.6}"),
            None => writeln!(csv, ",,,,"),
        };
    }

    fn value() -> impl Strategy<Value = f64> {
        prop_oneof![
            -1e4f64..1e4,
            -1.0f64..1.0,
            any::<u64>().prop_map(f64::from_bits).prop_filter("finite", |x| x.is_finite()),
            Just(0.0),
            Just(-0.0),
            Just(1e-9),
            Just(1e21),
        ]
    }

    fn row() -> impl Strategy<Value = TrajectoryRow> {
        (
            0.0f64..1000.0,
            0usize..5,
            0usize..3,
            any::<usize>(),
            proptest::array::uniform9(value()),
            proptest::option::of(proptest::array::uniform4(value())),
        )
            .prop_map(|(t_s, phase, role, id, s, q)| TrajectoryRow {
                t_s,
                phase: [
                    PhaseName::Gathering,
                    PhaseName::Seeking,
                    PhaseName::Enclosing,
                    PhaseName::Herding,
                    PhaseName::Done,
                ][phase],
                role: [Role::Attacker, Role::Defender, Role::Centre][role],
                id,
                position_m: [s[0], s[1], s[2]],
                velocity_mps: [s[3], s[4], s[5]],
                input_mps2: [s[6], s[7], s[8]],
                world_from_body: q,
            })
    }

    proptest! {
        #[test]
        fn csv_is_byte_identical_to_the_format_oracle(rows in proptest::collection::vec(row(), 0..40)) {
            let trajectory = Trajectory { rows };
            let mut expected = String::from(TRAJECTORY_HEADER);
            for r in &trajectory.rows {
                oracle_row(&mut expected, r);
            }
            prop_assert_eq!(trajectory.to_csv(), expected);
        }
    }

    #[test]
    fn a_bundled_run_writes_the_format_oracles_bytes() {
        // Golden check on a whole run: every row the recorder samples, formatted both ways.
        let scenario = crate::scenario::load_scenario("twelve-vs-four").expect("bundled");
        let mut mission = crate::mission::Mission::new(scenario).expect("mission");
        let mut recorder = crate::recorder::Recorder::new(&mission, true);
        let outcome = mission.run(|m, r| recorder.observe(m, r));
        let files = recorder.clone().finish(&mission, outcome, 0.0);
        let trajectory = recorder.finish_outputs(&mission, outcome, 0.0).trajectory.expect("sampled");
        assert!(trajectory.rows.len() > 10_000);
        let mut expected = String::from(TRAJECTORY_HEADER);
        for r in &trajectory.rows {
            oracle_row(&mut expected, r);
        }
        assert!(files.trajectory_csv == expected, "the run's CSV is the format oracle's");
    }

    #[test]
    fn chunked_writes_equal_one_buffer() {
        let r = TrajectoryRow {
            t_s: 0.1,
            phase: PhaseName::Herding,
            role: Role::Centre,
            id: 3,
            position_m: [1.0, -0.0, 2.5],
            velocity_mps: [0.0; 3],
            input_mps2: [1e-9, 1e21, -3.25],
            world_from_body: Some([1.0, 0.0, 0.0, 0.0]),
        };
        let trajectory = Trajectory { rows: vec![r; 3 * CHUNK_BYTES / 100] };
        let mut expected = String::from(TRAJECTORY_HEADER);
        for r in &trajectory.rows {
            oracle_row(&mut expected, r);
        }
        let csv = trajectory.to_csv();
        assert!(csv.len() > 2 * CHUNK_BYTES);
        assert!(csv == expected, "chunk boundaries must not change the text");
        assert!(csv.contains("\n0.10,herding,centre,3,1.0000,-0.0000,2.5000,0.0000,0.0000,0.0000,0.0000,1000000000000000000000.0000,-3.2500,1.000000,0.000000,0.000000,0.000000\n"));
    }
}
