"""trajectory.parquet (`stringnet run --trajectory-format parquet`) read by pyarrow and pandas as
they are: the CSV's rows, columns and values, typed (issue 14)."""

import shutil
import subprocess
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest

REPO = Path(__file__).resolve().parents[3]
COLUMNS = "t,phase,role,id,x,y,z,vx,vy,vz,ux,uy,uz,qw,qx,qy,qz".split(",")


def stringnet_exe():
    """The CLI binary: the built one, else built here (never skipped)."""
    built = [REPO / "target" / p / "stringnet" for p in ("release", "debug")]
    exe = next((str(b) for b in built if b.exists()), shutil.which("stringnet"))
    if exe is None:
        subprocess.run(["cargo", "build", "-q", "-p", "stringnet_cli"], cwd=REPO, check=True)
        exe = str(REPO / "target" / "debug" / "stringnet")
    return exe


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    exe = stringnet_exe()
    root = tmp_path_factory.mktemp("parquet")
    for fmt in ("csv", "parquet"):
        subprocess.run(
            [exe, "run", "twelve-vs-four", "--trajectory-format", fmt, "--out", str(root / fmt)],
            check=True,
            capture_output=True,
        )
    return root


def test_pyarrow_reads_the_typed_columns(runs):
    table = pq.read_table(runs / "parquet" / "trajectory.parquet")
    assert table.column_names == COLUMNS
    types = dict(zip(table.column_names, table.schema.types))
    assert types["t"] == pa.float64() and types["id"] == pa.uint64()
    assert types["phase"] == pa.string() and types["role"] == pa.string()
    assert all(types[c] == pa.float64() for c in COLUMNS[4:])
    assert all(table.schema.field(c).nullable for c in ("qw", "qx", "qy", "qz"))
    assert not table.schema.field("x").nullable


def test_pandas_reads_the_csv_table(runs):
    frame = pd.read_parquet(runs / "parquet" / "trajectory.parquet")
    # Arrow's CSV reader parses floats exactly (correctly rounded); empty attitudes are nulls.
    csv = pacsv.read_csv(runs / "csv" / "trajectory.csv").to_pandas()
    assert len(frame) == len(csv) > 1000
    assert list(frame.columns) == list(csv.columns)
    for c in ("phase", "role"):
        assert frame[c].tolist() == csv[c].tolist()
    assert frame["id"].astype("int64").tolist() == csv["id"].tolist()
    # Every number is the CSV's value exactly; agents have null attitudes, centres full ones.
    for c in COLUMNS[4:] + ["t"]:
        a, b = frame[c].to_numpy(), csv[c].to_numpy()
        assert ((a == b) | (pd.isna(a) & pd.isna(b))).all(), c
    centre = frame["role"] == "centre"
    assert frame.loc[centre, "qw"].notna().all() and frame.loc[~centre, "qw"].isna().all()
