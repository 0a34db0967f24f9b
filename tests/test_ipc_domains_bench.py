"""benchmarks/ipc_domains.py on a tiny fake collection: a 2-action domain with 2 problems in the
pddl-instances layout (at the path of the script's ``blocks`` entry), the other collection absent."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "benchmarks" / "ipc_domains.py"

DOMAIN = """(define (domain tiny)
  (:requirements :strips :typing)
  (:types room ball)
  (:predicates (at ?r - room) (ball-at ?b - ball ?r - room) (holding ?b - ball) (door ?x - room ?y - room))
  (:action walk
    :parameters (?from - room ?to - room)
    :precondition (and (at ?from) (door ?from ?to))
    :effect (and (at ?to) (not (at ?from))))
  (:action pick
    :parameters (?b - ball ?r - room)
    :precondition (and (at ?r) (ball-at ?b ?r))
    :effect (and (holding ?b) (not (ball-at ?b ?r)))))
"""

# the problems write a type capitalised (PDDL names are case-insensitive), as IPC files do
PROBLEM = """(define (problem tiny-{i}) (:domain tiny)
  (:objects {rooms} - Room b1 - ball)
  (:init (at r0) {doors} (ball-at b1 r{last}))
  (:goal (holding b1)))
"""


def fake_root(tmp_path: Path) -> Path:
    root = tmp_path / "ipc"
    folder = root / "pddl-instances" / "ipc-2000" / "domains" / "blocks-strips-typed"
    (folder / "instances").mkdir(parents=True)
    (folder / "domain.pddl").write_text(DOMAIN)
    for i, n in ((1, 2), (2, 3)):
        rooms = " ".join(f"r{k}" for k in range(n))
        doors = " ".join(f"(door r{k} r{k + 1})" for k in range(n - 1))
        (folder / "instances" / f"instance-{i}.pddl").write_text(
            PROBLEM.format(i=i, rooms=rooms, doors=doors, last=n - 1))
    (root / "pddl-instances" / "COMMIT").write_text("0123abc\n")
    return root


def test_table_row_and_skip_line(tmp_path):
    root = fake_root(tmp_path)
    out_json = tmp_path / "result.json"
    r = subprocess.run([sys.executable, str(SCRIPT), "--root", str(root), "--domains", "blocks,zenotravel-strips",
                        "--problems", "2", "--json", str(out_json)],
                       capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-3000:]
    out = r.stdout
    # the absent collection: one skip line with the reason and the clone command
    assert "SKIP downward-benchmarks:" in out and "not found" in out
    assert "git clone --depth 1 https://github.com/aibasel/downward-benchmarks" in out
    assert "TEST DOUBLE" in out and "commit 0123abc" in out
    row = next(line for line in out.splitlines() if line.startswith("| blocks |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[2] == "ok 2/2"
    for cell in cells[3:6]:  # auto, lifted, fd: both solved, valid by ada and by unified-planning
        assert cell.startswith("2/2 · len 2.5 ·") and "ada 2/2" in cell and "UP 2/2" in cell, cell
    assert cells[6].endswith(" s") and "/2" in cells[6] and "exact ops" in cells[6], cells[6]
    assert "zenotravel-strips" not in [c.split("|")[1].strip() for c in out.splitlines() if c.startswith("| ")]

    data = json.loads(out_json.read_text())
    assert data["simulated"] is True
    (rec,) = data["domains"]
    assert rec["name"] == "blocks" and rec["problems"] == ["instance-1.pddl", "instance-2.pddl"]
    assert all(p["valid_up"] is True and p["up_source"] == "PDDLReader" for rows in rec["plans"].values() for p in rows)
    assert rec["learn"]["n_tasks"] == 2 and rec["learn"]["truth_operators"] == ["walk", "pick"]


def test_nothing_to_run_exits_2(tmp_path):
    r = subprocess.run([sys.executable, str(SCRIPT), "--root", str(tmp_path / "none"), "--problems", "1",
                        "--no-learn", "--no-up"], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 2
    assert "nothing could run" in r.stderr
    assert "SKIP pddl-instances:" in r.stdout and "git clone --depth 1 https://github.com/potassco/pddl-instances" in r.stdout
