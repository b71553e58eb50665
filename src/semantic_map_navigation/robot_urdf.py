"""A simple URDF of a robot profile, for robot_state_publisher and rviz: a cylinder of the base's
radius, a head that pans and tilts with the profile's joints and limits, the camera and its optical
frame, all with the profile's frame names and link offsets, so that the TF tree robot_state_publisher
makes from /joint_states is the one the package's nodes look frames up in."""
from xml.sax.saxutils import quoteattr

from scipy.spatial.transform import Rotation

from .robot_profile import OPTICAL_IN_CAMERA

BODY_HEIGHT = 0.9  # m of the drawn base column; only for the look of it


def _origin(xyz, rpy=(0.0, 0.0, 0.0)):
    return (f'<origin xyz="{xyz[0]:.6g} {xyz[1]:.6g} {xyz[2]:.6g}" '
            f'rpy="{rpy[0]:.9g} {rpy[1]:.9g} {rpy[2]:.9g}"/>')


def _link(name, geometry=None, colour=None, origin=None):
    if geometry is None:
        return f"  <link name={quoteattr(name)}/>"
    material = f'<material name={quoteattr(name + "_colour")}><color rgba="{colour}"/></material>'
    return (f"  <link name={quoteattr(name)}>\n    <visual>{origin or ''}<geometry>{geometry}</geometry>{material}"
            f"</visual>\n  </link>")


def _joint(name, kind, parent, child, origin, axis=None, limits=None, velocity=None):
    extra = ""
    if axis is not None:
        extra += f'<axis xyz="{axis}"/>'
    if limits is not None:
        extra += f'<limit lower="{limits[0]:.6g}" upper="{limits[1]:.6g}" effort="10" velocity="{velocity:.6g}"/>'
    return (f"  <joint name={quoteattr(name)} type={quoteattr(kind)}><parent link={quoteattr(parent)}/>"
            f"<child link={quoteattr(child)}/>{origin}{extra}</joint>")


def urdf(profile):
    f, links = profile.frames, profile.links
    optical_rpy = Rotation.from_quat(OPTICAL_IN_CAMERA.orientation).as_euler("xyz")
    body = f'<cylinder radius="{profile.base_radius:.6g}" length="{BODY_HEIGHT}"/>'
    parts = [
        f'<?xml version="1.0"?>\n<robot name={quoteattr(profile.name)}>',
        _link(f["base"]),
        _link(f["base_link"], body, "0.55 0.57 0.6 1", _origin((0.0, 0.0, BODY_HEIGHT / 2.0))),
        _link(f["head_pan"], '<box size="0.12 0.25 0.08"/>', "0.3 0.3 0.32 1"),
        _link(f["head_tilt"], '<box size="0.16 0.3 0.1"/>', "0.25 0.25 0.28 1"),
        _link(f["camera"], '<box size="0.06 0.28 0.04"/>', "0.1 0.1 0.1 1"),
        _link(f["optical"]),
        _joint(f"{f['base_link']}_joint", "fixed", f["base"], f["base_link"], _origin(links["base_link"])),
        _joint(profile.pan.joint, "revolute", f["base_link"], f["head_pan"], _origin(links["head_pan"]),
               "0 0 1", profile.pan.limits, profile.pan.max_velocity),
        _joint(profile.tilt.joint, "revolute", f["head_pan"], f["head_tilt"], _origin(links["head_tilt"]),
               "0 1 0", profile.tilt.limits, profile.tilt.max_velocity),
        _joint(f"{f['camera']}_joint", "fixed", f["head_tilt"], f["camera"], _origin(links["camera"])),
        _joint(f"{f['optical']}_joint", "fixed", f["camera"], f["optical"], _origin((0.0, 0.0, 0.0), optical_rpy)),
        "</robot>",
    ]
    return "\n".join(parts) + "\n"
