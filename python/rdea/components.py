"""Components as `rdea list` / `rdea describe` show them, models by name, and models written in Python."""
import collections.abc
import numbers

from . import _rdea


def components(kind=None):
    """Every registered component as dicts {kind, name, summary}; kind: 'model', 'sampler',
    'statistic', 'distribution', 'field_generator' or 'kernel'."""
    return _rdea._components(kind or "")


def describe(name):
    """One component's declaration: params (key, type, unit, doc, default, allowed), outputs and
    the text `rdea describe NAME` prints (under 'text'). 'study' gives the study file's sections."""
    if name == "study":
        return {"name": "study", "text": _rdea._describe_study()}
    return _rdea._describe(name)


class Model:
    """A registered model, callable one realization at a time: ``rdea.models["dem.ucs"].run(...)``."""

    def __init__(self, name):
        self.name = name

    def describe(self):
        return describe(self.name)

    @property
    def outputs(self):
        return [o["name"] for o in describe(self.name)["outputs"]]

    def __repr__(self):
        return f"<rdea.Model {self.name!r}>"

    def study(self, params=None, *, parameters=None, fields=None, seed=1, samples=1):
        """The study document that runs this model with these settings (a dict to edit or run)."""
        doc = {"name": f"{self.name} from Python", "seed": seed,
               "model": {"type": self.name, **(params or {})},
               "sampler": {"type": "mc", "samples": samples},
               "output": {"dir": "out/python_model", "figures": False}}
        if parameters:
            doc["parameters"] = {k: v if isinstance(v, dict) else {"type": "constant", "value": v}
                                 for k, v in parameters.items()}
        if fields:
            doc["fields"] = fields
        return doc

    def run(self, params=None, *, parameters=None, fields=None, seed=1, index=0, threads=1, check=True):
        """One realization, evaluated exactly as sample `index` of a study with `seed` (same fields,
        same numbers, bitwise), nothing written. params: the model's own keys (as in /model);
        parameters: {name: value} for the study's /parameters; fields: a /fields section.
        Returns {ok, error, inputs, outputs, series, diagnostics, wall_s}; a failed realization
        raises RuntimeError unless check=False."""
        doc = self.study(params, parameters=parameters, fields=fields, seed=seed, samples=index + 1)
        r = _rdea._evaluate(doc, index, threads)
        if check and not r["ok"]:
            raise RuntimeError(f"{self.name} sample {index}: {r['error']}")
        return r


class _Models(collections.abc.Mapping):
    """rdea.models: every registered model by name (Python models too)."""

    def _names(self):
        return [c["name"] for c in components("model")]

    def __getitem__(self, name):
        names = self._names()
        if name not in names:
            raise KeyError(f"unknown model {name!r}; registered: {', '.join(names)}")
        return Model(name)

    def __iter__(self):
        return iter(self._names())

    def __len__(self):
        return len(self._names())


models = _Models()


def _output_list(spec, kind):
    """'y' | ['y', ...] | {'y': 'Pa'} | [('y', 'Pa', 'doc')] → [(name, kind, unit, doc)]."""
    if spec is None:
        return []
    if isinstance(spec, str):
        spec = [spec]
    if isinstance(spec, collections.abc.Mapping):
        spec = list(spec.items())
    out = []
    for entry in spec:
        if isinstance(entry, str):
            entry = (entry,)
        name, unit, doc = (tuple(entry) + ("", ""))[:3]
        out.append((name, kind, unit or "1", doc))
    return out


def _param_declaration(key, value):
    if isinstance(value, collections.abc.Mapping):
        return dict(value)
    if isinstance(value, bool):
        return {"type": "boolean", "default": value}
    if isinstance(value, numbers.Integral):
        return {"type": "integer", "default": value}
    if isinstance(value, numbers.Real):
        return {"type": "number", "default": float(value)}
    if isinstance(value, str):
        return {"type": "string", "default": value}
    if isinstance(value, (list, tuple)):
        kind = "string_list" if value and all(isinstance(v, str) for v in value) else "number_list"
        return {"type": kind, "default": list(value)}
    raise TypeError(f"params[{key!r}]: give a default (number, integer, bool, str, list) or a dict "
                    "{type, default, unit, doc, min, max, choices}")


def register_model(name, function, outputs, *, series=None, params=None, summary="", field_points=None):
    """Registers a model written in Python under `name`, for studies (``"model": {"type": name}``).

    function(x, fields, sample) -> {output: value}: x is {parameter: value} for the study's
    /parameters, fields {field: 1-D array at field_points}, sample an rdea.Sample (index, seed,
    params: the model's own keys). Scalars are floats; series 1-D arrays. An exception fails that
    sample (its message is the recorded error), as the failure policy says.
    outputs / series: names, {name: unit} or [(name, unit, doc)]. params: {key: default} or
    {key: {type, default, unit, doc, min, max, choices}}, checked like a built-in model's.
    field_points: an N × 3 array [m] where the study's random fields are evaluated.
    Registering the same name again replaces it (built-in names are refused).
    """
    declared = _output_list(outputs, "scalar") + _output_list(series, "series")
    decls = {k: _param_declaration(k, v) for k, v in (params or {}).items()}
    _rdea._register_model(name, function, declared, decls, summary, field_points)
    return Model(name)
