"""The results store: keys, the round trip of a result, and runs that a re-run skips."""

import json

import numpy as np
import pytest

from hexocp.sim import closed_loop
from hexocp.sim.backends import LocalBackend
from hexocp.sim.closed_loop import RunResult, RunSpec, run_many
from hexocp.sim.store import ResultStore, provenance, run_key, spec_dict, spec_from_dict

ORIGIN = {
    "hexocp_version": "test",
    "sources_sha256": "s",
    "libraries": {"mujoco": "1"},
    "git_commit": "abc",
    "git_diff_sha256": None,
    "urdf_sha256": "u",
}


def fake_result(spec, value=0.25):
    metrics = {
        "pitch.max_abs_te_deg": value,
        "pitch.std_deg": 0.1,
        "roll.max_abs_te_deg": 0.3,
        "roll.std_deg": 0.05,
        "fell": False,
        "joint_limit_violations": 0,
        "controller_status_counts": {"64": 12},
        "real_time_factor": 7.5,
    }
    traces = {"time": np.linspace(0, 1, 11), "pitch": np.arange(11.0), "dt": 0.001,
              "footprints": {"x": np.array([0.5, 1.5]), "foot": np.array([1, 4])}}  # fmt: skip
    return RunResult(spec, metrics, "c", traces)


def test_specs_round_trip_through_json():
    spec = RunSpec("WV", "soft", duration=5.0, seed=3, tau_dir_deg=(0.0, 2.0, 0.0), gains=(("T_r", 0.9),))
    assert spec_from_dict(json.loads(json.dumps(spec_dict(spec)))) == spec


def test_the_key_follows_the_spec_and_the_code():
    a, b = RunSpec("WT", seed=1), RunSpec("WT", seed=2)
    assert run_key(a, ORIGIN) == run_key(RunSpec("WT", seed=1), ORIGIN)
    assert run_key(a, ORIGIN) != run_key(b, ORIGIN)
    assert run_key(a, ORIGIN) != run_key(a, {**ORIGIN, "sources_sha256": "t"})
    assert run_key(a, ORIGIN) != run_key(a, {**ORIGIN, "libraries": {"mujoco": "2"}})
    # the commit alone keys nothing: a commit of docs or tests leaves the sources as they were
    assert run_key(a, ORIGIN) == run_key(a, {**ORIGIN, "git_commit": "def", "git_diff_sha256": "x"})
    assert run_key(a, ORIGIN) != run_key(RunSpec("WT", seed=1, gains=(("T_r", 0.9),)), ORIGIN)


def test_provenance_names_the_code_and_the_robot(robot):
    p = provenance()
    assert p["urdf_sha256"] == robot.urdf_sha256
    assert p["hexocp_version"]
    assert p["git_commit"] is None or len(p["git_commit"]) == 40
    assert len(p["sources_sha256"]) == 64 and p["libraries"]["mujoco"]


def test_save_and_load(tmp_path):
    store = ResultStore(tmp_path, ORIGIN)
    spec = RunSpec("WO", seed=4)
    assert not store.has(spec)
    store.save(fake_result(spec), "WO row")
    assert store.has(spec) and store.has(spec, record=True)
    back = store.load(spec)
    assert back.spec == spec and back.metrics == fake_result(spec).metrics and back.implementation == "c"
    np.testing.assert_array_equal(back.traces["pitch"], np.arange(11.0))
    np.testing.assert_array_equal(back.traces["footprints"]["foot"], [1, 4])  # a table of columns, no pickle
    assert back.traces["dt"] == 0.001
    table = store.write_table().read_text().splitlines()
    assert table[0].startswith("key,label,implementation,scheme,") and "WO row" in table[1]
    meta = json.loads(store.write_metadata(experiment="x", seeds=[4]).read_text())
    assert meta["git_commit"] == "abc" and meta["seeds"] == [4] and "created" in meta


def test_a_save_killed_while_it_writes_the_traces_stores_nothing(tmp_path, monkeypatch):
    """The JSON is the last write: a process killed while it compresses the traces leaves no run
    that the store counts, so a re-run makes it whole (a kill in the cluster test found this)."""
    store = ResultStore(tmp_path, ORIGIN)
    spec = RunSpec("WO", seed=5)

    def killed(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savez_compressed", killed)
    with pytest.raises(KeyboardInterrupt):
        store.save(fake_result(spec))
    assert not store.has(spec) and not store.has(spec, record=True)
    assert list(store.runs_dir.glob("*.json")) == []
    monkeypatch.undo()
    store.save(fake_result(spec))
    assert store.has(spec, record=True)


def test_run_many_skips_stored_runs(tmp_path, monkeypatch):
    calls = []

    def fake_run(spec, robot=None, record=False, video=None, recording=None):
        calls.append(spec.seed)
        return fake_result(spec, value=float(spec.seed))

    monkeypatch.setattr(closed_loop, "run", fake_run)
    store = ResultStore(tmp_path, ORIGIN)
    specs = [RunSpec("WO", seed=s, duration=3.0) for s in (0, 1)]
    first = run_many(specs, record=True, progress=False, backend=LocalBackend(1), store=store)
    assert calls == [0, 1]
    specs.append(RunSpec("WO", seed=2, duration=3.0))
    again = run_many(specs, record=True, progress=False, backend=LocalBackend(1), store=store)
    assert calls == [0, 1, 2]  # only the new run ran
    assert [r.metrics["pitch.max_abs_te_deg"] for r in again] == [0.0, 1.0, 2.0]
    assert again[0].metrics == first[0].metrics
    assert len((tmp_path / "runs.csv").read_text().splitlines()) == 4


def test_a_missing_run_is_a_clear_error(tmp_path):
    from hexocp.exceptions import InvalidInputError

    with pytest.raises(InvalidInputError, match="no readable stored run"):
        ResultStore(tmp_path, ORIGIN).load(RunSpec("WO"))


PROBE = """
import json, sys
from hexocp.sim.closed_loop import RunSpec
from hexocp.sim.store import ResultStore
store = ResultStore(sys.argv[1])
spec = RunSpec("WO", seed=7, duration=3.0)
if sys.argv[2] == "save":
    from hexocp.sim.closed_loop import RunResult
    store.save(RunResult(spec, {"pitch.max_abs_te_deg": 0.5}, "c"))
print(json.dumps({"has": store.has(spec), "sources": store.origin["sources_sha256"], "key": store.key(spec)}))
"""


def test_a_docs_or_tests_commit_runs_nothing_again_and_a_code_commit_does(tmp_path):
    """In a copy of this checkout's files, as a git repository: a run stored before a commit of
    docs/, tests/ and the command line is found after it; after a commit to the controller it is not."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    clone = tmp_path / "clone"
    listed = subprocess.run(["git", "-C", str(root), "ls-files", "--cached", "--others", "--exclude-standard"],
                            check=True, text=True, capture_output=True).stdout.split()  # fmt: skip
    for name in listed:
        if (root / name).is_file():
            (clone / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(root / name, clone / name)
    git = ["git", "-C", str(clone), "-c", "user.email=t@example.org", "-c", "user.name=t"]
    subprocess.run([*git, "init", "-q"], check=True)
    subprocess.run([*git, "add", "-A"], check=True)
    subprocess.run([*git, "commit", "-qm", "the checkout"], check=True)
    store = tmp_path / "store"

    def probe(mode="look"):
        out = subprocess.run([sys.executable, "-c", PROBE, str(store), mode], cwd=clone, check=True, text=True,
                             capture_output=True, env={"PYTHONPATH": str(clone), "PATH": "/usr/bin:/bin"})  # fmt: skip
        return json.loads(out.stdout)

    def commit(path, text):
        target = clone / path
        target.write_text(target.read_text() + text)
        subprocess.run([*git, "commit", "-qam", f"edit {path}"], check=True)

    before = probe("save")
    commit("docs/results.md", "\nA docs-only change.\n")
    commit("tests/sim/test_store.py", "\n# a tests-only change\n")
    commit("hexocp/cli/info.py", "\n# the command line is not read by a run\n")
    after = probe()
    assert after == {**before, "has": True}
    commit("hexocp/control/controller.py", "\n# a change to the controller\n")
    changed = probe()
    assert changed["sources"] != before["sources"] and changed["key"] != before["key"] and not changed["has"]


def test_runs_import_none_of_the_modules_left_out_of_the_key():
    """Runs of a C tick and a CasADi tick, a base scheme and a force scheme, with traces, in a fresh
    interpreter: none of the modules that the key leaves out is imported."""
    import subprocess
    import sys

    from hexocp.sim.provenance import _NOT_READ_BY_A_RUN

    code = (
        "import sys\n"
        "from hexocp.sim.closed_loop import RunSpec, run\n"
        "for scheme in ('WO', 'WF'):\n"
        "    for impl in ('c', 'casadi'):\n"
        "        run(RunSpec(scheme, 'soft', 'table2', 2.1, seed=1, implementation=impl), record=True)\n"
        "print(' '.join(m for m in sys.modules if m.startswith('hexocp')))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    left_out = {"hexocp." + p.removesuffix(".py").replace("/", ".") for p in _NOT_READ_BY_A_RUN}
    imported = [m for m in out if any(m == x or m.startswith(x + ".") for x in left_out)]
    assert "hexocp.sim.closed_loop" in out and not imported, imported


def test_writers_of_one_folder_at_once_do_not_break_each_other(tmp_path):
    """Two ``hexocp compare`` on one results folder rewrite its runs.csv and metadata.json at the
    same time; each write goes through a temporary file of its own, so none fails on a name that
    the other renamed, and the files left are whole."""
    import threading

    store = ResultStore(tmp_path, ORIGIN)
    for s in range(3):
        store.save(fake_result(RunSpec("WO", seed=s, duration=3.0)))
    errors = []

    def writer():
        try:
            for _ in range(40):
                store.write_table()
                store.write_metadata(rows=3)
        except Exception as exc:  # noqa: BLE001 - any failure of a writer fails the test below
            errors.append(exc)

    threads = [threading.Thread(target=writer) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
    assert len((tmp_path / "runs.csv").read_text().splitlines()) == 4  # header and 3 runs
    assert json.loads((tmp_path / "metadata.json").read_text())["rows"] == 3
    assert list(tmp_path.rglob("*.tmp")) == []
