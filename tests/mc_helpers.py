"""Runners for the Monte-Carlo tests (top-level, so worker processes can unpickle them)."""

from drake_landing.monte_carlo import simulate_one


def corrupt_second(index, config):
    """The real runner, with run 1's config broken so that it raises inside the worker."""
    if index == 1:
        config = {**config, "camera": {**config["camera"], "kind": "fisheye"}}
    return simulate_one(index, config)
