"""Layout of the 13-element state vector (see equations_of_motion for its meaning)."""
import numpy as np

POSITION = slice(0, 3)     # p_cg_ned [m]
QUATERNION = slice(3, 7)   # q_b2n [-], scalar first
VELOCITY = slice(7, 10)    # v_cg_frd [m/s], relative to the earth
OMEGA = slice(10, 13)      # omega_frd [rad/s]


def make_state(p_cg_ned, q_b2n, v_cg_frd, omega_frd):
    """Pack the four parts into one state vector, checking each part's size."""
    parts = {"p_cg_ned": (p_cg_ned, 3), "q_b2n": (q_b2n, 4), "v_cg_frd": (v_cg_frd, 3),
             "omega_frd": (omega_frd, 3)}
    for name, (value, size) in parts.items():
        if np.shape(value) != (size,):
            raise ValueError(f"{name} must have shape ({size},), got {np.shape(value)}")
    return np.concatenate([p_cg_ned, q_b2n, v_cg_frd, omega_frd]).astype(float)
