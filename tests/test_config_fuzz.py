"""Fuzzing the scenario loader: whatever the YAML, a Scenario or one ConfigError line."""

import dataclasses
import typing

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.schema import Scenario


def _field_names(schema, prefix=""):
    names = []
    for f in dataclasses.fields(schema):
        names.append(prefix + f.name)
        hint = typing.get_type_hints(schema)[f.name]
        if dataclasses.is_dataclass(hint):
            names += _field_names(hint, prefix + f.name + ".")
    return names


KEYS = _field_names(Scenario)
scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4),
    st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)
documents = st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=10), values, max_size=5)


def _one_line_or_loaded(text: str) -> None:
    try:
        scenario = load_scenario(None, [text])
    except ConfigError as e:
        message = str(e)
        assert message and "\n" not in message, message
    else:
        assert isinstance(scenario, Scenario)


@pytest.mark.slow
@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents)
def test_any_mapping_loads_or_names_the_problem(document):
    _one_line_or_loaded(yaml.safe_dump(document, allow_unicode=True))


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_any_text_loads_or_names_the_problem(text):
    _one_line_or_loaded(text)
