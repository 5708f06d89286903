"""``tafsm simulate`` and ``tafsm smc``: outputs, verdicts and exit codes."""

from __future__ import annotations

import json

import pytest

from tafsm.cli import main

H = str(5184000 + 120 + 48 + 60)


def test_simulate_writes_trace_envelopes_figures_and_json(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    out = tmp_path / "run"
    rc = main(["simulate", "vtxo", "--horizon", H, "--backend", "python", "--seed", "2",
               "--out", str(out), "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert rc == 0 and doc["conforms"] and doc["complete"]
    lines = (out / "trace.jsonl").read_text().splitlines()
    assert json.loads(lines[-1]) == {**json.loads(lines[-1]), "kind": "end", "complete": True}
    assert json.loads((out / "envelopes.json").read_text())["ok"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["conformance"]["replay"]["ok"] and summary["seed"] == 2
    for f in ("timeline.png", "pointing.png", "torque.png", "energy.png"):
        assert (out / f).stat().st_size > 1000


def test_simulate_fault_recovery_and_envelope_violation_exit_codes(capsys) -> None:  # type: ignore[no-untyped-def]
    h = str(5184000 + 120 + 48 + 400)
    rc = main(["simulate", "vtxo", "--horizon", h, "--backend", "python", "--seed", "1",
               "--fault", "Science:1:120:60:0.002,0,0"])
    text = capsys.readouterr().out
    assert rc == 0 and "event accuracy_lost" in text and "Stabilization" in text
    rc = main(["simulate", "vtxo", "--horizon", h, "--backend", "python", "--seed", "1",
               "--fault", "Science:1:120:60:0.05,0,0"])
    text = capsys.readouterr().out
    assert rc == 1 and "FIRST VIOLATION" in text and "NOT conforming" in text


@pytest.mark.parametrize("argv, msg", [
    (["--fault", "Science:1:120"], "--fault takes"),
    (["--fault", "Science:x:1:1:0,0,0"], "VISIT is an integer"),
    (["--bindings", "/nonexistent.json"], "--bindings"),
    (["--param", "u2=abc"], "not an integer"),
    (["--horizon", "abc"], "--horizon"),
    (["--horizon", "-5"], "negative"),
    (["--record-dt", "0"], "--record-dt"),
])
def test_simulate_bad_input_is_exit_2(argv: list[str], msg: str, capsys) -> None:  # type: ignore[no-untyped-def]
    base = ["simulate", "vtxo", "--backend", "python"]
    rc = main(base + (argv if "--horizon" in argv else ["--horizon", "10", *argv]))
    assert rc == 2 and msg in capsys.readouterr().err


def test_simulate_undeclared_event_keeps_partial_trace_and_exits_2(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from plants.closedloop.bindings import VTXO_BINDINGS

    b = json.loads(json.dumps(VTXO_BINDINGS))
    b["events"][0]["event"] = "pointing_lost"
    bf = tmp_path / "b.json"
    bf.write_text(json.dumps(b))
    rc = main(["simulate", "vtxo", "--bindings", str(bf), "--backend", "python",
               "--out", str(tmp_path / "o"), "--no-figures"])
    captured = capsys.readouterr()
    assert rc == 2 and "pointing_lost" in captured.err
    last = json.loads((tmp_path / "o" / "trace.jsonl").read_text().splitlines()[-1])
    assert last["complete"] is False and last["failure"]["kind"] == "undeclared-event"
    bf.write_text("{\n  \"phases\": [}")
    rc = main(["simulate", "vtxo", "--bindings", str(bf)])
    assert rc == 2 and f"{bf}:2:" in capsys.readouterr().err


def test_smc_estimate_sprt_and_bad_queries(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    q = f"Pr[<= {H}]([] (Mission.Science imply pointing_deg <= 0.18))"
    ev = tmp_path / "smc.json"
    rc = main(["smc", "vtxo", "--query", q, "--runs", "4", "--executor", "serial",
               "--backend", "python", "--no-progress", "--out", str(ev)])
    text = capsys.readouterr().out
    assert rc == 0 and "Clopper-Pearson" in text and "runs 4" in text
    doc = json.loads(ev.read_text())
    assert len(doc["runs_detail"]) == 4 and all("seed" in r for r in doc["runs_detail"])
    # a campaign's run replays from its seed with the simulate command
    r1 = doc["runs_detail"][1]
    rc = main(["simulate", "vtxo", "--seed", str(r1["seed"]), "--horizon", H, "--backend",
               "python", "--json"])
    again = json.loads(capsys.readouterr().out)
    assert rc == 0 and again["seed"] == r1["seed"] and again["complete"] == r1["complete"]
    assert (again["max_science_pointing_deg"] <= 0.18) == r1["satisfied"]
    rc = main(["smc", "vtxo", "--query", "Pr[<= 5184001](<> Mission.NextObject)", "--sprt",
               "0.9", "--delta", "0.05", "--executor", "serial", "--backend", "python",
               "--no-progress", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["sprt"]["decision"] == "accept"
    rc = main(["smc", "vtxo", "--query", "Pr[<= 5184001](<> Mission.NextObject)", "--sprt",
               "0.99", "--delta", "0.005", "--executor", "serial", "--backend", "python",
               "--no-progress", "--max-runs", "3"])
    assert rc == 1 and "undecided" in capsys.readouterr().out
    rc = main(["smc", "vtxo", "--query", "Pr[<= 10](<> Mission.Nowhere)", "--runs", "2"])
    assert rc == 2 and "Nowhere" in capsys.readouterr().err
    rc = main(["smc", "vtxo", "--query", "Pr[<= 10](<> true)"])
    assert rc == 2 and "--runs" in capsys.readouterr().err
