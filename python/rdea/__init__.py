"""rdea from Python: studies run by rdea's own library (not a subprocess), results as NumPy arrays,
models written in Python run under rdea's engine. docs/python.md.

    import rdea
    r = rdea.load("studies/quick.json").run(out="out/py")
    r.outputs["ucs"].mean()
"""
from ._rdea import StudyError, Sample, version as __version__
from .study import Study, load, calibrate
from .results import Results, SweepResults, CalibrationResults, MultifidelityResults, ReliabilityResults, open
from .components import components, describe, models, Model, register_model

__all__ = [
    "Study", "load", "calibrate", "open", "Results", "SweepResults", "CalibrationResults", "MultifidelityResults",
    "ReliabilityResults", "components", "describe", "models", "Model", "register_model", "StudyError", "Sample",
]
