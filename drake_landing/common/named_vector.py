"""Flat vectors read and written by name: the interface of Drake's ``namedview``, with groups.

A system's discrete state and its vector ports are flat arrays; their layout is defined once,
as a class made by :func:`named_vector`, and every reader and writer goes through it::

    SelectorState = named_vector("SelectorState", ["mode", ("override", 4), "escaping"])
    s = SelectorState(array)   # a view: writes go to the array
    s.mode = 2
    s.override = [0, 0, 0, 50]  # a group is an aliased slice of the array
    SelectorState.size          # 6

The views have the interface of ``pydrake.common.containers.namedview``'s (fields by name,
indexing, ``get_fields``; ``np.asarray(view)`` is the array itself) on a slotted class: a
field read or written is one property call (namedview's take three and five, through
``__getitem__`` and a ``hasattr`` check, and the selector, PID and filters touch a few
hundred fields a tick). A group ``(name, n)`` (or ``(name, ("a", "b"))``) adds the
fields ``name_0 ...`` (``name_a ...``) and reads and writes them together as ``view.name``;
``spans`` name runs of consecutive fields the same way.
"""

from __future__ import annotations

from collections import namedtuple
from collections.abc import Sequence

import numpy as np


class NamedVector:
    """A view of a flat vector by name: Drake's ``namedview`` interface (``get_fields``,
    indexing, ``len``, iteration, ``np.asarray``) on a slotted class, so that a field is one
    property call and an unknown name is refused without a Python ``__setattr__``."""

    __slots__ = ("_value",)
    _fields: tuple[str, ...] = ()
    _slices: dict[str, slice] = {}
    size = 0

    def __init__(self, value):
        if len(value) != self.size:
            raise ValueError(f"{type(self).__name__} views {self.size} values, got "
                             f"{len(value)}")
        self._value = value

    @classmethod
    def get_fields(cls) -> tuple[str, ...]:
        return cls._fields

    @classmethod
    def index_of(cls, field: str) -> int:
        return cls._fields.index(field)

    @classmethod
    def slice_of(cls, group: str) -> slice:
        return cls._slices[group]

    @classmethod
    def read(cls, value):
        """A snapshot of every field of value as a named tuple: faster than a view where a
        small vector is only read, field after field."""
        return cls._tuple._make(value)

    @classmethod
    def make(cls, **fields) -> np.ndarray:
        """A new vector of this layout from every field by name."""
        if set(fields) != set(cls._fields):
            raise TypeError(f"{cls.__name__}.make needs exactly its fields: "
                            f"{', '.join(cls._fields)}")
        return np.array([fields[f] for f in cls._fields], dtype=float)

    def __getitem__(self, i):
        return self._value[i]

    def __setitem__(self, i, value):
        self._value[i] = value

    def __len__(self):
        return self.size

    def __iter__(self):
        return iter(self._value)

    def __array__(self, dtype=None, copy=None):
        if copy:
            return np.array(self._value, dtype=dtype)
        return np.asarray(self._value, dtype=dtype)

    def __repr__(self):
        values = ", ".join(f"{f}={v!r}" for f, v in zip(self._fields, self._value))
        return f"{type(self).__name__}({values})"


def named_vector(name: str, layout: Sequence, spans: dict[str, tuple[str, str]] | None = None):
    """A :class:`NamedVector` class over the flat vector ``layout`` describes: field names,
    and ``(group, size or element names)`` for groups read and written as slices.
    ``spans``: more slices, ``{name: (first field, last field)}``. The class has ``size``,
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
    if len(set(fields)) != len(fields):
        raise ValueError(f"{name}: field names repeat")
    attributes = {field: _item_property(i) for i, field in enumerate(fields)}
    attributes.update({group: _slice_property(s) for group, s in slices.items()})
    attributes.update(__slots__=(), _fields=tuple(fields), _slices=slices, size=len(fields),
                      _tuple=namedtuple(name + "Values", fields))
    return type(name, (NamedVector,), attributes)


def _item_property(i: int) -> property:
    def get(self):
        return self._value[i]

    def set_(self, value):
        self._value[i] = value

    return property(get, set_)


def _slice_property(s: slice) -> property:
    def get(self):
        return self._value[s]

    def set_(self, value):
        self._value[s] = value

    return property(get, set_)
