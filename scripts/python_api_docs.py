#!/usr/bin/python3
"""Writes the Python module's API reference (docs/python-api.md) from its docstrings, so the
reference cannot drift from the code (tests/python/test_api.py checks it is current).

    PYTHONPATH=build/release/python /usr/bin/python3 scripts/python_api_docs.py > docs/python-api.md
"""
import inspect

import rdea

PUBLIC = ["load", "Study", "calibrate", "open", "Results", "SweepResults", "CalibrationResults",
          "MultifidelityResults", "ReliabilityResults", "components",
          "describe", "models", "Model", "register_model", "Sample", "StudyError"]


def signature(obj):
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return ""


def doc(obj):
    return inspect.cleandoc(obj.__doc__) if obj.__doc__ else ""


def members(cls):
    out = []
    for name, member in cls.__dict__.items():
        if name.startswith("_") and name != "__init__":
            continue
        if isinstance(member, property):
            out.append((f"{name}", "property", doc(member)))
        elif inspect.isfunction(member) or isinstance(member, classmethod):
            f = member.__func__ if isinstance(member, classmethod) else member
            out.append((f"{name}{signature(f)}", "method", doc(f)))
        elif type(member).__name__ in ("instancemethod", "builtin_function_or_method", "property"):
            out.append((name, "attribute", doc(member)))
        elif hasattr(member, "__get__") and getattr(member, "__doc__", None) and cls.__module__.startswith("rdea._rdea"):
            out.append((name, "attribute", doc(member)))
    return out


def main():
    lines = ["# Python API reference", "",
             "Generated from the docstrings by `scripts/python_api_docs.py` (do not edit; docs/python.md is the guide).", ""]
    for name in PUBLIC:
        obj = getattr(rdea, name)
        if inspect.isclass(obj):
            lines += [f"## `rdea.{name}`", "", doc(obj), ""]
            for title, kind, text in members(obj):
                lines += [f"- `{title}` ({kind})" + (f": {' '.join(text.split())}" if text else "")]
            lines.append("")
        elif callable(obj):
            lines += [f"## `rdea.{name}{signature(obj)}`", "", doc(obj), ""]
        else:
            lines += [f"## `rdea.{name}`", "", doc(type(obj)), ""]
    print("\n".join(lines).rstrip() + "\n", end="")


if __name__ == "__main__":
    main()
