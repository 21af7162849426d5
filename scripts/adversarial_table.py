#!/usr/bin/env python3
"""Every attacker model of scenarios/adversarial/ on the four base geometries (default, head-on,
from-above, close-start): outcome, end time, fates and closest approach to P, as a markdown table.

Usage: python3 scripts/adversarial_table.py [STRINGNET_BINARY]  (default target/release/stringnet)
The scenario is the base geometry's TOML with the model's [attackers.model] section appended (the
scripted red team's waypoints are laid out for the default geometry; on the others they are kept
as they are). Runs are written under runs/adversarial-table/ and deleted afterwards.
"""
import json, os, re, shutil, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "stringnet")
MODELS = ["evade", "split-2", "split-3", "feint", "altitude", "press", "scripted"]
GEOMETRIES = ["default", "head-on", "from-above", "close-start"]


def model_section(name):
    text = open(os.path.join(ROOT, "scenarios", "adversarial", f"{name}.toml")).read()
    start = text.index("[attackers.model]")
    end = text.index("\n[defenders]", start)
    return text[start:end].strip() + "\n"


def with_model(geometry, model):
    text = open(os.path.join(ROOT, "scenarios", f"{geometry}.toml")).read()
    text = re.sub(r'^name = ".*"$', f'name = "{model}-on-{geometry}"', text, count=1, flags=re.M)
    return text + "\n" + model_section(model)


def main():
    out_root = tempfile.mkdtemp(prefix="adversarial-table-")
    print("| model | geometry | outcome | end [s] | fates (herded/breached/free) | closest to P [m] |")
    print("|---|---|---|---|---|---|")
    for model in MODELS:
        for geometry in GEOMETRIES:
            path = os.path.join(out_root, f"{model}-{geometry}.toml")
            open(path, "w").write(with_model(geometry, model))
            out = os.path.join(out_root, f"{model}-{geometry}")
            subprocess.run([BIN, "run", path, "--out", out, "--record", "summary", "--quiet"], check=True)
            s = json.load(open(os.path.join(out, "summary.json")))
            fates = [a["fate"] for a in s["attackers"]]
            counts = "/".join(str(fates.count(f)) for f in ("herded", "breached", "free"))
            print(f"| {model} | {geometry} | {s['outcome']} | {s['sim_time_s']:.1f} | {counts} | "
                  f"{s['min_attacker_gap_to_p_m']:.1f} |")
    shutil.rmtree(out_root)


if __name__ == "__main__":
    main()
