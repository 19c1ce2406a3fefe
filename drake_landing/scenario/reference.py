"""The scenario reference (docs/scenario_reference.md), generated from the settings
dataclasses themselves: each key's type and default from the schema, its meaning from the
comment on (or just above) its field, its unit from its name's suffix (the package names
non-SI units: ``yaw_deg``, ``cmd_pct``), each section's introduction from its docstring.

    python docs/generate.py

A test fails when the committed page differs from what :func:`render_reference` writes.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import io
import textwrap
import tokenize
import types
import typing

from drake_landing.common.settings import is_struct, schema_fields
from drake_landing.scenario.schema import SIMULATOR_FIELDS, Scenario
from drake_landing.world.settings import KIND_DEFAULTS

# Name suffix -> unit, longest first.
_SUFFIX_UNITS = (
    ("_pct_per_mps", "%/(m/s)"), ("_pct_per_m", "%/m"), ("_deg_s", "deg/s"),
    ("_rad_s", "rad/s"), ("_per_s", "1/s"), ("_mps2", "m/s^2"), ("_mps", "m/s"),
    ("_kgm2", "kg m^2"), ("_kg", "kg"), ("_deg", "deg"), ("_rad", "rad"), ("_px", "px"),
    ("_pct", "%"), ("_squares", "squares"), ("_n", "N"), ("_m", "m"), ("_s", "s"),
)
# Keys whose names carry no unit suffix.
_UNITS = {"width": "px", "height": "px", "filter_window": "frames", "kp": "%/m",
          "ki": "%/(m s)", "kd": "%/(m/s)", "pixel_noise_std": "grey levels",
          "accuracy": "-", "froude_scale": "-"}


def unit_of(name: str) -> str:
    if name in _UNITS:
        return _UNITS[name]
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return ""


def field_comments(cls) -> dict[str, str]:
    """Field name -> its comment: the comment lines just above the field and any comment on
    the lines of its statement, joined."""
    source = textwrap.dedent(inspect.getsource(cls))
    comments: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            comments[tok.start[0]] = tok.string.lstrip("#").strip()
    lines = source.splitlines()
    body = ast.parse(source).body[0]
    out = {}
    for node in body.body:
        if not hasattr(node, "target") or not hasattr(node.target, "id"):
            continue
        above, k = [], node.lineno - 1
        while k >= 1 and lines[k - 1].strip().startswith("#"):
            above.insert(0, comments[k])
            k -= 1
        own = [comments[i] for i in range(node.lineno, node.end_lineno + 1) if i in comments
               and not lines[i - 1].strip().startswith("#")]
        out[node.target.id] = " ".join(above + own).strip()
    return out


def _type_text(hint) -> str:
    origin = typing.get_origin(hint)
    if origin is list:
        (item,) = typing.get_args(hint)
        if is_struct(item):
            return "list of {" + ", ".join(schema_fields(item)) + "}"
        return f"list of {_type_text(item)}s"
    if origin is typing.Union or origin is types.UnionType:
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        return f"{_type_text(args[0])} or null"
    return {float: "number", int: "integer", bool: "boolean", str: "string"}.get(
        hint, getattr(hint, "__name__", str(hint)))


def _value_text(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"' if value == "" else value
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if is_struct(type(value)):
        return "{" + ", ".join(f"{k}: {_value_text(getattr(value, k))}"
                               for k in schema_fields(type(value))) + "}"
    return str(value)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _section(name: str, cls, instance, meaning: str) -> list[str]:
    doc = inspect.getdoc(cls) or ""
    title, _, rest = meaning.partition(". ")
    out = [f"## `{name}`: {title.rstrip('.')}" if title else f"## `{name}`", ""]
    if rest:
        out += [rest, ""]
    if doc and cls.__module__.startswith("drake_landing"):
        out += [" ".join(doc.split("\n\n")[0].split()), ""]
        for para in doc.split("\n\n")[1:]:
            out += [para.strip(), ""]
    out += ["| key | type | default | unit | meaning |", "|---|---|---|---|---|"]
    comments = field_comments(cls) if dataclasses.is_dataclass(cls) else SIMULATOR_FIELDS
    for key, hint in schema_fields(cls).items():
        out.append(f"| `{name}.{key}` | {_cell(_type_text(hint))} | "
                   f"`{_cell(_value_text(getattr(instance, key)))}` | {unit_of(key)} | "
                   f"{_cell(comments.get(key, ''))} |")
    return out + [""]


def render_reference() -> str:
    """The whole page (Markdown)."""
    defaults = Scenario()
    top = field_comments(Scenario)
    out = [
        "# Scenario reference",
        "",
        "Every key of a scenario file, with its type, default, unit and meaning. A file lists",
        "only what differs from these defaults; `--set 'section.key: value'` overrides any",
        "key on the command line (later ones win). Loading checks every key and type, then",
        "every value; a mistake is one line naming the field (and, for an unknown key, the",
        "nearest known one), and the command exits with status 2.",
        "",
        "Generated from the settings dataclasses by `python docs/generate.py` (a test fails",
        "when this page is stale).",
        "",
        "## Defaults that depend on the platform kind",
        "",
        "Which fields a kind reads: every kind reads the common `platform` fields; only a",
        "circle reads `circle_radius_m`, only an S-pattern `s_amplitude_deg` and",
        "`s_wavelength_m`, only a ship the fields from `sea_state` on. A field a kind does not",
        "read is ignored for it (and still validated). Where a kind needs another default, the",
        "loader applies it to every field not set since `platform.kind` last changed (in the",
        "file or override that changed the kind, or a later one): `--set 'platform.kind: ship'`",
        "alone gives a ship that flies, and a value given with or after the kind is kept.",
        "",
        "| kind | key | default for this kind |",
        "|---|---|---|",
    ]
    for kind, values in KIND_DEFAULTS.items():
        for key, value in values.items():
            out.append(f"| {kind} | `{key}` | `{_value_text(value)}` |")
    out += ["", "## Top level", "", "| key | type | default | unit | meaning |",
            "|---|---|---|---|---|"]
    hints = schema_fields(Scenario)
    sections = []
    for key, hint in hints.items():
        if is_struct(hint):
            sections.append((key, hint))
            continue
        out.append(f"| `{key}` | {_cell(_type_text(hint))} | "
                   f"`{_cell(_value_text(getattr(defaults, key)))}` | {unit_of(key)} | "
                   f"{_cell(top.get(key, ''))} |")
    out.append("")
    for key, cls in sections:
        out += _section(key, cls, getattr(defaults, key), top.get(key, ""))
    return "\n".join(out).rstrip("\n") + "\n"


def undocumented_keys() -> list[str]:
    """Dotted keys without a meaning (the tests require none)."""
    missing = [k for k, v in field_comments(Scenario).items() if not v]
    for key, cls in schema_fields(Scenario).items():
        if not is_struct(cls):
            continue
        comments = field_comments(cls) if dataclasses.is_dataclass(cls) else SIMULATOR_FIELDS
        missing += [f"{key}.{k}" for k in schema_fields(cls) if not comments.get(k)]
    return missing
