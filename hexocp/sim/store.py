"""A folder of simulation results that a re-run extends instead of repeating.

Layout of a store ``DIR``:

* ``runs.csv``: one row per run, its specification and its scalar metrics (the paper's four
  figures, falls, joint-limit counts, controller error ticks, real-time factor, ...);
* ``runs/<key>.json``: the whole :class:`~hexocp.sim.closed_loop.RunResult` (nested metrics
  included) and ``runs/<key>.npz`` its traces, when it was recorded;
* ``metadata.json``: the provenance of the code that made the runs: the hexocp version, the hash
  of the sources that determine a run, the git commit (and whether the checkout had uncommitted
  changes), the SHA-256 of the URDF, plus what the caller adds (experiment, seeds, gains, backend).

The key of a run is the SHA-256 of what determines it: its :class:`RunSpec`, the hash of the
sources that a run reads (:func:`sources_sha256`) and the versions of the libraries that compute
it (:data:`KEY_LIBRARIES`). Not the git commit: a commit that changes only the docs, the tests,
the command line or the tuning, none of which a run reads, makes nothing again; one that changes
the controller, the simulation, the generated C or the robot makes every run again.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import os
import secrets
import subprocess
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ..exceptions import InvalidInputError
from .closed_loop import RunResult, RunSpec
from .provenance import KEY_LIBRARIES, library_versions, source_files, sources_sha256

#: Scalar metrics written to ``runs.csv`` (in this order, then any other scalar metric).
CSV_METRICS = (
    "pitch.max_abs_te_deg",
    "pitch.std_deg",
    "roll.max_abs_te_deg",
    "roll.std_deg",
    "fell",
    "joint_limit_violations",
    "target_limit_violations",
    "controller_error_ticks",
    "min_joint_margin",
    "final_pitch_deg",
    "real_time_factor",
    "wall_time_s",
)


def provenance() -> dict:
    """What identifies the code and the robot that make a run (JSON-ready).

    ``sources_sha256`` and ``libraries`` key the runs (:func:`run_key`); the rest is recorded in
    ``metadata.json``. ``git_commit`` is ``None`` outside a git checkout; ``git_diff_sha256`` is the
    hash of the uncommitted changes of the tracked files (``None`` when there are none).
    """
    from .._version import __version__
    from ..model.robot import load_robot

    root = Path(__file__).resolve().parents[2]
    commit = diff = None
    try:
        commit = _git(root, "rev-parse", "HEAD").strip() or None
        changes = _git(root, "diff", "HEAD", "--", ".")
        diff = hashlib.sha256(changes.encode()).hexdigest() if changes else None
    except (OSError, subprocess.CalledProcessError):
        pass
    return {
        "hexocp_version": __version__,
        "sources_sha256": sources_sha256(),
        "libraries": library_versions(),
        "git_commit": commit,
        "git_diff_sha256": diff,
        "urdf_sha256": load_robot().urdf_sha256,
    }


def _git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, check=True).stdout


def spec_dict(spec: RunSpec) -> dict:
    """The fields of a :class:`RunSpec` as JSON values (tuples as lists)."""
    return json.loads(json.dumps(dataclasses.asdict(spec)))


def spec_from_dict(values: dict) -> RunSpec:
    """The inverse of :func:`spec_dict`."""
    fields = {f.name: f for f in dataclasses.fields(RunSpec)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise InvalidInputError(f"stored run has fields {unknown} that RunSpec does not have")
    out = {}
    for name, v in values.items():
        out[name] = _tuples(v) if isinstance(v, list) else v
    return RunSpec(**out)


def _tuples(v):
    return tuple(_tuples(x) if isinstance(x, list) else x for x in v)


#: The fields of a provenance that key a run.
KEY_FIELDS = ("sources_sha256", "libraries")


def run_key(spec: RunSpec, origin: dict) -> str:
    """SHA-256 (hex, 20 characters) of the run's specification and of the :data:`KEY_FIELDS` of
    the code's provenance; for a run of another robot (``spec.urdf``), of that URDF's content too
    (a packaged robot's run leaves the field out, so its key is what it was before the field)."""
    missing = [k for k in KEY_FIELDS if k not in origin]
    if missing:
        raise InvalidInputError(f"a provenance needs {missing} to key a run; it has {sorted(origin)}")
    fields = spec_dict(spec)
    if fields.get("urdf") is None:
        fields.pop("urdf", None)
    else:
        fields["urdf_sha256"] = hashlib.sha256(Path(spec.urdf).read_bytes()).hexdigest()
    blob = json.dumps({"spec": fields, **{k: origin[k] for k in KEY_FIELDS}}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


class ResultStore:
    """The results folder ``directory`` (created on first write).

    Args:
        directory: the folder.
        origin: the provenance to key runs with (default :func:`provenance` of the running code).
    """

    def __init__(self, directory: str | Path, origin: dict | None = None):
        self.directory = Path(directory)
        self.origin = provenance() if origin is None else dict(origin)

    @property
    def runs_dir(self) -> Path:
        return self.directory / "runs"

    def key(self, spec: RunSpec) -> str:
        return run_key(spec, self.origin)

    def has(self, spec: RunSpec, record: bool = False) -> bool:
        """True when the run is stored (with its traces, if ``record``)."""
        key = self.key(spec)
        ok = (self.runs_dir / f"{key}.json").is_file()
        return ok and (not record or (self.runs_dir / f"{key}.npz").is_file())

    def load(self, spec: RunSpec) -> RunResult:
        """The stored result of ``spec`` (its traces too, when they were stored)."""
        key = self.key(spec)
        path = self.runs_dir / f"{key}.json"
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise InvalidInputError(f"no readable stored run {key} for {spec.label()!r} in {self.directory}") from exc
        traces = {}
        npz = self.runs_dir / f"{key}.npz"
        if npz.is_file():
            with np.load(npz) as f:
                traces = _nested_traces({k: (f[k].item() if f[k].ndim == 0 else f[k]) for k in f.files})
        return RunResult(spec_from_dict(data["spec"]), data["metrics"], data["implementation"], traces)

    def save(self, result: RunResult, label: str = "") -> str:
        """Store one result (and its traces); returns its key. ``runs.csv`` is rewritten by
        :meth:`write_table`.

        The traces are written first and the JSON last, each atomically: a stored JSON is the
        mark of a complete run, so a process killed between the two writes leaves a run that
        :meth:`has` does not count, never a JSON without the traces it was to keep."""
        key = self.key(result.spec)
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        data = {
            "key": key,
            "label": label or result.spec.label(),
            "spec": spec_dict(result.spec),
            "implementation": result.implementation,
            "metrics": result.metrics,
        }
        if result.traces:
            path = self.runs_dir / f"{key}.npz"
            tmp = _unique_tmp(path)
            with open(tmp, "wb") as f:  # a file object: np.savez adds no ".npz" to the name
                np.savez_compressed(f, **_flat_traces(result.traces))
            tmp.replace(path)
        _atomic_write(self.runs_dir / f"{key}.json", json.dumps(data, indent=1, default=_json_default))
        return key

    def rows(self) -> list[dict]:
        """Every stored run as one flat row (specification and scalar metrics)."""
        rows = []
        for path in sorted(self.runs_dir.glob("*.json")):
            data = json.loads(path.read_text())
            row = {"key": data["key"], "label": data["label"], "implementation": data["implementation"]}
            row.update({k: _scalar(v) for k, v in data["spec"].items()})
            metrics = data["metrics"]
            extra = sorted(k for k, v in metrics.items() if k not in CSV_METRICS and np.isscalar(v))
            row.update({k: metrics.get(k) for k in (*CSV_METRICS, *extra)})
            rows.append(row)
        return rows

    def write_table(self) -> Path:
        """Rewrite ``runs.csv`` from the stored runs."""
        rows = self.rows()
        columns: list[str] = []
        for row in rows:
            columns += [c for c in row if c not in columns]
        path = self.directory / "runs.csv"
        self.directory.mkdir(parents=True, exist_ok=True)
        tmp = _unique_tmp(path)
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
        tmp.replace(path)
        return path

    def write_metadata(self, **extra) -> Path:
        """Write ``metadata.json``: the provenance, the date, and ``extra`` (JSON-ready)."""
        path = self.directory / "metadata.json"
        old = {}
        if path.is_file():
            try:
                old = json.loads(path.read_text())
            except ValueError:
                old = {}
        now = datetime.now(timezone.utc).isoformat(timespec="seconds")
        meta = {**old, **self.origin, **extra, "created": old.get("created", now), "updated": now}
        self.directory.mkdir(parents=True, exist_ok=True)
        _atomic_write(path, json.dumps(meta, indent=2, sort_keys=True, default=_json_default) + "\n")
        return path


#: Separates a trace that is a table (``footprints``) from its columns in a stored ``.npz``.
_COLUMN = "/"


def _flat_traces(traces: dict) -> dict[str, np.ndarray]:
    """The traces as arrays for ``np.savez``: a table (a dict of columns, such as ``footprints``)
    becomes one array per column, ``footprints/x``, so that nothing needs pickling."""
    out = {}
    for k, v in traces.items():
        if isinstance(v, dict):
            out.update({f"{k}{_COLUMN}{c}": np.asarray(col) for c, col in v.items()})
        else:
            out[k] = np.asarray(v)
    return out


def _nested_traces(flat: dict) -> dict:
    """The inverse of :func:`_flat_traces`."""
    out: dict = {}
    for k, v in flat.items():
        table, sep, column = k.partition(_COLUMN)
        if sep:
            out.setdefault(table, {})[column] = v
        else:
            out[k] = v
    return out


def _scalar(v):
    return json.dumps(v) if isinstance(v, list | dict) else v


def _unique_tmp(path: Path) -> Path:
    """A temporary name beside ``path`` that no other writer uses (the process id and a random
    suffix): two processes that rewrite the same file of one results folder (two ``hexocp compare``
    at once) each replace it whole, and neither renames the other's temporary file."""
    return path.with_name(f"{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")


def _atomic_write(path: Path, text: str) -> None:
    tmp = _unique_tmp(path)
    tmp.write_text(text)
    tmp.replace(path)


def _json_default(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(type(x))


__all__ = [
    "CSV_METRICS",
    "KEY_FIELDS",
    "KEY_LIBRARIES",
    "ResultStore",
    "library_versions",
    "provenance",
    "run_key",
    "source_files",
    "sources_sha256",
    "spec_dict",
    "spec_from_dict",
]
