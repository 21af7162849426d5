//! (feature `mcap`) A run's positions as an MCAP file for Foxglove: one JSON message per
//! `trajectory.csv` sample on the topic `/stringnet/agents`, logged at the sample's simulated
//! time, with the full-precision positions of the data file (not the page's rounded ones).

use crate::InputError;
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The topic the positions are written on.
pub const TOPIC: &str = "/stringnet/agents";

/// The JSON schema of a message.
const SCHEMA: &str = r#"{"type":"object","title":"stringnet.Agents","properties":{
"t_s":{"type":"number","description":"simulated time [s]"},
"attackers":{"type":"array","items":{"type":"array","items":{"type":"number"}},"description":"[x, y, z] per attacker id [m; world]"},
"defenders":{"type":"array","items":{"type":"array","items":{"type":"number"}},"description":"[x, y, z] per defender id [m; world]"}}}"#;

/// One sample: every agent's position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentsMessage {
    /// Simulated time [s].
    pub t_s: f64,
    /// Attacker positions by id [m; world].
    pub attackers: Vec<[f64; 3]>,
    /// Defender positions by id [m; world].
    pub defenders: Vec<[f64; 3]>,
}

/// Reads `trajectory.csv` into one message per sample time.
pub fn samples(csv: &str) -> Result<Vec<AgentsMessage>, InputError> {
    let bad = |line: usize, what: &str| InputError(format!("trajectory.csv: line {line}: {what}"));
    let mut out: Vec<AgentsMessage> = Vec::new();
    let mut frame_t = "";
    for (i, line) in csv.lines().enumerate().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let [t, _, role, id, x, y, z, ..] = cols[..] else {
            return Err(bad(i + 1, "expected at least 7 columns"));
        };
        let num = |name: &str, s: &str| {
            s.parse::<f64>().map_err(|_| bad(i + 1, &format!("{name}: expected a number")))
        };
        if t != frame_t || out.is_empty() {
            out.push(AgentsMessage { t_s: num("t", t)?, attackers: Vec::new(), defenders: Vec::new() });
            frame_t = t;
        }
        let list = match (role, out.last_mut()) {
            ("attacker", Some(m)) => &mut m.attackers,
            ("defender", Some(m)) => &mut m.defenders,
            _ => continue,
        };
        let id: usize = id.parse().map_err(|_| bad(i + 1, "id: expected a non-negative integer"))?;
        if id != list.len() {
            return Err(bad(i + 1, &format!("id: expected {role} {} next, found {id}", list.len())));
        }
        list.push([num("x", x)?, num("y", y)?, num("z", z)?]);
    }
    Ok(out)
}

/// Writes the MCAP file of the run folder `dir` to `path`.
pub fn write_mcap(dir: &Path, path: &Path) -> Result<usize> {
    let csv_path = dir.join("trajectory.csv");
    let csv = std::fs::read_to_string(&csv_path)
        .map_err(|e| InputError(format!("{}: cannot read: {e}", csv_path.display())))?;
    let messages = samples(&csv)?;
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut writer = mcap::Writer::new(&mut buf).context("starting the MCAP file")?;
    let schema = writer.add_schema("stringnet.Agents", "jsonschema", SCHEMA.as_bytes())?;
    let channel = writer.add_channel(schema, TOPIC, "json", &BTreeMap::new())?;
    for (sequence, m) in messages.iter().enumerate() {
        let log_time = (m.t_s * 1e9).round().max(0.0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: u32::try_from(sequence).unwrap_or(u32::MAX),
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, &serde_json::to_vec(m)?)?;
    }
    writer.finish().context("finishing the MCAP file")?;
    drop(writer);
    crate::output::write_atomic(path, buf.get_ref())?;
    Ok(messages.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mcap_round_trips_the_positions_of_trajectory_csv() {
        let dir = std::env::temp_dir().join(format!("stringnet-mcap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = "t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz\n\
            0,gathering,attacker,0,-450.125,100,150,0,0,0,0,0,0,,,,\n\
            0,gathering,defender,0,45,-22.5,20.000001,0,0,0,0,0,0,,,,\n\
            0,gathering,defender,1,45,-7.5,20,0,0,0,0,0,0,,,,\n\
            0,gathering,centre,0,45,-15,20,0,0,0,0,0,0,1,0,0,0\n\
            0.1,gathering,attacker,0,-449.9,100.03,150.0123456789,0,0,0,0,0,0,,,,\n\
            0.1,gathering,defender,0,45.1,-22.5,20,0,0,0,0,0,0,,,,\n\
            0.1,gathering,defender,1,45.2,-7.5,20,0,0,0,0,0,0,,,,\n";
        std::fs::write(dir.join("trajectory.csv"), csv).unwrap();
        let file = dir.join("run.mcap");
        assert_eq!(write_mcap(&dir, &file).unwrap(), 2);
        let bytes = std::fs::read(&file).unwrap();
        let read: Vec<(u64, AgentsMessage)> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| {
                let m = m.unwrap();
                assert_eq!(m.channel.topic, TOPIC);
                (m.log_time, serde_json::from_slice(&m.data).unwrap())
            })
            .collect();
        let expected = samples(csv).unwrap();
        assert_eq!(read.len(), expected.len());
        for ((log_time, got), want) in read.iter().zip(&expected) {
            assert_eq!(*log_time, (want.t_s * 1e9).round() as u64);
            assert_eq!(got.attackers.len(), want.attackers.len());
            assert_eq!(got.defenders.len(), 2);
            for (g, w) in
                got.attackers.iter().chain(&got.defenders).zip(want.attackers.iter().chain(&want.defenders))
            {
                for k in 0..3 {
                    assert!((g[k] - w[k]).abs() <= 1e-12 * w[k].abs().max(1.0), "{g:?} vs {w:?}");
                }
            }
        }
        assert_eq!(expected[1].attackers[0], [-449.9, 100.03, 150.0123456789]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
