"""What a run wrote, as NumPy arrays: ``rdea.open(dir)`` on a study's output directory."""
import json
import os
import pathlib

import numpy as np

from . import _rdea

_DONE, _FAILED = 1, 2


class Results:
    """One study's results.h5 (docs/results-format.md), read by rdea's own HDF5 reader.

    ``outputs``, ``inputs`` and ``diagnostics`` hold the successful samples in index order (what
    the statistics use; ``index`` says which samples they are). ``columns`` holds every sample's
    value (NaN unless done) as stored, with no copy. Series are per-sample arrays of their own length.

    Attributes: ``dir``, ``study`` (the resolved study, a dict), ``summary`` (summary.json),
    ``status`` (0 pending, 1 done, 2 failed per sample), ``done`` (status == 1), ``index``,
    ``seeds``, ``wall_time``, ``evaluations``, ``errors``, ``units`` ({name: SI unit}),
    ``columns``, ``inputs``, ``outputs``, ``diagnostics``.
    """

    def __init__(self, directory):
        self.dir = pathlib.Path(directory)
        data = _rdea._read_results(os.fspath(self.dir))
        self.study = data["study"]
        self.summary = data["summary"]
        self.rdea_version = data["rdea_version"]
        s = data["samples"]
        self.status = s["status"].astype(np.int8)
        self.seeds = s["seed"]
        self.wall_time = s["wall_time"]
        self.evaluations = s.get("evaluations")
        self.errors = s["error"]
        self.done = self.status == _DONE
        self.index = np.flatnonzero(self.done)
        self.units = {}
        self.columns = {}
        groups = {}
        for group in ("inputs", "outputs", "diagnostics"):
            groups[group] = {}
            for name, (values, attrs) in data[group].items():
                self.columns[name] = values
                groups[group][name] = values if self.done.all() else values[self.done]
                if "unit" in attrs:
                    self.units[name] = attrs["unit"]
        self.inputs, self.outputs, self.diagnostics = groups["inputs"], groups["outputs"], groups["diagnostics"]
        self._series = data["series"]
        for name, entry in self._series.items():
            if "unit" in entry:
                self.units[name] = entry["unit"]

    # --- counts -----------------------------------------------------------------------------
    @property
    def name(self):
        """The study's /name."""
        return self.study["name"]

    @property
    def n_samples(self):
        return len(self.status)

    @property
    def n_done(self):
        return int(self.done.sum())

    @property
    def n_failed(self):
        return int((self.status == _FAILED).sum())

    @property
    def n_pending(self):
        return self.n_samples - self.n_done - self.n_failed

    @property
    def complete(self):
        """No sample pending (the run was not interrupted)."""
        return bool(self.summary.get("complete", self.n_pending == 0))

    @property
    def failures(self):
        """[(index, error)] of the failed samples."""
        return [(int(i), self.errors[i]) for i in np.flatnonzero(self.status == _FAILED)]

    @property
    def statistics(self):
        """Each scalar output's statistics, as in summary.json (mean, std, cov, percentiles, ...)."""
        return self.summary.get("outputs", {})

    def __repr__(self):
        return (f"<rdea.Results {self.name!r}: {self.n_done} done, {self.n_failed} failed, "
                f"{self.n_pending} pending in {self.dir}>")

    # --- series -----------------------------------------------------------------------------
    @property
    def series(self):
        """{name: [one 1-D array per successful sample]} (views of the stored matrix, no copy)."""
        out = {}
        for name, entry in self._series.items():
            values, length = entry["values"], entry["length"]
            out[name] = [values[i, : int(length[i])] for i in self.index]
        return out

    def series_axis(self, name, sample):
        """The abscissa of a uniform-grid series (e.g. axial strain) for one sample, or None."""
        entry = self._series[name]
        if "axis_step" not in entry:
            return None
        return np.arange(int(entry["length"][sample])) * entry["axis_step"]

    # --- frames -----------------------------------------------------------------------------
    def to_pandas(self, *, all_samples=False):
        """Inputs, outputs and diagnostics as a DataFrame indexed by sample (pandas required).
        all_samples: every sample with its status and error, NaN where not done."""
        import pandas as pd

        if all_samples:
            frame = pd.DataFrame(self.columns, index=pd.RangeIndex(self.n_samples, name="sample"))
            frame.insert(0, "status", pd.Categorical.from_codes(self.status, ["pending", "done", "failed"]))
            frame["error"] = self.errors
            return frame
        return pd.DataFrame({**self.inputs, **self.outputs, **self.diagnostics},
                            index=pd.Index(self.index, name="sample"))

    @property
    def figures(self):
        """The PNG figures written after the run."""
        return sorted((self.dir / "figures").glob("*.png"))


class SweepResults:
    """A sweep's directory: one Results per point (``points``), the values swept and its summary."""

    def __init__(self, directory):
        self.dir = pathlib.Path(directory)
        self.summary = json.loads((self.dir / "summary.json").read_text())
        sweep = self.summary["sweep"]
        self.parameters = sweep["parameters"]
        self.values = [p["values"] for p in sweep["points"]]
        self.points = [Results(self.dir / p["dir"]) for p in sweep["points"]]

    def _stacked(self, group):
        names = set.intersection(*(set(getattr(p, group)) for p in self.points)) if self.points else set()
        return {n: np.concatenate([getattr(p, group)[n] for p in self.points]) for n in sorted(names)}

    @property
    def outputs(self):
        """Every point's successful samples stacked in point order ({name: array}; ``point`` says
        which point each came from; outputs that not every point has are left out). One point's
        own: ``sweep[k].outputs``."""
        return self._stacked("outputs")

    @property
    def inputs(self):
        """The /parameters of the stacked samples, as ``outputs``."""
        return self._stacked("inputs")

    @property
    def point(self):
        """The point of each stacked sample."""
        return np.concatenate([np.full(p.n_done, k) for k, p in enumerate(self.points)]) if self.points else np.array([])

    @property
    def envelope(self):
        """The strength envelope (sweeps with /sweep/envelope), or None."""
        return self.summary.get("envelope")

    def __len__(self):
        return len(self.points)

    def __getitem__(self, k):
        return self.points[k]

    def __repr__(self):
        return f"<rdea.SweepResults {len(self.points)} points over {', '.join(self.parameters)} in {self.dir}>"

    def to_pandas(self):
        """Every point's successful samples, with the point and its swept values as columns."""
        import pandas as pd

        frames = []
        for k, (r, values) in enumerate(zip(self.points, self.values)):
            f = r.to_pandas().reset_index()
            f.insert(0, "point", k)
            for j, (pointer, value) in enumerate(values.items()):
                f.insert(1 + j, pointer, value)
            frames.append(f)
        return pd.concat(frames, ignore_index=True)


class _Runs:
    """A study kind whose directory holds a summary and the studies it ran (each opened on demand)."""

    kind = ""

    def __init__(self, directory, summary_file):
        self.dir = pathlib.Path(directory)
        self.summary = json.loads((self.dir / summary_file).read_text())

    @property
    def runs(self):
        """The studies it ran (each evaluation, design round or level), opened, by directory name."""
        found = {}
        for d in sorted(self.dir.iterdir()):
            if d.is_dir() and (d / "results.h5").exists():
                found[d.name] = open(d)
        return found

    def __getitem__(self, key):
        return self.summary[key]

    def __repr__(self):
        return f"<rdea.{type(self).__name__} in {self.dir}>"


class CalibrationResults(_Runs):
    """A calibration's directory: calibration.json (or bayesian.json) as ``summary``, and ``runs``."""

    def __init__(self, directory):
        d = pathlib.Path(directory)
        name = "calibration.json" if (d / "calibration.json").exists() else "bayesian.json"
        super().__init__(d, name)
        self.kind = name[: -len(".json")]


class MultifidelityResults(_Runs):
    """A multi-fidelity study's directory: summary.json (the estimates) as ``summary``, its
    allocation, and ``runs`` (each level's study: level_K, level_K_coarse)."""

    kind = "multifidelity"

    def __init__(self, directory):
        super().__init__(directory, "summary.json")
        self.allocation = json.loads((self.dir / "allocation.json").read_text())


class ReliabilityResults(_Runs):
    """A reliability study's directory: reliability.json as ``summary`` (``probability``, ``cov``,
    ``interval``, the levels or the design point), ``samples`` (subset simulation: every level's
    samples as arrays ``level``, ``g``, ``value`` and ``z_NAME`` per parameter) and ``runs`` (each
    batch's study)."""

    kind = "reliability"

    def __init__(self, directory):
        super().__init__(directory, "reliability.json")

    @property
    def probability(self):
        return self.summary["probability"]

    @property
    def interval(self):
        return tuple(self.summary["interval"])

    @property
    def samples(self):
        """samples.csv as a dict of numpy arrays (subset simulation only; None otherwise)."""
        path = self.dir / "samples.csv"
        if not path.exists():
            return None
        import numpy as np
        with path.open() as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return {name: data[:, k] for k, name in enumerate(header)}

    @property
    def runs(self):
        """Every batch's study (level_L, level_L/step_SS, form/iteration_K, importance), by relative path."""
        found = {}
        for d in sorted(self.dir.rglob("journal.jsonl")):
            found[str(d.parent.relative_to(self.dir))] = open(d.parent)
        return found


def open(directory):
    """Opens an output directory: a study's (Results), a sweep's (SweepResults), a calibration's
    (CalibrationResults), a multi-fidelity study's (MultifidelityResults) or a reliability study's
    (ReliabilityResults)."""
    d = pathlib.Path(directory)
    if (d / "reliability.json").exists():
        return ReliabilityResults(d)
    if (d / "calibration.json").exists() or (d / "bayesian.json").exists():
        return CalibrationResults(d)
    if (d / "allocation.json").exists():
        return MultifidelityResults(d)
    summary = d / "summary.json"
    if summary.exists() and not (d / "journal.jsonl").exists():
        if "sweep" in json.loads(summary.read_text()):
            return SweepResults(d)
    return Results(d)
