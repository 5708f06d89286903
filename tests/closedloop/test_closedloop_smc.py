"""SMC of the closed loop: queries, Clopper–Pearson, SPRT, campaigns (pool, Dask, resume)."""

from __future__ import annotations

import json
import math

import pytest
from scipy.stats import binom

from plants.closedloop.campaign import CampaignSpec, load_results, run_campaign, smc_campaign
from plants.closedloop.errors import CampaignError, QueryError
from plants.closedloop.query import evaluate, parse_query
from plants.closedloop.runner import simulate
from plants.closedloop.scenario import Fault, ScenarioConfig
from plants.closedloop.smc import SPRT, clopper_pearson
from tafsm.missions import get_model

NET = get_model("vtxo")
T1 = 5184000 + 120 + 48 + 720  # end of the first science target
CALM = ScenarioConfig(bias_max=1e-4)


@pytest.mark.parametrize("text, msg", [
    ("Pr[<= 10](<> Mission.Nowhere)", "no location 'Nowhere'"),
    ("Pr[<= 10](<> Rover.Science)", "no process 'Rover'"),
    ("Pr[<= 10](<> boom >= 1)", "neither a signal"),
    ("Pr[<= 10](<> Mission.obj >= 1.5)", "non-integer"),
    ("Pr[<= 10](<> pointing_deg > 0.1", "expected '\\)'"),
    ("Pr[<= 10](pointing_deg > 0.1)", "expected '<>' or '\\[\\]'"),
    ("P[<= 10](<> true)", "starts with 'Pr"),
    ("Pr[<= 10](<> pointing_deg > 0.1) extra", "unexpected 'extra'"),
    ("Pr[<= 10](<> pointing_deg $ 1)", "unexpected character '\\$'"),
])
def test_query_errors_name_the_problem(text: str, msg: str) -> None:
    with pytest.raises(QueryError, match=msg):
        parse_query(text, NET)


def test_query_evaluation_on_a_recovery_run() -> None:
    run = simulate(NET, seed=1, horizon=T1 + 400, backend="python", config=CALM,
                   faults=[Fault("Science", 1, 120.0, 60.0, (2e-3, 0.0, 0.0))])
    ev = lambda q: evaluate(parse_query(q, NET), run)
    assert ev(f"Pr[<= {T1 + 400}](<> Mission.Stabilization)")
    assert ev(f"Pr[<= {T1 + 400}](<> Mission.obj == 2 && accuracy_lost >= 1)")
    assert not ev(f"Pr[<= {T1 + 400}]([] (Mission.Science imply pointing_deg <= 0.18))")
    # before the fault the property held
    assert ev("Pr[<= 5184250]([] (Mission.Science imply pointing_deg <= 0.18))")
    assert not ev("Pr[<= 5184000](<> Mission.NextObject && pointing_deg > 1)")
    assert ev("Pr[<= 5184001](<> Mission.NextObject && pointing_deg > 1)")
    assert ev(f"Pr[<= {T1 + 400}](<> energy_J > 0.01)")


def test_clopper_pearson_matches_its_definition() -> None:
    for k, n in [(0, 10), (3, 10), (10, 10), (57, 200)]:
        lo, hi = clopper_pearson(k, n, 0.05)
        # the interval's ends are where the binomial tails are exactly alpha/2
        if k > 0:
            assert binom.sf(k - 1, n, lo) == pytest.approx(0.025, rel=1e-6)
        else:
            assert lo == 0.0
        if k < n:
            assert binom.cdf(k, n, hi) == pytest.approx(0.025, rel=1e-6)
        else:
            assert hi == 1.0
    assert clopper_pearson(0, 100)[1] == pytest.approx(1 - 0.025 ** (1 / 100))
    with pytest.raises(ValueError):
        clopper_pearson(5, 4)


def test_sprt_decides_both_ways_with_walds_thresholds() -> None:
    acc = SPRT(0.9, 0.05)
    n = 0
    while not acc.add(True):
        n += 1
    a = math.log(0.05 / 0.95) / math.log(0.85 / 0.95)
    assert acc.decision == "accept" and acc.n == math.ceil(a)
    rej = SPRT(0.9, 0.05)
    while not rej.add(False):
        pass
    b = math.log(0.95 / 0.05) / math.log(0.15 / 0.05)
    assert rej.decision == "reject" and rej.n == math.ceil(b)
    with pytest.raises(QueryError, match="inside"):
        SPRT(0.99, 0.05)


T_S = 5184000 + 120 + 48 + 150  # 150 s into the first science target
SPEC = CampaignSpec(query=f"Pr[<= {T_S}]([] (Mission.Science imply pointing_deg <= 0.18))",
                    config={"fault_prob": 0.5, "fault_offset_s": [20.0, 100.0]},
                    backend="python", seed=11)


def test_campaign_results_do_not_depend_on_the_backend_or_worker_count() -> None:
    serial = run_campaign(SPEC, 6, executor="serial", progress=False)
    pool = run_campaign(SPEC, 6, executor="process", workers=2, chunk=1, progress=False)
    assert json.dumps(serial, sort_keys=True) == json.dumps(pool, sort_keys=True)
    assert [r["index"] for r in serial] == list(range(6))
    assert len({r["seed"] for r in serial}) == 6
    # faults were sampled and some runs lost accuracy; every run conforms to the model
    assert any(r["faults"] for r in serial) and all(r["replay_ok"] for r in serial)


def test_campaign_resumes_without_recomputing(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "runs.jsonl"
    first = run_campaign(SPEC, 3, executor="serial", results_path=str(path), progress=False)
    lines = path.read_text().splitlines()
    assert len(lines) == 4 and json.loads(lines[0])["kind"] == "campaign"
    path.write_text("\n".join(lines[:3]) + "\n" + lines[3][:20])  # torn last line
    assert sorted(load_results(str(path), SPEC)) == [0, 1]
    import plants.closedloop.campaign as cm

    calls: list[list[int]] = []
    real = cm.run_chunk

    def spy(sj, idx):  # type: ignore[no-untyped-def]
        calls.append(list(idx))
        return real(sj, idx)

    monkeypatch.setattr(cm, "run_chunk", spy)
    again = run_campaign(SPEC, 4, executor="serial", results_path=str(path), progress=False)
    assert sorted(i for c in calls for i in c) == [2, 3]
    assert again[:3] == first
    other = CampaignSpec(query=SPEC.query, seed=12, backend="python")
    with pytest.raises(CampaignError, match="another campaign"):
        run_campaign(other, 2, executor="serial", results_path=str(path), progress=False)


def test_smc_estimate_and_sprt_documents_record_seeds() -> None:
    doc = smc_campaign(SPEC, runs=6, executor="serial", progress=False)
    assert doc["runs"] == 6 and 0 <= doc["estimate"] <= 1
    lo, hi = doc["interval"]
    assert lo <= doc["estimate"] <= hi
    assert [r["index"] for r in doc["runs_detail"]] == list(range(6))
    # any run replays exactly from its recorded seed
    r3 = doc["runs_detail"][3]
    run = simulate(NET, seed=r3["seed"], horizon=T_S, backend="python", record_dt=10.0,
                   config=ScenarioConfig(fault_prob=0.5, fault_offset_s=(20.0, 100.0)))
    assert evaluate(parse_query(SPEC.query, NET), run) == r3["satisfied"]
    spec = CampaignSpec(query=f"Pr[<= {5184000 + 1}](<> Mission.NextObject)",
                        backend="python")
    t = smc_campaign(spec, sprt=0.9, delta=0.05, executor="serial", progress=False)
    assert t["sprt"]["decision"] == "accept" and t["runs"] == t["sprt"]["runs"] == 27


def test_dask_local_cluster_gives_the_same_results() -> None:
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dask_res = run_campaign(SPEC, 4, client=client, chunk=1, progress=False)
    serial = run_campaign(SPEC, 4, executor="serial", progress=False)
    assert json.dumps(dask_res, sort_keys=True) == json.dumps(serial, sort_keys=True)


def test_box_query_with_a_signal_holds_when_every_sample_is_inside() -> None:
    """Regression: the run's final state (no plant signal) must not falsify ``[] ψ``."""
    run = simulate(NET, seed=1, horizon=T1 + 400, backend="python", config=CALM,
                   faults=[Fault("Science", 1, 120.0, 60.0, (2e-3, 0.0, 0.0))])
    assert evaluate(parse_query(f"Pr[<= {T1 + 400}]([] (Mission.Science imply "
                                "pointing_deg <= 1.0))", NET), run)
    assert not evaluate(parse_query(f"Pr[<= {T1 + 400}]([] (Mission.Science imply "
                                    "pointing_deg <= 0.3))", NET), run)
