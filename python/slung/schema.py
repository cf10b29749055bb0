"""The run configuration's schema, as the Rust core exports it.

Every field of a run -- ``plant.vehicle.mass``, ``settings.duration``,
``controller.adaptive.cap``, ... -- is described once, in the core: its type, allowed
range, unit, default and meaning. The core checks whole configurations with it (one call,
whatever the entry point: Python objects, a scenario file, a dict). The parameter classes
(:class:`slung.Vehicle`, :class:`slung.Settings`, ...) check their own fields at
construction with the same rules and the same messages, read from here, without a call
into the core per object.

``FIELDS`` maps each field to its description, keyed by its path (``plant.vehicle.mass``)
or, for a field of one kind of a tagged block, by path and kind
(``controller.gamma@mssc``, ``reference.times@waypoints``): ``kind`` (``number``, ``numbers``,
``vector``, ``optional_vector``, ``rows``, ``triples``, ``integer``, ``flag``,
``choice``, ``optional_names``, ``table``, ``optional_table``, ``tagged``,
``optional_tagged``), ``min``,
``max``, ``min_open``, ``max_open`` (numbers), ``count``, ``integer_bounds``,
``choices``, ``unit``, ``doc``, ``default``, ``expected`` (the words of the error
message) and ``when`` (for the fields of one kind of a tagged block).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from . import _core
from .errors import ParameterError

__all__ = [
    "FIELDS",
    "check",
    "check_increasing",
    "default",
    "error",
    "fields_under",
    "json_schema",
    "show",
]


def _key(f: Mapping[str, Any]) -> str:
    return f["path"] if f["when"] is None else f"{f['path']}@{f['when'][1]}"


FIELDS: dict[str, dict[str, Any]] = {_key(f): f for f in _core.schema()}
"""Every field of the run configuration, by path (and kind, within a tagged block)."""

_SHOWN_ITEMS = 8


def fields_under(prefix: str, kind: str | None = None) -> dict[str, dict[str, Any]]:
    """The fields directly inside the block ``prefix`` (``plant.vehicle``; with ``kind``,
    the fields of that kind of a tagged block), by key."""
    depth = prefix.count(".") + 1 if prefix else 0
    return {
        f["path"].rsplit(".", 1)[-1]: f
        for f in FIELDS.values()
        if f["path"].startswith(prefix + ".")
        and f["path"].count(".") == depth
        and (f["when"] is None or f["when"][1] == kind)
    }


def default(key: str) -> Any:
    """The core's default value of the field ``key`` (see ``FIELDS``)."""
    return FIELDS[key]["default"]


def show(value: Any) -> str:
    """``value`` as the core prints it in messages (Python's ``repr`` of plain data)."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fiu" and value.ndim != 1:
            return f"an array of shape ({', '.join(str(d) for d in value.shape)})"
        return show([float(v) for v in value] if value.dtype.kind in "fiu" else value.tolist())
    if isinstance(value, np.generic):
        return show(value.item())
    if isinstance(value, (list, tuple)):
        items = [show(v) for v in value[:_SHOWN_ITEMS]]
        if len(value) > _SHOWN_ITEMS:
            items.append(f"... ({len(value)} items)")
        return "[" + ", ".join(items) + "]"
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        items = [f"{k!r}: {show(v)}" for k, v in list(value.items())[:_SHOWN_ITEMS]]
        if len(value) > _SHOWN_ITEMS:
            items.append(f"... ({len(value)} items)")
        return "{" + ", ".join(items) + "}"
    if isinstance(value, float) and not isinstance(value, bool):
        return repr(float(value))
    return repr(value)


def error(path: str, value: Any, expected: str, file: str | None = None) -> ParameterError:
    """The :class:`ParameterError` the core raises: ``path = value: expected ...``."""
    message = f"{path} = {show(value)}: expected {expected}"
    err = ParameterError(f"{file}: {message}" if file else message)
    err.parameter, err.value, err.expected, err.file = path, value, expected, file
    return err


def _is_number(v: Any) -> bool:
    kind = type(v)
    if kind is float or kind is int:
        return True
    return isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))


def _in_range(f: Mapping[str, Any], x: float) -> bool:
    if not math.isfinite(x):
        return False
    lo, hi = f["min"], f["max"]
    above = x > lo if f["min_open"] else x >= lo
    below = x < hi if f["max_open"] else x <= hi
    return bool(above and below)


def _inside(f: Mapping[str, Any], x: np.ndarray) -> np.ndarray:
    """``_in_range`` of every value of an array (finiteness checked by the caller)."""
    above = x > f["min"] if f["min_open"] else x >= f["min"]
    below = x < f["max"] if f["max_open"] else x <= f["max"]
    return above & below  # type: ignore[no-any-return]


def _items(value: Any) -> list[Any] | None:
    """The items of a list, tuple or array (None for anything else)."""
    if isinstance(value, np.ndarray):
        return list(value) if value.ndim >= 1 else None
    if isinstance(value, (list, tuple)):
        return list(value)
    return None


def _numbers(path: str, f: Mapping[str, Any], value: Any, count: int | None) -> tuple[float, ...]:
    if isinstance(value, np.ndarray) and value.dtype.kind in "fiu" and value.ndim == 1:
        floats = value.astype(float)
        if (count is None or len(floats) == count) and (len(floats) or not f.get("non_empty")):
            if (np.isfinite(floats) & _inside(f, floats)).all():
                return tuple(floats.tolist())
    items = _items(value)
    if items is None or (count is not None and len(items) != count):
        raise error(path, value, f["expected"])
    if f.get("non_empty") and not items:
        raise error(path, value, f["expected"])
    out = []
    for i, item in enumerate(items):
        if not _is_number(item):
            raise error(path, value, f["expected"])
        x = float(item)
        if not _in_range(f, x):
            raise error(f"{path}[{i}]", item, f["expected_each"])
        out.append(x)
    return tuple(out)


def _rows(
    path: str, f: Mapping[str, Any], value: Any, width: int | None
) -> tuple[tuple[float, ...], ...]:
    if (
        isinstance(value, np.ndarray)
        and value.dtype.kind in "fiu"
        and value.ndim == 2
        and (width is None or value.shape[1] == width)
    ):
        floats = value.astype(float)
        inside = np.isfinite(floats) & _inside(f, floats)
        if inside.all():
            return tuple(map(tuple, floats.tolist()))
    rows = _items(value)
    if rows is None:
        raise error(path, value, f["expected"])
    out = []
    for i, row in enumerate(rows):
        items = _items(row)
        if items is None or (width is not None and len(items) != width):
            raise error(f"{path}[{i}]", row, f["expected"])
        values = []
        for j, item in enumerate(items):
            if not _is_number(item) or not _in_range(f, float(item)):
                raise error(f"{path}[{i}][{j}]", item, f["expected_each"])
            values.append(float(item))
        out.append(tuple(values))
    return tuple(out)


def check(key: str, value: Any, path: str | None = None) -> Any:
    """``value`` checked against the field ``key`` (see ``FIELDS``) and normalised (floats,
    tuples of floats); raises the :class:`ParameterError` the core would raise for it,
    naming the field by ``path`` (default: its path in the run configuration)."""
    f = FIELDS[key]
    path, kind = path or f["path"], f["kind"]
    if kind == "number":
        if not _is_number(value) or not _in_range(f, float(value)):
            raise error(path, value, f["expected"])
        return float(value)
    if kind == "numbers":
        return _numbers(path, f, value, f["count"])
    if kind == "vector":
        return _numbers(path, f, value, None)
    if kind == "optional_vector":
        return None if value is None else _numbers(path, f, value, None)
    if kind == "rows":
        return _rows(path, f, value, None)
    if kind == "triples":
        return _rows(path, f, value, 3)
    if kind == "integer":
        lo, hi = f["integer_bounds"]
        ok = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
        if not ok or not lo <= int(value) <= hi:
            raise error(path, value, f["expected"])
        return int(value)
    if kind == "flag":
        if not isinstance(value, (bool, np.bool_)):
            raise error(path, value, f["expected"])
        return bool(value)
    if kind == "choice":
        if not isinstance(value, str) or value not in f["choices"]:
            raise error(path, value, f["expected"])
        return value
    if kind == "optional_names":
        if value is None:
            return None
        items = _items(value)
        if items is None or isinstance(value, str):
            raise error(path, value, f["expected"])
        for i, item in enumerate(items):
            if not isinstance(item, str):
                raise error(f"{path}[{i}]", item, "a name (a string)")
        return tuple(items)
    raise TypeError(f"{path} is a {kind}: check its fields one by one")


def check_fields(obj: Any, prefix: str, names: Iterable[str], kind: str | None = None) -> None:
    """Check and normalise the attributes ``names`` of ``obj`` (a parameter class of the
    block ``prefix``; ``kind`` for a kind of a tagged block) in place."""
    suffix = f"@{kind}" if kind else ""
    for name in names:
        setattr(obj, name, check(f"{prefix}.{name}{suffix}", getattr(obj, name)))


def check_increasing(path: str, times: tuple[float, ...]) -> None:
    """Refuses times that are not strictly increasing, as the core does."""
    for i in range(1, len(times)):
        if times[i] <= times[i - 1]:
            raise error(
                f"{path}[{i}]",
                times[i],
                f"a time > {path}[{i - 1}] = {times[i - 1]!r} [s] (times strictly increasing)",
            )


def check_row_count(path: str, rows: int, times: int) -> None:
    """Refuses a table without one row per time, as the core does."""
    if rows != times:
        err = error(path, None, f"one row per time ({times} rows)")
        err.args = (f"{path} = {rows} rows: expected one row per time ({times} rows)",)
        err.value = rows
        raise err


_JSON_TYPES = {
    "number": "number",
    "integer": "integer",
    "flag": "boolean",
    "choice": "string",
}


def json_schema() -> dict[str, Any]:
    """The run configuration as a JSON Schema (draft 2020-12) document, from ``FIELDS``:
    blocks are objects (no unknown keys), numbers carry their bounds, units and meaning
    are in each property's ``description``."""

    def node(f: Mapping[str, Any]) -> dict[str, Any]:
        kind = f["kind"]
        doc = f["doc"] + (f" [{f['unit']}]" if f["unit"] else "")
        out: dict[str, Any] = {"description": doc}
        bounds: dict[str, Any] = {}
        if "min" in f and math.isfinite(f["min"]):
            bounds["exclusiveMinimum" if f["min_open"] else "minimum"] = f["min"]
        if "max" in f and math.isfinite(f["max"]):
            bounds["exclusiveMaximum" if f["max_open"] else "maximum"] = f["max"]
        number = {"type": "number", **bounds}
        if kind in _JSON_TYPES:
            out["type"] = _JSON_TYPES[kind]
            if kind == "number":
                out.update(bounds)
            if kind == "choice":
                out["enum"] = list(f["choices"])
            if kind == "integer":
                lo, hi = f["integer_bounds"]
                out.update(minimum=lo, maximum=hi)
        elif kind in ("numbers", "vector", "optional_vector"):
            out.update(type="array", items=number)
            if f["count"] is not None:
                out.update(minItems=f["count"], maxItems=f["count"])
            if kind == "optional_vector":
                out["type"] = ["array", "null"]
        elif kind == "optional_names":
            out.update(type=["array", "null"], items={"type": "string"})
        elif kind in ("rows", "triples"):
            row: dict[str, Any] = {"type": "array", "items": number}
            if kind == "triples":
                row.update(minItems=3, maxItems=3)
            out.update(type="array", items=row)
        else:
            out.update(type="object", additionalProperties=False, properties={})
            if kind.startswith("optional"):
                out["type"] = ["object", "null"]
            if kind.endswith("tagged"):
                out["properties"]["kind"] = {"enum": list(f["choices"])}
        if f["default"] is not None and kind not in ("table", "optional_table"):
            out["default"] = f["default"]
        return out

    root: dict[str, Any] = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "slung run configuration",
        "type": "object",
        "additionalProperties": False,
        "properties": {},
    }
    nodes: dict[str, dict[str, Any]] = {"": root}
    for f in FIELDS.values():
        parent, _, key = f["path"].rpartition(".")
        nodes.setdefault(f["path"], node(f))
        nodes[parent]["properties"].setdefault(key, nodes[f["path"]])
    return root
