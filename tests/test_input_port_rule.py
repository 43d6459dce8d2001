"""One rule for the port a load case loads when none is named (a new user's finding, H28-11): an actuator's port,
else the port named "input", else the first.

`flexdyn analyze` (prb.static) loaded the port named "input", else the first, while `flexdyn compare` loaded the
actuator's port first, so the two commands' "statics" of one file were of different load cases. The reference
is the rule itself, applied to a lever whose first port is its tip and whose stack pushes at another port.
"""

import flexdyn as fd
from flexdyn.compare.statics import input_port
from flexdyn.design.outputs import evaluate

# a lever on one circular notch, its first port at the tip, a stack pushing at 'drive'
LEVER = """
name = "lever with a stack"
length_unit = "mm"
material = "AISI 1045"
[plate]
thickness = "5 mm"
[[body]]
name = "ground"
fixed = true
outline = [[-12, -8], [-1.5, -8], [-1.5, 8], [-12, 8]]
[[body]]
name = "arm"
outline = [[1.5, -2.5], [30, -2.5], [30, 2.5], [1.5, 2.5]]
[[hinge]]
name = "flexure"
between = ["ground", "arm"]
at = [0, 0]
profile = { type = "circular", R = "1.5 mm", t = "0.5 mm" }
[[port]]
name = "tip"
body = "arm"
at = [30, 0]
direction = [0, 1]
[[port]]
name = "drive"
body = "arm"
at = [5, 2.5]
direction = [0, 1]
[[actuator]]
name = "stack"
port = "drive"
stiffness = "20 N/um"
"""


def test_every_layer_loads_the_actuators_port_when_none_is_named():
    mech = fd.mechanism.loads(LEVER, source="lever.toml")
    assert [p.name for p in mech.ports] == ["tip", "drive"] and mech.actuators[0].port == "drive"
    assert mech.input_port() == "drive" == input_port(mech, ("tip", "drive"))
    model = fd.prb.build(mech)
    assert fd.prb.static(model).load["port"] == "drive"
    assert fd.prb.analyze(mech).static.load["port"] == "drive"
    fe = fd.fem.static(fd.fem.build(mech, fd.fem.mesh(mech, elements_across_neck=2)))
    assert fe.load["port"] == "drive"
    # the design loop's max_stress is the same load case's: the pin model's largest hinge stress for 1 N at drive
    assert evaluate(mech, ["max_stress"])["max_stress"] == max(fd.prb.static(model).hinge_stresses.values())


def test_without_an_actuator_the_port_named_input_else_the_first():
    lever = fd.load_example("lever-1-3")
    assert lever.input_port() == "input" and lever.input_port(["output", "input"]) == "input"
    assert lever.input_port(["output", "tip"]) == "output" and lever.input_port([]) is None


def test_the_analysis_summary_counts_in_the_singular_when_there_is_one():
    # a new user saw "1 modes" in the PRBAnalysis repr (H28-9); the single-hinge lever has one mode, five assumptions
    analysis = fd.prb.analyze(fd.load_example("single-hinge-lever"))
    assert (len(analysis.modes.frequencies), len(analysis.assumptions)) == (1, 5)
    assert ": 1 DOF, 1 mode from " in repr(analysis) and repr(analysis).endswith(", 5 assumptions>")
