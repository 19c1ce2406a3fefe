"""Runners for the Monte-Carlo tests (top-level, so worker processes can unpickle them)."""

from drake_landing.sweeps.monte_carlo import simulate_one


def corrupt_second(index, config):
    """The real runner, with run 1's config broken so that it raises inside the worker."""
    if index == 1:
        config = {**config, "camera": {**config["camera"], "kind": "fisheye"}}
    return simulate_one(index, config)


def square_and_pid(x):
    """x squared and the worker's pid (which process ran it)."""
    import os
    return x * x, os.getpid()


def die_once(x, marker_dir):
    """Kills its own worker (SIGKILL, as the OOM killer would) on the first try at x == 2,
    leaving a marker so that the retry succeeds."""
    import os
    import pathlib
    import signal
    marker = pathlib.Path(marker_dir) / f"tried_{x}"
    if x == 2 and not marker.exists():
        marker.write_text("1")
        os.kill(os.getpid(), signal.SIGKILL)
    return x * x


def always_die_at(x, bad):
    """Kills its worker every time at x == bad."""
    import os
    import signal
    if x == bad:
        os.kill(os.getpid(), signal.SIGKILL)
    if x < 0:
        raise ValueError(f"negative {x}")
    return x * x


def killed_run_one(index, config):
    """The real runner, except that run 1 kills its worker every time it is tried."""
    import os
    import signal
    if index == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    return simulate_one(index, config)
