"""Studies: a JSON study (a file or a dict) checked, estimated and run as `rdea run` does it."""
import copy
import os
import warnings

from . import _rdea
from .results import open as open_results


class Study:
    """A checked study. Build it from a dict (``rdea.Study({...})``) or a file (``rdea.load(path)``,
    or ``rdea.Study(path)``).

    Every key is checked as the CLI checks a file: a bad study raises :class:`rdea.StudyError`,
    whose ``issues`` list the JSON path and the problem of each.
    """

    def __init__(self, document, *, source="<dict>"):
        if isinstance(document, _rdea._Study):
            self._study = document
        elif isinstance(document, (str, os.PathLike)):  # a path: as rdea.load
            self._study = _rdea._Study.from_file(os.fspath(document))
        else:
            self._study = _rdea._Study.from_object(document, source)

    @classmethod
    def _from_file(cls, path):
        return cls(_rdea._Study.from_file(os.fspath(path)))

    # --- what it is -----------------------------------------------------------------------
    @property
    def document(self):
        """The study as given (a dict)."""
        return self._study.document

    @property
    def resolved(self):
        """The whole study with every default filled in (a dict)."""
        return self._study.resolved

    @property
    def kind(self):
        """'plain', 'convergence', 'sweep', 'multifidelity', 'calibration' or 'bayesian'."""
        return self._study.kind

    @property
    def warnings(self):
        """What the study may not want though it is valid, as `rdea validate` prints them: ["path: why"]."""
        return list(self._study.warnings)

    @property
    def name(self):
        return self.resolved["name"]

    @property
    def out(self):
        """The output directory the study names (/output/dir)."""
        return self.resolved["output"]["dir"]

    def __repr__(self):
        return f"<rdea.Study {self.name!r} ({self.kind}) from {self._study.source}>"

    def with_values(self, changes):
        """A new study with values replaced, given as {JSON pointer: value}:
        ``study.with_values({"/model/particles": 500, "/sampler/samples": 8})``."""
        document = copy.deepcopy(self.document)
        for pointer, value in changes.items():
            _set_pointer(document, pointer, value)
        return Study(document, source=f"{self._study.source} with {', '.join(changes)}")

    # --- what it does ---------------------------------------------------------------------
    def validate(self):
        """What `rdea validate` says after 'ok — ' (StudyError if an expansion is invalid)."""
        return self._study.describe()

    def estimate(self, *, out=None, samples=None, samples_at_once=None, threads=None):
        """`rdea run --estimate`: prints the prediction and returns it (DIR/estimate.json) as a dict.

        samples_at_once: replaces /execution/samples_at_once (``threads`` is its old name).
        """
        return self._study.estimate(out, samples, _samples_at_once(samples_at_once, threads))

    def run(self, out=None, *, resume=False, retry_failed=False, samples=None, samples_at_once=None,
            threads=None, progress="auto", max_wall=None, figures=True):
        """Runs (or with ``resume=True`` continues) the study and returns its results.

        out: the output directory (default: the study's /output/dir). progress: 'auto', 'bar',
        'lines', None, or a callable(finished, failed, total) called about every 0.1 s. Ctrl-C
        stops as in the CLI (the first after the samples in flight, the second those too); the
        results so far are written, then KeyboardInterrupt is raised — ``resume=True`` continues.
        max_wall: seconds, then the run stops resumably. figures: the PNG figures (if /output/figures).
        samples_at_once: replaces /execution/samples_at_once (``threads`` is its old name).
        """
        r = self._study.run("run", out, samples, _samples_at_once(samples_at_once, threads), resume, retry_failed, progress,
                            float(max_wall or 0), figures)
        return _finish(r)

    def calibrate(self, out=None, *, resume=False, progress=None, max_wall=None, figures=True):
        """`rdea calibrate` on this study (it has /calibration or /bayesian)."""
        r = self._study.run("calibrate", out, None, None, resume, False, progress,
                            float(max_wall or 0), figures)
        return _finish(r)


def _samples_at_once(samples_at_once, threads):
    """samples_at_once, or its old name ``threads`` (with a DeprecationWarning); not both."""
    if threads is None:
        return samples_at_once
    if samples_at_once is not None:
        raise ValueError("give samples_at_once only: threads is its old name")
    warnings.warn("threads= is the old name of samples_at_once=", DeprecationWarning, stacklevel=3)
    return threads


def _finish(r):
    if r["end"] == "aborted":
        warnings.warn(f"stopped by failure_policy 'abort' after a failed sample ({r['pending']} pending); "
                      f"results so far are in {r['dir']}", RuntimeWarning, stacklevel=3)
    elif r["end"] == "all_failed":
        warnings.warn(f"every sample failed; see the failures in {r['dir']}/summary.json", RuntimeWarning,
                      stacklevel=3)
    elif r["end"] == "interrupted":
        warnings.warn(f"interrupted with {r['pending']} samples pending; run(..., resume=True) continues",
                      RuntimeWarning, stacklevel=3)
    return open_results(r["dir"])


def _set_pointer(document, pointer, value):
    if not pointer.startswith("/"):
        raise ValueError(f"{pointer!r}: a JSON pointer starts with '/' (e.g. '/model/n_particles')")
    tokens = [t.replace("~1", "/").replace("~0", "~") for t in pointer[1:].split("/")]
    node = document
    for t in tokens[:-1]:
        node = node[int(t)] if isinstance(node, list) else node.setdefault(t, {})
    last = tokens[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def load(path):
    """Reads and checks a study file (StudyError names the JSON path of every problem)."""
    return Study._from_file(path)


def calibrate(study, out=None, **options):
    """`rdea calibrate`: a Study, a path or a dict with /calibration or /bayesian."""
    if not isinstance(study, Study):
        study = load(study) if isinstance(study, (str, os.PathLike)) else Study(study)
    return study.calibrate(out, **options)
