"""Shared control: the myoelectric interface (EMG -> 2-bit code) and the Fig. 6 state machine.

``params`` is pure Python (the ``[emg]`` and ``[control]`` configuration sections); ``emg`` and
``state`` wrap the C++ core and import the compiled extension on first use.
"""
from __future__ import annotations

from typing import Any

from .params import ControlParams, EmgParams

__all__ = ["EmgParams", "ControlParams", "EmgDecoder", "StateMachine", "State", "Event", "Action",
           "Transition"]

_LAZY = {"EmgDecoder": "emg", "StateMachine": "state", "State": "state", "Event": "state",
         "Action": "state", "Transition": "state"}


def __getattr__(name: str) -> Any:
    mod = _LAZY.get(name)
    if mod is None:
        raise AttributeError(f"module 'cvs_embedded.control' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"{__name__}.{mod}"), name)
