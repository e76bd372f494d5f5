"""An rdea study as an OpenTURNS Function (python3-openturns): each input point is a sweep point
of the study, run by rdea (journaled, resumable, parallel over its realizations), and the value is
a statistic of an output over that point's realizations."""
import itertools
import pathlib

import openturns as ot

from .study import Study


def function(study, inputs, outputs, out, *, statistic="mean"):
    """study: an rdea.Study; inputs: the JSON pointers the function's arguments set, in order (e.g.
    ["/model/bond_strength", "/model/tan_phi"]); outputs: its scalar outputs, in order; out: a
    directory, where call K of the function runs as the zip sweep out/call_K; statistic: 'mean' of
    the realizations (a study without fields has one), or any key of the output's summary entry."""
    if not isinstance(study, Study):
        raise TypeError("study: give an rdea.Study (rdea.load(path) or rdea.Study(dict))")
    inputs, outputs = list(inputs), list(outputs)
    base = pathlib.Path(out)
    calls = itertools.count()

    def evaluate(X):
        X = [list(map(float, x)) for x in X]
        sweep = {"design": "zip", "parameters": {p: [x[j] for x in X] for j, p in enumerate(inputs)}}
        doc = dict(study.document)
        doc["sweep"] = sweep
        r = Study(doc, source=f"{study._study.source} as an OpenTURNS function").run(
            out=base / f"call_{next(calls):03d}", progress=None, figures=False)
        values = []
        for point in r.points:
            stats = point.statistics  # a point whose samples all failed has no value: NaN
            row = [stats.get(name, {}).get(statistic) for name in outputs]
            values.append([float("nan") if v is None else float(v) for v in row])
        return values

    f = ot.PythonFunction(len(inputs), len(outputs), func_sample=evaluate)
    f.setInputDescription(inputs)
    f.setOutputDescription(outputs)
    return f
