"""What every block's settings share: the one-line error, the checks, and the structural
check of raw YAML against a dataclass schema.

A block's settings are dataclasses beside the block (``drake_landing/<block>/settings.py``),
each with a ``validate(name)`` method for the checks that need only its own fields;
:mod:`drake_landing.scenario` composes them into a scenario and adds the checks that relate
several blocks. Before anything reaches Drake's ``yaml_load_typed``, raw YAML is checked
here against the schema, so that a wrong key or a wrong type is a one-line
:class:`ConfigError` naming the dotted field (``platform.speed_mps: ...``) rather than a
message from deep inside Drake, and an unknown key names the known key it was probably
meant to be.
"""

# No "from __future__ import annotations": the schema walk reads the field types.
import dataclasses
import difflib
import functools
import math
import types
import typing
import warnings

import yaml


class ConfigError(ValueError):
    """An invalid scenario. ``str(error)`` is one line that starts with the dotted field."""

    def __init__(self, field_name: str, message: str):
        self.field_name = field_name
        # One line whatever a user typed: a key or value with a line break is escaped.
        name = _one_line(str(field_name))
        text = _one_line(str(message))
        super().__init__(f"{name}: {text}" if name else text)


def _one_line(text: str) -> str:
    return text if text.isprintable() else repr(text)[1:-1]


def require(condition: bool, field_name: str, message: str) -> None:
    """Raises ConfigError(field_name, message) unless condition holds."""
    if not condition:
        raise ConfigError(field_name, message)


def require_positive(value: float, name: str) -> None:
    require(value > 0, name, f"must be > 0 (got {value})")


def require_nonnegative(value: float, name: str, unit: str = "") -> None:
    require(value >= 0, name, f"must be >= 0{' ' + unit if unit else ''} (got {value})")


def require_in(value, low, high, name: str, unit: str = "") -> None:
    """low <= value <= high."""
    require(low <= value <= high, name,
            f"must be in [{low:g}, {high:g}]{' ' + unit if unit else ''} (got {value})")


# --------------------------------------------------------------------------------------------
# The schema: dataclasses, and pydrake's bound structs (SimulatorConfig).


def schema_fields(schema) -> dict[str, typing.Any]:
    """Field name -> type of a dataclass or a pydrake struct (a read-only view: the types
    are resolved once a class, a reset of the learning environment walks them all)."""
    if isinstance(schema, type):
        return _schema_fields_of(schema)
    return _schema_fields(schema)


@functools.cache
def _schema_fields_of(schema: type) -> types.MappingProxyType:
    return types.MappingProxyType(_schema_fields(schema))


def _schema_fields(schema) -> dict[str, typing.Any]:
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dataclasses.fields(schema)}
    if hasattr(schema, "__fields__"):  # pydrake's bound structs, e.g. SimulatorConfig.
        return {f.name: f.type for f in schema.__fields__}
    raise TypeError(f"not a schema: {schema}")


def is_struct(schema) -> bool:
    return dataclasses.is_dataclass(schema) or hasattr(schema, "__fields__")


def dotted_keys(schema, prefix: str = "") -> list[str]:
    """Every dotted key of a schema, sections included (``platform``, ``platform.kind``)."""
    out = []
    for name, sub in schema_fields(schema).items():
        key = f"{prefix}.{name}" if prefix else name
        out.append(key)
        if is_struct(sub):
            out.extend(dotted_keys(sub, key))
    return out


def _type_name(value) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a mapping", type(None): "null"}.get(
                type(value), type(value).__name__)


def suggest_key(key: str, path: str, fields, root_schema=None) -> str:
    """' (did you mean X?)' for an unknown key: a key of that very name in another section
    of the root schema, else the nearest key at the same level; '' when nothing is near."""
    if root_schema is not None:
        elsewhere = [k for k in dotted_keys(root_schema) if k.rsplit(".", 1)[-1] == str(key)]
        if elsewhere:
            return f" (did you mean {elsewhere[0]}?)"
    near = difflib.get_close_matches(str(key), list(fields), n=1, cutoff=0.5)
    parent = path.rsplit(".", 1)[0] if "." in path else ""
    if near:
        return f" (did you mean {parent + '.' if parent else ''}{near[0]}?)"
    return ""


def check_raw(value, schema, path: str = "", root_schema=None) -> None:
    """Checks raw YAML data (from yaml.safe_load) against a schema: a ConfigError naming
    the dotted field for an unknown key or a value of the wrong type."""
    root_schema = root_schema if root_schema is not None else schema
    origin = typing.get_origin(schema)
    if is_struct(schema):
        if not isinstance(value, dict):
            raise ConfigError(path, f"expected a mapping of fields, got {_type_name(value)}")
        fields = schema_fields(schema)
        for key, sub in value.items():
            sub_path = f"{path}.{key}" if path else str(key)
            if key not in fields:
                hint = suggest_key(key, sub_path, fields, root_schema)
                raise ConfigError(sub_path, f"unknown key{hint} (known keys here: "
                                            f"{', '.join(fields)})")
            check_raw(sub, fields[key], sub_path, root_schema)
    elif origin is list:
        (item_type,) = typing.get_args(schema)
        if not isinstance(value, list):
            raise ConfigError(path, f"expected a list, got {_type_name(value)}")
        for i, item in enumerate(value):
            check_raw(item, item_type, f"{path}[{i}]", root_schema)
    elif origin is typing.Union or origin is types.UnionType:
        args = [a for a in typing.get_args(schema) if a is not type(None)]
        if value is not None:
            check_raw(value, args[0], path, root_schema)
    elif schema is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"expected a number, got {_type_name(value)} ({value!r})")
    elif schema is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"expected an integer, got {_type_name(value)} ({value!r})")
    elif schema is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"expected true or false, got {_type_name(value)} ({value!r})")
    elif schema is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"expected a string, got {_type_name(value)} ({value!r})")


def parse_yaml(text: str, where: str) -> dict:
    """A YAML mapping (None -> {}); a ConfigError naming `where` otherwise."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        first = str(e).strip().splitlines()
        raise ConfigError(
            "", f"{where}: invalid YAML: {' '.join(s.strip() for s in first)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError("", f"{where}: expected a mapping of scenario fields")
    return data


def expand_dotted(data: dict) -> dict:
    """{'platform.speed_mps': 8.5} -> {'platform': {'speed_mps': 8.5}}; merges siblings."""
    out: dict = {}
    for key, value in data.items():
        parts = str(key).split(".")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(key, "conflicts with another override of its parent")
        if isinstance(value, dict):
            value = expand_dotted(value)
        node[parts[-1]] = value
    return out


def leaf_keys(data: dict, prefix: str = "") -> set[str]:
    """The dotted keys of the leaves of nested data ({'a': {'b': 1}} -> {'a.b'})."""
    out = set()
    for key, value in data.items():
        dotted = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict):
            out |= leaf_keys(value, dotted)
        else:
            out.add(dotted)
    return out


def to_dict(value):
    """Plain data (dicts, lists, numbers, strings) of a settings tree, round-trippable
    through YAML."""
    if is_struct(value.__class__) and not isinstance(value, type):
        return {name: to_dict(getattr(value, name)) for name in schema_fields(type(value))}
    if isinstance(value, list):
        return [to_dict(v) for v in value]
    return value


def require_finite(settings, path: str = "") -> None:
    """Every float in a settings tree is finite (NaN and Inf load from YAML)."""
    if isinstance(settings, float) and not math.isfinite(settings):
        raise ConfigError(path, f"must be finite (got {settings})")
    if isinstance(settings, list):
        for i, v in enumerate(settings):
            require_finite(v, f"{path}[{i}]")
    elif is_struct(type(settings)):
        for name in schema_fields(type(settings)):
            require_finite(getattr(settings, name), f"{path}.{name}" if path else name)


def moved_attribute(old: str, new: str, get) -> property:
    """A read-only property under a former name: get(self), with a FutureWarning naming
    where the value now lives (a public class's field that moved)."""
    def read(self):
        warnings.warn(f"{type(self).__name__}.{old} is {new}", FutureWarning, stacklevel=2)
        return get(self)

    return property(read, doc=f"Deprecated: {new}.")
