"""The paper's motion-capture validation, with the simulator as ground truth.

    python analysis/vision_validation.py --output DIR [--poses 300] [--seed 0]
                                         [--set 'camera.supersample: 2' ...]

Renders the cue from random known poses (forward 1-25 m, side +-2 m, vertical +-1 m, yaw
+-30 deg; only poses with the whole board in view), runs the estimator without the filter,
and writes ``DIR/vision_validation.json``: one bin per distance (1, 2, 3, 5, 7.5, 10, 15, 20,
25 m) with detection rates, absolute errors, yaw flips (errors > 10 deg) and accepted
wrong-grid detections (accepted corners more than 3 px from where the corners really are).
Each pose is estimated twice: cold (full-frame search, as at first sight) and tracked (the
crop path, seeded with the box of the corners as seen from a pose 5 % further away, as in
flight); errors are those of the tracked estimate. Also writes ``DIR/approach.png``, the
paper's validation figures: estimate vs truth along an approach, with and without the
moving-average filter, and ``DIR/vision_validation.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_landing.studies.vision import (
    CueRenderer,
    approach,
    approach_figure,
    validate,
    validation_markdown,
)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--poses", type=int, default=306)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--no-approach", action="store_true")
    args = parser.parse_args(argv)
    from drake_landing.common.settings import ConfigError
    try:
        renderer = CueRenderer(overrides=args.overrides)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    result = validate(renderer, args.poses, args.seed)
    (args.output / "vision_validation.json").write_text(json.dumps(result, indent=2) + "\n")
    table = validation_markdown(result)
    (args.output / "vision_validation.md").write_text(table)
    print(table)
    if not args.no_approach:
        approach_figure(approach(renderer)).savefig(args.output / "approach.png", dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
