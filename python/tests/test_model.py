"""Model: names, parameters, subject, sweeps (bit for bit against `inspect --csv`), dynamics,
errors with positions, pickling."""

import csv
import io
import pickle
import shutil

import numpy as np
import pytest

import musclesim
from conftest import MUSCLES, PROTOCOLS, URDF, cli


def test_names_subject_and_parameters(old_female):
    m = old_female
    assert m.coordinates == ["knee_r", "ankle_r"]
    assert m.muscles == ["dorsiflexors", "soleus", "gastrocnemius", "other_plantarflexors"]
    assert m.subject["age"] == "old" and m.subject["sex"] == "female"
    assert m.subject["height"] == 1.62
    young = musclesim.load(URDF, MUSCLES, age="young", sex="female")
    p_old, p_young = m.parameters("soleus"), young.parameters("soleus")
    # Table 1: Vmax 10 -> 8 L0/s, tau_deact 50 -> 60 ms, F0 30 % lower when old.
    assert (p_young["vmax"], p_old["vmax"]) == (10.0, 8.0)
    assert (p_young["tau_deact"], p_old["tau_deact"]) == (0.05, 0.06)
    assert p_old["f0"] == pytest.approx(0.7 * p_young["f0"], rel=1e-12)
    assert set(p_old) >= {"f0", "l0", "tendon_slack", "pennation", "k_toe"}


def test_overrides_before_and_after_the_subject_rules():
    after = musclesim.load(URDF, MUSCLES, age="old", sex="female", overrides_after={"tau_deact": 0.05})
    assert {after.parameters(n)["tau_deact"] for n in after.muscles} == {0.05}
    before = musclesim.load(URDF, MUSCLES, overrides={"soleus.f0": 3000})
    assert before.parameters("soleus")["f0"] == 3000.0
    with pytest.raises(musclesim.ModelError) as e:
        musclesim.load(URDF, MUSCLES, overrides={"solues.f0": 3000})
    assert e.value.diagnostics[0].severity == "error"


def test_unknown_names_say_what_exists(old_female):
    with pytest.raises(ValueError, match="soleus"):
        old_female.parameters("solues")
    with pytest.raises(ValueError, match="ankle_r"):
        old_female.lengths_and_moment_arms("ankle", [0.0])


def test_sweep_of_100_angles_equals_inspect_csv_to_the_last_bit(tmp_path, old_female):
    out = tmp_path / "sweep.csv"
    cli("inspect", URDF, MUSCLES, "--age", "old", "--sex", "female", "--joint", "ankle_r",
        "--from-deg", "-30", "--to-deg", "19.5", "--step-deg", "0.5", "--csv", out)
    rows = list(csv.DictReader(line for line in io.StringIO(out.read_text()) if not line.startswith("#")))
    degs = sorted({float(r["angle_deg"]) for r in rows})
    assert len(degs) == 100
    lengths, arms = old_female.lengths_and_moment_arms("ankle_r", np.radians(degs))
    assert lengths.shape == arms.shape == (4, 100)
    for r in rows:
        i, m = degs.index(float(r["angle_deg"])), old_female.muscles.index(r["muscle"])
        assert lengths[m, i] == float(r["mt_length_m"])
        assert arms[m, i] == float(r["moment_arm_m"])


def test_posture_by_name_or_array(old_female):
    a = old_female.lengths_and_moment_arms("ankle_r", [0.1, 0.2], posture={"knee_r": -0.5})
    b = old_female.lengths_and_moment_arms("ankle_r", [0.1, 0.2], posture=np.array([-0.5, 0.0]))
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    # The knee posture moves the muscles that cross the knee, and only those.
    c = old_female.lengths_and_moment_arms("ankle_r", [0.1, 0.2])
    knee = old_female.lengths_and_moment_arms("knee_r", [0.0])[1][:, 0] != 0
    # (Only to round-off for the others: their points are placed in the world frame.)
    moved = np.array([not np.allclose(x, y, rtol=1e-12, atol=0) for x, y in zip(a[0], c[0])])
    assert knee.any() and not knee.all() and np.array_equal(moved, knee)
    with pytest.raises(ValueError, match="2 coordinates"):
        old_female.lengths_and_moment_arms("ankle_r", [0.1], posture=[0.0])
    with pytest.raises(ValueError, match="finite"):
        old_female.lengths_and_moment_arms("ankle_r", [np.nan])


def test_dynamics_forward_and_inverse_agree(old_female):
    q, v = np.array([-0.3, 0.1]), {"knee_r": 0.5, "ankle_r": -1.0}
    fwd = old_female.dynamics(q, v, tau=[1.0, -2.0])
    M, h = fwd["mass_matrix"], fwd["bias_forces"]
    assert M.shape == (2, 2) and np.array_equal(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
    assert np.allclose(M @ fwd["accelerations"] + h, [1.0, -2.0], rtol=0, atol=1e-9)
    inv = old_female.dynamics(q, v, a=fwd["accelerations"])
    assert np.allclose(inv["tau"], [1.0, -2.0], rtol=0, atol=1e-9)
    with pytest.raises(ValueError, match="not both"):
        old_female.dynamics(q, v, a=[0, 0], tau=[0, 0])


def test_load_errors_carry_their_positions(tmp_path):
    text = MUSCLES.read_text().replace('<muscle name="soleus"', '<muscle nmae="x" name="soleus"', 1)
    bad = tmp_path / "muscles.xml"
    bad.write_text(text)
    shutil.copy(URDF, tmp_path / "ankle.urdf")
    line = next(i for i, l in enumerate(text.splitlines(), 1) if 'nmae="x"' in l)
    with pytest.raises(musclesim.ModelError) as e:
        musclesim.load(tmp_path / "ankle.urdf", bad)
    d = e.value.diagnostics
    assert d[0].code == "unknown-attribute" and d[0].line == line and d[0].severity == "error"
    assert d[0].file == str(bad) and d[0].column == text.splitlines()[line - 1].index("nmae") + 1
    assert "`name`" in (d[0].expected or "")
    assert str(d[0]).startswith(f"{bad}:{line}:{d[0].column}:")


def test_validate_lists_what_validate_json_prints(tmp_path):
    text = MUSCLES.read_text().replace('<muscle name="soleus"', '<muscle nmae="x" name="soleus"', 1)
    (tmp_path / "muscles.xml").write_text(text)
    shutil.copy(URDF, tmp_path / "ankle.urdf")
    ours = musclesim.validate(tmp_path / "ankle.urdf", tmp_path / "muscles.xml")
    r = __import__("subprocess").run(
        [str(__import__("conftest").binary()), "validate", "--json", tmp_path / "ankle.urdf", tmp_path / "muscles.xml"],
        capture_output=True, text=True)
    theirs = __import__("json").loads(r.stdout)["diagnostics"]
    assert [(d.code, d.line, d.column, d.message) for d in ours] == [
        (t["code"], t["span"]["line"], t["span"]["column"], t["message"]) for t in theirs]
    assert musclesim.validate(URDF, MUSCLES, PROTOCOLS) == [] or all(
        d.severity == "warning" for d in musclesim.validate(URDF, MUSCLES, PROTOCOLS))


def test_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        musclesim.load(tmp_path / "none.urdf", MUSCLES)


def test_pickle_round_trip_needs_no_files(tmp_path):
    for f in (URDF, MUSCLES):
        shutil.copy(f, tmp_path / f.name)
    m = musclesim.load(tmp_path / "ankle.urdf", tmp_path / "muscles.xml", age="old", sex="male",
                       height=1.8, overrides_after={"tau_deact": 0.05})
    blob = pickle.dumps(m)
    for f in tmp_path.iterdir():
        f.unlink()
    back = pickle.loads(blob)
    assert back.muscles == m.muscles and back.subject == m.subject
    assert all(back.parameters(n) == m.parameters(n) for n in m.muscles)
    angles = np.linspace(-0.5, 0.4, 7)
    assert np.array_equal(back.lengths_and_moment_arms("ankle_r", angles)[1],
                          m.lengths_and_moment_arms("ankle_r", angles)[1])
