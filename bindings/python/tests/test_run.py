"""stringnet.run and the analyses: shapes, agreement with the CLI's files, errors as exceptions."""

import json
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import stringnet

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def default_run():
    return stringnet.run("default")


def test_default_run_is_herded_with_arrays_of_the_right_shapes(default_run):
    r = default_run
    assert r.summary["outcome"] == "herded"
    n_d, n_a = r.summary["n_defenders"], r.summary["n_attackers"]
    assert (n_d, n_a) == (20, 6)
    s = len(r.t)
    for a in (r.positions, r.velocities, r.inputs):
        assert a.dtype == np.float64 and a.shape == (s, n_d + n_a, 3)
        assert np.all(np.isfinite(a))
    assert r.roles == ["defender"] * n_d + ["attacker"] * n_a
    assert r.ids == list(range(n_d)) + list(range(n_a))
    # Sampled every record_every_s (0.1 s) from t = 0, plus the last step.
    assert r.t[0] == 0.0 and math.isclose(r.t[1], 0.1)
    assert math.isclose(r.t[-1], r.summary["sim_time_s"])
    assert np.all(np.diff(r.t) > 0)
    # Defenders start on the scenario's grid, attackers at the leader's formation.
    assert np.allclose(r.positions[0, 0], [45.0, -22.5, 20.0])
    assert np.allclose(r.positions[0, n_d], [-450.0, 100.0, 150.0])
    assert [n["state"] for n in r.nets] == ["none", "open", "closed"]
    assert r.events[-1]["kind"] == "finished" and r.events[-1]["outcome"] == "herded"


def test_same_seed_gives_identical_arrays(default_run):
    again = stringnet.run("default", seed=default_run.summary["seed"])
    assert np.array_equal(again.positions, default_run.positions)
    assert np.array_equal(again.inputs, default_run.inputs)
    a = {k: v for k, v in again.summary.items() if k != "wall_time_s"}
    b = {k: v for k, v in default_run.summary.items() if k != "wall_time_s"}
    assert a == b


def test_arrays_match_the_cli_trajectory(default_run, tmp_path):
    built = [REPO / "target" / p / "stringnet" for p in ("release", "debug")]
    exe = next((str(b) for b in built if b.exists()), shutil.which("stringnet"))
    if exe is None:
        pytest.skip("the stringnet CLI binary is not built (cargo build --release -p stringnet_cli)")
    subprocess.run([exe, "run", "default", "--out", str(tmp_path)], check=True, capture_output=True)
    rows = (tmp_path / "trajectory.csv").read_text().splitlines()[1:]
    last_t = rows[-1].split(",")[0]
    last = [r.split(",") for r in rows if r.split(",")[0] == last_t]
    attacker0 = next(r for r in last if r[2] == "attacker" and r[3] == "0")
    n_d = default_run.summary["n_defenders"]
    assert np.allclose(default_run.positions[-1, n_d], [float(x) for x in attacker0[4:7]], atol=1e-4)
    assert len({r.split(",")[0] for r in rows}) == len(default_run.t)
    cli = json.loads((tmp_path / "summary.json").read_text())
    assert cli["outcome"] == default_run.summary["outcome"]
    assert cli["steps"] == default_run.summary["steps"]
    assert json.loads((tmp_path / "net.json").read_text()) == default_run.nets


def test_a_dict_scenario_runs_like_its_file():
    tomllib = pytest.importorskip("tomllib", reason="tomllib needs Python >= 3.11")

    cfg = tomllib.loads((REPO / "scenarios" / "default.toml").read_text())
    cfg["time"] = dict(cfg.get("time", {}), t_max_s=5.0)
    r = stringnet.run(cfg)
    assert r.summary["outcome"] == "timeout"
    assert math.isclose(r.summary["sim_time_s"], 5.0)
    assert r.positions.shape == (51, 26, 3)


def test_bad_field_raises_scenario_error_naming_the_dotted_field():
    tomllib = pytest.importorskip("tomllib", reason="tomllib needs Python >= 3.11")

    cfg = tomllib.loads((REPO / "scenarios" / "default.toml").read_text())
    cfg["attackers"]["max_accel_mps2"] = -1.0
    with pytest.raises(stringnet.ScenarioError) as e:
        stringnet.run(cfg)
    assert e.value.field == "attackers.max_accel_mps2"
    assert "attackers.max_accel_mps2" in str(e.value)
    cfg["attackers"]["max_accel_mps2"] = 7.2
    cfg["attackers"]["unknown_key"] = 1
    with pytest.raises(stringnet.ScenarioError, match="unknown_key"):
        stringnet.run(cfg)


def test_bad_arguments_raise_value_error_not_a_crash(tmp_path):
    with pytest.raises(stringnet.ScenarioError, match="no-such-scenario"):
        stringnet.run("no-such-scenario")
    bad = tmp_path / "bad.toml"
    bad.write_text("this is = = not toml")
    with pytest.raises(stringnet.ScenarioError, match="bad.toml"):
        stringnet.run(bad)
    with pytest.raises(ValueError):
        stringnet.run(42)
    with pytest.raises(ValueError):
        stringnet.run("default", seed=-1)
    with pytest.raises(ValueError):
        stringnet.run({"time": {"dt_s": float("nan")}})
    assert issubclass(stringnet.ScenarioError, ValueError)


def test_formation_and_min_defenders_mirror_the_cli():
    f = stringnet.formation("sphere", 20, radius_m=73.56, max_edge_m=84.6)
    assert f["positions"].shape == (20, 3) and f["edges"].shape == (54, 2) and f["faces"].shape == (36, 3)
    assert np.allclose(np.linalg.norm(f["positions"], axis=1), 73.56)
    assert f["condition1_holds"] is True
    assert math.isclose(f["max_edge_m"] / 73.56, 1.084, abs_tol=2e-3)
    h = stringnet.formation("hemisphere", 20)
    assert h["faces"].shape[0] < 36
    m = stringnet.min_defenders(45.0, 84.6)
    assert m["n_defenders"] == 12 and m["n_defenders"] < 20
    with pytest.raises(ValueError, match="defenders"):
        stringnet.formation("sphere", 3)
    with pytest.raises(ValueError, match="shape"):
        stringnet.formation("cube", 20)
    with pytest.raises(ValueError, match="rho_ac_m"):
        stringnet.min_defenders(-1.0, 84.6)


def test_dominance_estimate_lies_inside_the_region():
    d = stringnet.dominance("default", directions=16)
    assert d["directions"].shape == (16, 3) and d["r_est_m"].shape == (16,)
    assert np.allclose(np.linalg.norm(d["directions"], axis=1), 1.0)
    # Theorem 3: Dom_est ⊆ Dom, so the estimate's boundary is no closer to P than Dom's.
    assert np.all(d["r_est_m"] >= d["r_true_lower_m"] - 1e-9)
    assert np.all(d["r_true_m"] > 40.0)
    # The planner's region (the default, as the CLI's) lies farther out than the paper's.
    paper = stringnet.dominance("default", directions=16, paper=True)
    assert d["mode"] == "planner" and paper["mode"] == "paper"
    assert np.all(d["r_true_m"] > paper["r_true_m"])
    with pytest.raises(ValueError, match="delta"):
        stringnet.dominance("default", directions=4, delta=1.0)
    with pytest.raises(ValueError, match="directions"):
        stringnet.dominance("default", directions=0)
