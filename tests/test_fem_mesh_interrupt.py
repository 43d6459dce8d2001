"""Ctrl-C while gmsh meshes stops the run (a new user's finding, H29-6).

gmsh calls flexdyn's size callback for every point it samples; Ctrl-C arrives in Python there, and what the
callback raises gmsh prints and ignores: the mesh went on with one wrong size, was returned as if whole, and
`flexdyn report --out` published a report whose FE numbers differed from an uninterrupted run's (FE f1 109.88 vs
109.87 Hz), exit 0. The reference here is the rule: an interrupt during meshing raises KeyboardInterrupt from
fem.mesh (never a mesh), and the next mesh is the uninterrupted one, node for node.
"""

from __future__ import annotations

import importlib
import signal

import numpy as np
import pytest

import flexdyn as fd

fem_mesh = importlib.import_module("flexdyn.fem.mesh")  # the module (flexdyn.fem.mesh is also the function)


@pytest.mark.parametrize("how", ["SIGINT", "KeyboardInterrupt"])
def test_ctrl_c_inside_the_size_callback_interrupts_the_mesh(monkeypatch, how):
    # SIGINT: Ctrl-C from a terminal (Python's default handler, set here: a suite started in the background
    # inherits SIGINT ignored); KeyboardInterrupt: what a handler of the caller's own may raise in the callback
    mech = fd.load_example("single-hinge-lever")
    whole = fd.fem.mesh(mech, elements_across_neck=2)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    calls = [0]
    bisect_right = fem_mesh.bisect.bisect_right

    def interrupted_at_the_200th(xs, x):  # the callback's own lookup: Ctrl-C lands inside it
        calls[0] += 1
        if calls[0] == 200:
            if how == "SIGINT":
                signal.raise_signal(signal.SIGINT)
            else:
                raise KeyboardInterrupt
        return bisect_right(xs, x)

    monkeypatch.setattr(fem_mesh.bisect, "bisect_right", interrupted_at_the_200th)
    try:
        with pytest.raises(KeyboardInterrupt):
            fd.fem.mesh(mech, elements_across_neck=2)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
    finally:
        signal.signal(signal.SIGINT, previous)
    assert calls[0] in (200, 201)  # after the interrupt the callback no longer looks sizes up
    monkeypatch.undo()
    again = fd.fem.mesh(mech, elements_across_neck=2)  # gmsh was finalised: the next session is a clean one
    assert again.nodes.shape == whole.nodes.shape and np.array_equal(again.cells, whole.cells)
