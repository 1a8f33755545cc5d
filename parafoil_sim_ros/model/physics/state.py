"""Layout of the 13-element state vector (see equations_of_motion for its meaning)."""
import numpy as np

from .layout import Field, Layout

STATE = Layout(
    Field("p_cg_ned", 3, "m", "NED", "the c.g.'s position, the ground at down = 0"),
    Field("q_b2n", 4, "-", "FRD->NED", "attitude quaternion, scalar first"),
    Field("v_cg_frd", 3, "m/s", "FRD", "the c.g.'s velocity relative to the earth"),
    Field("omega_frd", 3, "rad/s", "FRD", "body rates"),
)
POSITION, QUATERNION, VELOCITY, OMEGA = (STATE[name] for name in STATE.names())
MOTION = STATE.span("v_cg_frd", "omega_frd")  # velocity and rates: zero at rest


def make_state(p_cg_ned, q_b2n, v_cg_frd, omega_frd):
    """Pack the four parts into one state vector, checking each part's size."""
    parts = {"p_cg_ned": p_cg_ned, "q_b2n": q_b2n, "v_cg_frd": v_cg_frd, "omega_frd": omega_frd}
    for name, value in parts.items():
        size = STATE.field(name).width
        if np.shape(value) != (size,):
            raise ValueError(f"{name} must have shape ({size},), got {np.shape(value)}")
    return np.concatenate([p_cg_ned, q_b2n, v_cg_frd, omega_frd]).astype(float)
