"""Model.simulate: against `musclesim simulate` bit for bit, excitation forms, callables that
fail, threads, outputs."""

import concurrent.futures
import csv
import io
import math

import numpy as np
import pytest

import musclesim
from conftest import MUSCLES, URDF, cli

LOCK = {"knee_r": math.radians(-20), "ankle_r": math.radians(5)}


def rows_of(path):
    text = "".join(l for l in io.StringIO(path.read_text()) if not l.startswith("#"))
    return list(csv.reader(io.StringIO(text)))


def test_simulate_equals_the_cli_bit_for_bit(tmp_path, old_female):
    out = tmp_path / "cli.csv"
    cli("simulate", URDF, MUSCLES, "--age", "old", "--sex", "female", "--t-end", "0.3",
        "--lock", f"knee_r={LOCK['knee_r']!r}", "--lock", f"ankle_r={LOCK['ankle_r']!r}",
        "--excitation", "soleus=1", "--excitation", "dorsiflexors=0.25", "--out", out)
    r = old_female.simulate(0.3, lock=LOCK, excitation={"soleus": 1.0, "dorsiflexors": 0.25})
    head, *rows = rows_of(out)
    assert r.columns == head and len(r) == len(rows) == 301
    for j, name in enumerate(head):
        assert np.array_equal(r[name], [float(x[j]) for x in rows]), name


def test_excitation_forms_agree(old_female):
    const = old_female.simulate(0.2, lock=LOCK, excitation={"soleus": 0.5})
    call = old_female.simulate(0.2, lock=LOCK, excitation={"soleus": lambda t: 0.5})
    table = old_female.simulate(0.2, lock=LOCK, excitation={"soleus": (np.array([0.0, 1.0]), np.array([0.5, 0.5]))})
    for r in (call, table):
        assert np.array_equal(r["soleus.tendon_force"], const["soleus.tendon_force"])
    assert const["soleus.tendon_force"][-1] > 10 * const["soleus.tendon_force"][0]
    every = old_female.simulate(0.05, lock=LOCK, excitation=1.0)
    assert all(every[f"{m}.excitation"][-1] == 1.0 for m in old_female.muscles)


def test_a_callable_that_raises_names_the_muscle_and_time(old_female):
    def u(t):
        if t > 0.1:
            raise ZeroDivisionError("boom")
        return 0.2

    with pytest.raises(musclesim.SimulationError, match=r"`gastrocnemius` raised at t = 0\.1") as e:
        old_female.simulate(0.3, lock=LOCK, excitation={"gastrocnemius": u})
    assert isinstance(e.value.__cause__, ZeroDivisionError)


def test_a_callable_that_returns_nan_names_the_muscle_and_time(old_female):
    with pytest.raises(musclesim.SimulationError, match=r"`soleus` at t = 0\.05\d* s is NaN"):
        old_female.simulate(0.3, lock=LOCK, excitation={"soleus": lambda t: float("nan") if t > 0.05 else 0.1})


def test_bad_arguments_are_refused(old_female):
    with pytest.raises(TypeError, match="rtoll"):
        old_female.simulate(0.1, rtoll=1e-6)
    with pytest.raises(ValueError, match="outside"):
        old_female.simulate(0.1, excitation={"soleus": 1.5})
    with pytest.raises(ValueError, match="no muscle `solues`"):
        old_female.simulate(0.1, excitation={"solues": 1.0})
    with pytest.raises(ValueError, match="increase"):
        old_female.simulate(0.1, excitation={"soleus": ([0.0, 0.0], [0.1, 0.2])})
    with pytest.raises(ValueError, match="t_end"):
        old_female.simulate(-1.0)
    # The CLI's limit on excitation tables (limits::MAX_EXCITATION_SAMPLES), before any work.
    n = 1_000_001
    with pytest.raises(ValueError, match="more than the limit of 1000000"):
        old_female.simulate(0.1, excitation={"soleus": (np.arange(n) * 1e-6, np.zeros(n))})
    with pytest.raises(ValueError, match="output rows"):
        old_female.simulate(10.0, output_interval=1e-6)


def test_free_ankle_falls_under_gravity_from_q0(old_female):
    r = old_female.simulate(0.2, lock={"knee_r": 0.0}, q0={"ankle_r": 0.2}, output_interval=0.01)
    assert r["ankle_r"][0] == 0.2 and r["ankle_r"][-1] != 0.2
    assert len(r) == 21


def test_two_threads_at_once_give_the_results_of_one(old_female):
    def one(u):
        return old_female.simulate(0.5, lock=LOCK, excitation={"soleus": u, "dorsiflexors": lambda t: 0.1})

    serial = [one(u)["soleus.tendon_force"] for u in (0.3, 0.9)]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        parallel = [r["soleus.tendon_force"] for r in pool.map(one, (0.3, 0.9))]
    assert all(np.array_equal(a, b) for a, b in zip(serial, parallel))
    assert not np.array_equal(serial[0], serial[1])


def test_outputs_to_pandas_and_sto(tmp_path, old_female):
    r = old_female.simulate(0.1, lock=LOCK, excitation={"soleus": 1.0})
    df = r.to_pandas()
    assert df.index.name == "time" and list(df.columns) == r.columns[1:]
    assert np.array_equal(df["soleus.activation"].to_numpy(), r["soleus.activation"])
    r.to_sto(tmp_path / "run.sto")
    text = (tmp_path / "run.sto").read_text()
    assert "endheader" in text and f"nRows={len(r)}" in text
    assert r.stats["accepted_steps"] > 0 and "soleus.activation" in r
    with pytest.raises(KeyError):
        r["nothing"]
