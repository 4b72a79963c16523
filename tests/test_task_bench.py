"""`stamp bench planning` writes DESIGN.md's JSON (a small run: one size, two depths, one trial)."""

from __future__ import annotations

import json
from pathlib import Path

from stamp.planner.app.bench_planning import run_bench


def test_bench_json(tmp_path: Path) -> None:
    out = tmp_path / "bench.json"
    run_bench(trials=1, json_path=str(out), timeout=30.0, sizes=(6,), depths=(0, 2))
    d = json.loads(out.read_text())
    assert d["kind"] == "planning" and "machine" in d
    assert {r["case"] for r in d["per_case"]} == set(range(1, 9))
    assert all(r["trials"] == 1 and r["median_s"] > 0 for r in d["per_case"])
    rows = d["scaling"]
    assert [(r["objects"], r["depth"]) for r in rows] == [(6, 0), (6, 2)]
    for r in rows:
        assert set(r) >= {"objects", "depth", "stamp_s", "external_s", "stamp_len", "external_len"}
        assert r["stamp_len"] == r["external_len"] == 3 + r["depth"]
