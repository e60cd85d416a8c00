"""Rig JSON files compared without their one timing."""

import json


def untimed(d):
    """The rig JSON without the seconds the first pass took (a timing)."""
    d["morphology"].pop("first_pass_seconds", None)
    return d


def read_untimed(path):
    """The rig JSON file at `path`, parsed, without its timing."""
    with open(path) as f:
        return untimed(json.load(f))
