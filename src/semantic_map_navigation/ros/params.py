"""Node parameters read with their checks (semantic_map_navigation.arguments): a missing required
parameter or a bad value stops the node with one line naming the parameter, never a traceback or
a silent default."""
import rospy

from ..arguments import param


class ParameterError(ValueError):
    pass


def required(name, check=None):
    """The value of ~name (or any name rospy resolves); ParameterError when it is not set."""
    if not rospy.has_param(name):
        raise ParameterError(f"parameter {rospy.resolve_name(name)} is not set (it is required)")
    value = rospy.get_param(name)
    return checked(name, value, check)


def optional(name, default, check=None):
    """The value of ~name, or `default` when it is not set, checked either way."""
    return checked(name, rospy.get_param(name, default), check)


def if_set(name, check=None):
    """The checked value of ~name, or None when it is not set (a preset then gives the value)."""
    return checked(name, rospy.get_param(name), check) if rospy.has_param(name) else None


def checked(name, value, check):
    if check is None:
        return value
    try:
        return param(rospy.resolve_name(name), value, check)
    except ValueError as error:
        raise ParameterError(str(error)) from None
