"""The node's parameters as a table: each one either applies live, through exactly one effect, or says
why it is fixed (the brief's ROS convention), checked without starting a node."""
import inspect

from parafoil_sim_ros.core.commands import COMMAND_PARAMETERS
from parafoil_sim_ros.core.conditions import CONDITION_PARAMETERS
from parafoil_sim_ros.node.parameters import PARAMETERS
from parafoil_sim_ros.node.sim_node import NODE_PARAMETER_EFFECTS, ParafoilSimNode


def test_every_parameter_applies_live_through_one_effect_or_is_fixed_with_a_reason():
    run_side = set(COMMAND_PARAMETERS) | set(CONDITION_PARAMETERS)
    for parameter in PARAMETERS:
        effects = [parameter.name in NODE_PARAMETER_EFFECTS, parameter.name in run_side]
        if parameter.fixed_because:
            assert not any(effects), f"{parameter.name} is fixed but has a live effect"
        else:
            assert effects.count(True) == 1, f"{parameter.name} applies live but has {effects.count(True)} effects"
    assert set(NODE_PARAMETER_EFFECTS) <= {p.name for p in PARAMETERS}


def test_each_node_effect_is_a_method_that_takes_no_argument():
    for name, method in NODE_PARAMETER_EFFECTS.items():
        effect = getattr(ParafoilSimNode, method)
        assert list(inspect.signature(effect).parameters) == ["self"], (name, method)
