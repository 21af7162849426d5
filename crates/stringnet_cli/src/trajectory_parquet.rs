//! `trajectory.parquet` (`stringnet run --trajectory-format parquet`): the rows and columns of
//! `trajectory.csv` as typed, zstd-compressed Parquet columns: `t` f64, `phase` and `role` utf8,
//! `id` u64, `x … uz` f64, `qw … qz` nullable f64 (null for agents). Every number is the value the
//! CSV's text holds (rounded to its decimals), so both formats give a reader the same table
//! (`docs/paper_map.md`, "Outputs and performance (issue 14)").

use crate::InputError;
use anyhow::{Context, Result};
use arrow_array::builder::{Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{Array, ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::properties::WriterProperties;
use parquet::schema::types::ColumnPath;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use stringnet_sim::fixed_decimal::quantise;
use stringnet_sim::phases::PhaseName;
use stringnet_sim::trajectory::{ATTITUDE_PLACES, Role, STATE_PLACES, TIME_PLACES, TrajectoryRow};

/// The file's name in a run folder.
pub const FILE_NAME: &str = "trajectory.parquet";

/// The float columns after `id`, in the CSV's order.
const STATE_COLUMNS: [&str; 9] = ["x", "y", "z", "vx", "vy", "vz", "ux", "uy", "uz"];
/// The attitude columns (null for agents).
const ATTITUDE_COLUMNS: [&str; 4] = ["qw", "qx", "qy", "qz"];
/// Rows per record batch.
const BATCH_ROWS: usize = 1 << 16;

fn schema() -> Arc<Schema> {
    let mut fields = vec![
        Field::new("t", DataType::Float64, false),
        Field::new("phase", DataType::Utf8, false),
        Field::new("role", DataType::Utf8, false),
        Field::new("id", DataType::UInt64, false),
    ];
    fields.extend(STATE_COLUMNS.iter().map(|c| Field::new(*c, DataType::Float64, false)));
    fields.extend(ATTITUDE_COLUMNS.iter().map(|c| Field::new(*c, DataType::Float64, true)));
    Arc::new(Schema::new(fields))
}

/// zstd; dictionary pages (the default) for the repeating columns, byte-stream-split for the
/// state and the attitude.
fn properties() -> WriterProperties {
    let mut builder = WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_max_row_group_row_count(Some(1 << 20));
    for c in STATE_COLUMNS.iter().chain(&ATTITUDE_COLUMNS) {
        let path = ColumnPath::from(*c);
        builder = builder
            .set_column_dictionary_enabled(path.clone(), false)
            .set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT);
    }
    builder.build()
}

fn batch(schema: &Arc<Schema>, rows: &[TrajectoryRow]) -> Result<RecordBatch> {
    let mut t = Float64Builder::with_capacity(rows.len());
    let mut phase = StringBuilder::with_capacity(rows.len(), 9 * rows.len());
    let mut role = StringBuilder::with_capacity(rows.len(), 8 * rows.len());
    let mut id = UInt64Builder::with_capacity(rows.len());
    let mut state: Vec<Float64Builder> = (0..9).map(|_| Float64Builder::with_capacity(rows.len())).collect();
    let mut attitude: Vec<Float64Builder> =
        (0..4).map(|_| Float64Builder::with_capacity(rows.len())).collect();
    for r in rows {
        t.append_value(quantise::<TIME_PLACES>(r.t_s));
        phase.append_value(r.phase.as_str());
        role.append_value(r.role.as_str());
        id.append_value(r.id as u64);
        let values = r.position_m.iter().chain(&r.velocity_mps).chain(&r.input_mps2);
        for (b, v) in state.iter_mut().zip(values) {
            b.append_value(quantise::<STATE_PLACES>(*v));
        }
        for (k, b) in attitude.iter_mut().enumerate() {
            b.append_option(r.world_from_body.map(|q| quantise::<ATTITUDE_PLACES>(q[k])));
        }
    }
    let mut columns: Vec<ArrayRef> =
        vec![Arc::new(t.finish()), Arc::new(phase.finish()), Arc::new(role.finish()), Arc::new(id.finish())];
    columns.extend(state.iter_mut().chain(attitude.iter_mut()).map(|b| Arc::new(b.finish()) as ArrayRef));
    RecordBatch::try_new(schema.clone(), columns).context("trajectory.parquet: building a record batch")
}

/// Writes `rows` as `trajectory.parquet` to `out`.
pub fn write_parquet<W: Write + Send>(rows: &[TrajectoryRow], out: W) -> Result<()> {
    let schema = schema();
    let mut writer = ArrowWriter::try_new(out, schema.clone(), Some(properties()))
        .context("trajectory.parquet: starting the writer")?;
    for chunk in rows.chunks(BATCH_ROWS) {
        writer.write(&batch(&schema, chunk)?).context("trajectory.parquet: writing rows")?;
    }
    writer.close().context("trajectory.parquet: finishing the file")?;
    Ok(())
}

fn column<'a, T: 'static>(batch: &'a RecordBatch, name: &str, file: &str) -> Result<&'a T, InputError> {
    batch
        .column_by_name(name)
        .and_then(|c| c.as_any().downcast_ref::<T>())
        .ok_or_else(|| InputError(format!("{file}: column {name}: missing or of the wrong type")))
}

fn phase_of(name: &str) -> Option<PhaseName> {
    [PhaseName::Gathering, PhaseName::Seeking, PhaseName::Enclosing, PhaseName::Herding, PhaseName::Done]
        .into_iter()
        .find(|p| p.as_str() == name)
}

fn role_of(name: &str) -> Option<Role> {
    [Role::Attacker, Role::Defender, Role::Centre].into_iter().find(|r| r.as_str() == name)
}

/// Reads `trajectory.parquet` back into rows (the values the CSV's text holds); a malformed file
/// is bad input naming the file, the row and the column.
pub fn read_parquet(path: &Path) -> Result<Vec<TrajectoryRow>> {
    let file_name = path.display().to_string();
    let bad = |what: String| InputError(format!("{file_name}: {what}"));
    let file = std::fs::File::open(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .and_then(|b| b.with_batch_size(BATCH_ROWS).build())
        .map_err(|e| bad(format!("not a Parquet file: {e}")))?;
    let mut rows = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| bad(format!("cannot decode: {e}")))?;
        let t = column::<Float64Array>(&batch, "t", &file_name)?;
        let phase = column::<StringArray>(&batch, "phase", &file_name)?;
        let role = column::<StringArray>(&batch, "role", &file_name)?;
        let id = column::<UInt64Array>(&batch, "id", &file_name)?;
        let state = STATE_COLUMNS
            .iter()
            .map(|c| column::<Float64Array>(&batch, c, &file_name))
            .collect::<Result<Vec<_>, _>>()?;
        let attitude = ATTITUDE_COLUMNS
            .iter()
            .map(|c| column::<Float64Array>(&batch, c, &file_name))
            .collect::<Result<Vec<_>, _>>()?;
        for i in 0..batch.num_rows() {
            let row = rows.len();
            let phase = phase_of(phase.value(i)).ok_or_else(|| bad(format!("row {row}: phase: unknown")))?;
            let role = role_of(role.value(i)).ok_or_else(|| bad(format!("row {row}: role: unknown")))?;
            let v = |k: usize| state[k].value(i);
            let world_from_body = if attitude.iter().all(|a| a.is_valid(i)) {
                Some([attitude[0].value(i), attitude[1].value(i), attitude[2].value(i), attitude[3].value(i)])
            } else {
                None
            };
            rows.push(TrajectoryRow {
                t_s: t.value(i),
                phase,
                role,
                id: usize::try_from(id.value(i)).map_err(|_| bad(format!("row {row}: id: too large")))?,
                position_m: [v(0), v(1), v(2)],
                velocity_mps: [v(3), v(4), v(5)],
                input_mps2: [v(6), v(7), v(8)],
                world_from_body,
            });
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use stringnet_sim::trajectory::Trajectory;

    fn rows() -> Vec<TrajectoryRow> {
        (0..70_000)
            .map(|k| {
                let x = f64::from(k);
                TrajectoryRow {
                    t_s: 0.1 * (x / 13.0).floor(),
                    phase: [PhaseName::Gathering, PhaseName::Herding][k as usize % 2],
                    role: [Role::Attacker, Role::Defender, Role::Centre][k as usize % 3],
                    id: k as usize % 13,
                    position_m: [x.sin() * 1e3, -x * 1e-7, 1.0 / (x + 1.0)],
                    velocity_mps: [-0.0, 1e21, x.cos()],
                    input_mps2: [0.000_05 * x, -x, 0.125],
                    world_from_body: (k % 3 == 2).then(|| [x.cos(), x.sin(), 0.0, -1e-9]),
                }
            })
            .collect()
    }

    #[test]
    fn parquet_round_trips_to_the_csv_text() {
        let rows = rows();
        let dir = std::env::temp_dir().join(format!("stringnet-parquet-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(FILE_NAME);
        write_parquet(&rows, std::fs::File::create(&path).unwrap()).unwrap();
        let back = read_parquet(&path).unwrap();
        assert_eq!(back.len(), rows.len());
        // The values read back are the CSV's: formatting them again gives the same text.
        let csv = Trajectory { rows: rows.clone() }.to_csv();
        assert!(
            Trajectory { rows: back.clone() }.to_csv() == csv,
            "the Parquet rows format to the CSV's text"
        );
        // And every number equals the CSV field parsed.
        for (line, r) in csv.lines().skip(1).zip(&back) {
            let fields: Vec<&str> = line.split(',').collect();
            assert_eq!(fields[0].parse::<f64>().unwrap().to_bits(), r.t_s.to_bits());
            assert_eq!((fields[1], fields[2]), (r.phase.as_str(), r.role.as_str()));
            let state = r.position_m.iter().chain(&r.velocity_mps).chain(&r.input_mps2);
            for (text, v) in fields[4..13].iter().zip(state) {
                assert_eq!(text.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{line}");
            }
            assert_eq!(fields[13].is_empty(), r.world_from_body.is_none());
        }
        let mut again = Vec::new();
        write_parquet(&rows, &mut again).unwrap();
        assert!(again == std::fs::read(&path).unwrap(), "deterministic bytes");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_file_that_is_not_parquet_is_bad_input_naming_it() {
        let dir = std::env::temp_dir().join(format!("stringnet-parquet-bad-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(FILE_NAME);
        std::fs::write(&path, b"t,phase\n").unwrap();
        let e = read_parquet(&path).unwrap_err();
        assert!(e.downcast_ref::<InputError>().is_some() && e.to_string().contains(FILE_NAME), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
