"""Bench executors: local processes and Ray give the same trials; a raising trial is reported; Ctrl-C and --resume.

The Ray tests start a local Ray with 2 CPUs (once per test process) and skip only where ray is not
installed (CI installs the ``ray`` extra and checks that it imports).
"""

from __future__ import annotations

import importlib.util
import json
import socket
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import pytest

from stamp.planner.app import bench_run
from stamp.planner.app.bench_exec import LocalExecutor, Trial, TrialResult, call_trial, local_kwargs
from stamp.planner.app.cli import main

needs_ray = pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="ray is not installed (pip install 'social-tamp[ray]')")

# Two scenes, one phrasing each: two quick trials of `bench commands` (one knowledge manager each).
CORPUS = ('[[group]]\nscene = "cup_table"\ngoal = ["graspedBy(obj_human,obj_cup)"]\nphrasings = ["Pass me the mug"]\n'
          '[[group]]\nscene = "drinks_table"\ngoal = ["inContGeneric(obj_cup,obj_coffee)"]\nphrasings = ["Can I have a mug of coffee?"]\n')


@pytest.fixture(scope="module")
def local_ray() -> Iterator[Any]:
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


def _outcomes(path: Path) -> dict[str, tuple]:
    """Per trial: what must not depend on where it ran (times may)."""
    data = json.loads(path.read_text())
    assert data["complete"] is True
    return {r["trial"]: (r["success"], r["failure"], r.get("retries"), r.get("metrics")) for r in data["trial_results"]}


@needs_ray
def test_ray_gives_the_local_outcomes_of_each_trial(tmp_path: Path, local_ray: Any) -> None:
    base = ["bench", "cases", "--trials", "1", "--cases", "1,2", "--jobs", "2"]
    assert main(base + ["--out", str(tmp_path / "local"), "--json", str(tmp_path / "local.json")]) == 0
    assert main(base + ["--executor", "ray", "--out", str(tmp_path / "ray"), "--json", str(tmp_path / "ray.json")]) == 0
    local, on_ray = _outcomes(tmp_path / "local.json"), _outcomes(tmp_path / "ray.json")
    assert sorted(local) == ["case1/seed0", "case2/seed0"]
    assert on_ray == local  # success, failure, retries and the measured metrics, trial by trial
    data = json.loads((tmp_path / "ray.json").read_text())
    assert data["executor"]["name"] == "ray" and data["executor"]["cpus"] == 2
    assert [r["case"] for r in data["per_case"]] == [1, 2]
    assert (tmp_path / "ray" / "table2.csv").is_file() and (tmp_path / "ray" / "table2.png").is_file()


def _raising_trials() -> list[Trial]:
    return [Trial("a", {"s": "[1, 2]"}), Trial("bad", {"s": "{not json"}), Trial("c", {"s": '"x"'})]


def _by_key(results: Iterator[TrialResult]) -> dict[str, TrialResult]:
    return {r.trial.key: r for r in results}


def _check_raising(results: dict[str, TrialResult]) -> None:
    assert results["a"].value == [1, 2] and results["a"].error is None
    assert results["c"].value == "x" and results["c"].error is None
    assert results["bad"].value is None and results["bad"].error.startswith("JSONDecodeError: ")


def test_a_raising_trial_is_reported_locally_and_the_others_finish() -> None:
    ex = LocalExecutor(2)
    try:
        _check_raising(_by_key(ex.map_trials(json.loads, _raising_trials())))
    finally:
        ex.close()


@needs_ray
def test_a_raising_trial_is_reported_on_ray_and_the_others_finish(local_ray: Any) -> None:
    from stamp.planner.app.bench_ray import RayExecutor

    ex = RayExecutor(None, 2)
    _check_raising(_by_key(ex.map_trials(json.loads, _raising_trials())))
    ex.close()
    assert local_ray.is_initialized()  # a Ray the caller started is left running


@needs_ray
def test_a_bench_reports_a_raising_trial_and_goes_on(tmp_path: Path, local_ray: Any, capsys: pytest.CaptureFixture[str]) -> None:
    corpus = tmp_path / "corpus.toml"
    corpus.write_text(CORPUS.replace('"drinks_table"', '"no_such_scene"'), encoding="utf-8")
    out = tmp_path / "bench.json"
    assert main(["bench", "commands", "--corpus", str(corpus), "--executor", "ray", "--json", str(out)]) == 1
    data = json.loads(out.read_text())
    by_trial = {r["trial"]: r for r in data["trial_results"]}
    assert "unknown scene 'no_such_scene'" in by_trial["scene:no_such_scene"]["error"]
    assert "error" not in by_trial["scene:cup_table"] and by_trial["scene:cup_table"]["rows"][0]["ok"]
    assert data["passed"] == 1 and [m["problem"] for m in data["misses"]] == ["trial raised"]
    assert "trial scene:no_such_scene failed: KBError" in capsys.readouterr().err


class _InterruptedAfter:
    """Runs trials here, one by one, and is interrupted (Ctrl-C) after ``n`` of them."""

    name = "local"

    def __init__(self, n: int) -> None:
        self.n = n

    def describe(self) -> dict[str, Any]:
        return {"name": self.name}

    def map_trials(self, fn: Callable[..., Any], trials: Sequence[Trial]) -> Iterator[TrialResult]:
        for i, t in enumerate(trials):
            if i == self.n:
                raise KeyboardInterrupt
            yield TrialResult(t, *call_trial(fn, local_kwargs(t.kwargs)))

    def close(self) -> None:
        pass


def test_ctrl_c_keeps_finished_trials_and_resume_skips_them(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                            capsys: pytest.CaptureFixture[str]) -> None:
    corpus = tmp_path / "corpus.toml"
    corpus.write_text(CORPUS, encoding="utf-8")
    out = tmp_path / "bench.json"
    cmd = ["bench", "commands", "--corpus", str(corpus), "--json", str(out)]
    with monkeypatch.context() as m:
        m.setattr(bench_run, "make_executor", lambda args: _InterruptedAfter(1))
        assert main(cmd) == 130
    partial = json.loads(out.read_text())
    assert partial["complete"] is False and [r["trial"] for r in partial["trial_results"]] == ["scene:cup_table"]
    assert "1 of 2 trial(s) finished" in capsys.readouterr().err
    partial["trial_results"][0]["rows"][0]["got"] = "KEPT"  # a re-run would not say this
    out.write_text(json.dumps(partial))
    assert main(["bench", "commands", "--corpus", str(corpus), "--resume", str(out)]) == 0
    assert "1 finished trial(s) kept, 1 to run" in capsys.readouterr().err
    data = json.loads(out.read_text())
    assert data["complete"] is True and data["resumed"] == 1 and data["phrasings"] == 2
    assert [r["trial"] for r in data["trial_results"]] == ["scene:cup_table", "scene:drinks_table"]
    assert data["trial_results"][0]["rows"][0]["got"] == "KEPT" and data["trial_results"][1]["rows"][0]["ok"]


def test_resume_refuses_a_bench_of_other_settings(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    corpus = tmp_path / "corpus.toml"
    corpus.write_text(CORPUS, encoding="utf-8")
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"kind": "commands", "settings": {"corpus": "/elsewhere.toml", "kb": None, "rules": None},
                                   "trial_results": []}))
    assert main(["bench", "commands", "--corpus", str(corpus), "--resume", str(partial)]) == 2
    assert "ran with other settings (corpus='/elsewhere.toml'" in capsys.readouterr().err
    assert main(["bench", "faults", "--resume", str(partial)]) == 2
    assert "a bench of kind 'commands', not 'faults'" in capsys.readouterr().err


def test_ray_asked_for_but_not_installed_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(__import__("sys").modules, "ray", None)  # `import ray` fails as where it is not installed
    assert main(["bench", "commands", "--executor", "ray"]) == 2
    err = capsys.readouterr().err
    assert "--executor ray needs Ray" in err and "pip install 'social-tamp[ray]'" in err and "Traceback" not in err


@needs_ray
def test_an_unreachable_ray_address_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert main(["bench", "commands", "--executor", "ray", "--address", f"127.0.0.1:{port}"]) == 2
    err = capsys.readouterr().err
    assert f"--address 127.0.0.1:{port}: no Ray cluster can be reached there" in err and "Traceback" not in err


def test_shipped_files_arrive_whole_and_hidden_ones_stay(tmp_path: Path) -> None:
    from stamp.planner.app.bench_ray import pack, unpack

    kb = tmp_path / "kb"
    (kb / "scenes").mkdir(parents=True)
    (kb / "stamp.ttl").write_text("@prefix : <x#> .\n")
    (kb / "scenes" / "s.ttl").write_bytes(b"\x00scene")
    (kb / ".hidden").write_text("not sent")
    bundle = pack(str(kb))
    assert sorted(bundle.files) == ["scenes/s.ttl", "stamp.ttl"]
    where = Path(unpack(bundle, tmp_path / "worker"))
    assert where.name == "kb" and (where / "scenes" / "s.ttl").read_bytes() == b"\x00scene"
    assert unpack(bundle, tmp_path / "worker") == str(where)  # unpacked once, then found
    (kb / "stamp.ttl").write_text("@prefix : <y#> .\n")
    assert pack(str(kb)).digest != bundle.digest  # other content, another folder on the worker
    one = Path(unpack(pack(str(kb / "stamp.ttl")), tmp_path / "worker"))
    assert one.name == "stamp.ttl" and one.read_text() == "@prefix : <y#> .\n"
