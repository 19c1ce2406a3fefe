"""Loading a scenario: a YAML file plus override snippets, checked against the schema, the
platform kind's defaults applied to what the scenario does not set, then validated.

Loaded the way Drake's ``examples/hardware_sim`` loads its ``Scenario``: ``yaml_load_typed``
from a file, then YAML override text merged on top. Before anything reaches it the raw YAML
is checked against the schema (:func:`drake_landing.common.settings.check_raw`), so that a
wrong key or a wrong type is a one-line :class:`ConfigError` naming the dotted field.
"""

from __future__ import annotations

from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_landing.camera.settings import REALISM_PRESETS
from drake_landing.common import paths
from drake_landing.common.settings import (
    ConfigError,
    check_raw,
    expand_dotted,
    leaf_keys,
    parse_yaml,
    to_dict,
)
from drake_landing.scenario.schema import Scenario
from drake_landing.scenario.validation import validate
from drake_landing.world.settings import KIND_DEFAULTS


def _load_onto(base: Scenario, data: dict) -> Scenario:
    check_raw(data, Scenario)
    if not data:
        return base
    text = yaml.safe_dump(data)
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=base)
    except Exception as e:  # Anything the structural check let through.
        first_line = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise ConfigError("", f"could not load scenario: {first_line}") from e


def apply_kind_defaults(scenario: Scenario, given: set[str] = frozenset()) -> Scenario:
    """Sets the platform kind's own defaults (world.settings.KIND_DEFAULTS) on every field
    not in `given`: switching platform.kind alone gives a scenario that loads and flies."""
    for key, value in KIND_DEFAULTS.get(scenario.platform.kind, {}).items():
        if key in given:
            continue
        section, name = key.split(".")
        setattr(getattr(scenario, section), name, value)
    return scenario


def apply_realism(scenario: Scenario, given: set[str] = frozenset()) -> Scenario:
    """Sets camera.realism's look (camera.settings.REALISM_PRESETS) on the camera
    fields the scenario does not set itself."""
    preset = REALISM_PRESETS.get(scenario.camera.realism)
    if preset is None:
        return scenario  # validation names the bad value
    for name, value in preset.items():
        if f"camera.{name}" not in given:
            setattr(scenario.camera, name, value)
    return scenario


def load_scenario(filename: str | Path | None = None, overrides: list[str] = (),
                  *, validate_result: bool = True, flight: bool = True) -> Scenario:
    """Loads a scenario from a YAML file (None: the defaults) plus override snippets, each
    YAML text with dotted keys, e.g. ``'platform.speed_mps: 8.5'``; later ones win.

    The platform kind's own defaults (``world.settings.KIND_DEFAULTS``: a stationary
    platform's zero speed, a ship's flight deck and airborne start) apply to the fields
    not set since the kind was last changed: in the layer (the file, or an override) that
    changed ``platform.kind`` or after it. So ``--set 'platform.kind: ship'`` on any
    scenario gives a ship that flies, while a value given with or after the kind is kept
    (and validated). Then every value is validated (a one-line :class:`ConfigError`
    naming the field); flight False leaves out what only a flown landing needs (the
    offline estimator's scenario: :func:`~drake_landing.scenario.validation.validate`)."""
    scenario = Scenario()
    layers: list[tuple[str, str]] = []  # (YAML text, where it came from)
    if filename is not None:
        path = Path(filename)
        if not path.is_file():
            raise ConfigError("", f"scenario file not found: {path}")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError("", f"cannot read scenario file {path}: "
                                  f"{getattr(e, 'strerror', None) or e}") from None
        if not text.strip():
            raise ConfigError("", f"scenario file is empty: {path} (an empty scenario is "
                                  "not the defaults by accident: write {} for those)")
        layers.append((text, str(path)))
    layers += [(text, f"--set '{text}'") for text in overrides]
    given: set[str] = set()  # the fields set since the platform kind last changed
    every_given: set[str] = set()
    for k, (text, where) in enumerate(layers):
        data = expand_dotted(parse_yaml(text, where))
        kind_before = scenario.platform.kind
        scenario = _load_onto(scenario, data)
        if scenario.platform.kind != kind_before:
            given = set()
        given |= leaf_keys(data)
        every_given |= leaf_keys(data)
        if k == 0 and filename is not None:
            calibration = scenario.camera.calibration
            if calibration and not Path(calibration).is_absolute():
                # A file the scenario names lives beside it.
                scenario.camera.calibration = str(Path(filename).parent / calibration)
    scenario = apply_kind_defaults(scenario, given)
    scenario = apply_realism(scenario, every_given)
    if validate_result:
        validate(scenario, flight=flight)
    return scenario


def scenario_to_dict(scenario: Scenario) -> dict:
    """Plain-data form of the scenario (for result.json), round-trippable through YAML."""
    return to_dict(scenario)


def resolve_scenario_file(name: str | None) -> Path:
    """A scenario argument as a file: a path, or a shipped scenario's name (None: the
    default, the paper's Case 1)."""
    if name is None:
        return paths.scenario_path(paths.DEFAULT_SCENARIO)
    path = Path(name)
    if path.is_file():
        return path
    try:
        return paths.scenario_path(name)
    except FileNotFoundError:
        raise ConfigError("", f"scenario file not found: {name}") from None
