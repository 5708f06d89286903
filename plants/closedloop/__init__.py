"""Closed loop: the verified supervisor drives the vehicle simulations (docs/closed-loop.md).

>>> net, b = mission("auv-formation")
>>> net.name, b["vehicle"]
('auv-formation', 'auv-pair')
"""

from __future__ import annotations

import copy
from typing import Any

from tafsm.ir import Network

__all__ = ["MISSIONS", "mission"]

#: Missions with default bindings: name -> (model, bindings).
MISSIONS = ("vtxo", "auv-formation")


def mission(name: str) -> tuple[Network, dict[str, Any] | None]:
    """The model named ``name`` and its default bindings (None: the caller must give them).

    ``"auv-formation"`` is :func:`plants.closedloop.auv.auv_mission`; any other name is loaded
    by :func:`tafsm.loader.load_model` (built-in, UPPAAL ``.xml`` or Python file), with the
    VTXO bindings for ``vtxo``.
    """
    if name == "auv-formation":
        from .auv import AUV_BINDINGS, auv_mission

        return auv_mission(), copy.deepcopy(AUV_BINDINGS)
    from tafsm.loader import load_model

    net = load_model(name)
    if net.name == "vtxo":
        from .bindings import VTXO_BINDINGS

        return net, copy.deepcopy(VTXO_BINDINGS)
    return net, None
