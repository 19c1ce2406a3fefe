"""Flat vectors read and written by name: Drake's ``namedview`` with groups.

A system's discrete state and its vector ports are flat arrays; their layout is defined once,
as a class made by :func:`named_vector`, and every reader and writer goes through it::

    SelectorState = named_vector("SelectorState", ["mode", ("override", 4), "escaping"])
    s = SelectorState(array)   # a view: writes go to the array
    s.mode = 2
    s.override = [0, 0, 0, 50]  # a group is an aliased slice of the array
    SelectorState.size          # 6

Scalar fields are ``pydrake.common.containers.namedview``'s own; a group ``(name, n)`` (or
``(name, ("a", "b"))``) adds the fields ``name_0 ...`` (``name_a ...``) and reads and writes
them together as ``view.name``; ``spans`` name runs of consecutive fields the same way.
"""

from __future__ import annotations

from collections.abc import Sequence

from pydrake.common.containers import namedview


def named_vector(name: str, layout: Sequence, spans: dict[str, tuple[str, str]] | None = None):
    """A namedview class over the flat vector ``layout`` describes: field names, and
    ``(group, size or element names)`` for groups read and written as slices. ``spans``:
    more slices, ``{name: (first field, last field)}``. The class has ``size``,
    ``index_of(field)`` and ``slice_of(group)``."""
    fields: list[str] = []
    slices: dict[str, slice] = {}
    for entry in layout:
        if isinstance(entry, str):
            fields.append(entry)
            continue
        group, elements = entry
        names = [str(k) for k in range(elements)] if isinstance(elements, int) else elements
        slices[group] = slice(len(fields), len(fields) + len(names))
        fields += [f"{group}_{element}" for element in names]
    for span, (first, last) in (spans or {}).items():
        slices[span] = slice(fields.index(first), fields.index(last) + 1)
    base = namedview(name, fields, sanitize_field_names=False)
    attributes = {group: _slice_property(s) for group, s in slices.items()}
    attributes.update(
        size=len(fields), _slices=slices,
        index_of=classmethod(lambda cls, field: cls._fields.index(field)),
        slice_of=classmethod(lambda cls, group: cls._slices[group]))
    return type(name, (base,), attributes)


def _slice_property(s: slice) -> property:
    def get(self):
        return self._value[s]

    def set_(self, value):
        self._value[s] = value

    return property(get, set_)
