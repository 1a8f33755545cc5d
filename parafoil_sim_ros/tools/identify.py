"""``parafoil-identify CANOPY.yaml --payload-mass-kg M --out OUT.yaml [--from RUN.csv | --from BAG_DIR]``.

Estimates a canopy file's own aerodynamic coefficients by linear regression (seed 001, section 2:
beta = (X'X)^-1 X'y on the regressors of eq. 1), and writes each with its standard error.

Every canopy type's loads are linear in its coefficients (attached flow; the riser tilt, the
trailing-edge travel and the moment reference are geometry, not coefficients), so the regressors need
no second statement of the equations: the column of coefficient k at a sample is the model's own
loads (equations_of_motion.canopy_generalized_loads) with coefficient k at 1 and every other at 0,
and the data y are
- without --from, a virtual wind tunnel: the canopy alone held at its trim airspeed and driven through
  the paper's small forced oscillations (alpha = 6 deg + 2 deg sin wt, beta = 2 deg sin wt,
  phi = 2 deg sin wt at 1 Hz, and the same with one or both trailing edges pulled, as seed 001 ran its
  bent wings), plus a plunge (alpha without pitch rate) and a sway (beta without yaw rate) that
  separate the alpha_dot and beta_dot terms from q and r, which a pitch or yaw oscillation alone
  moves together (--motions paper leaves them out and shows it). The loads are the canopy's own, so
  this recovers the file's values: it checks what a set of manoeuvres can identify.
- with --from, a flight: the recorded states, differentiated in time, give each sample's
  acceleration a, and the canopy's generalized load is what the equations of motion need beyond
  every other load: M a - rhs_0, with rhs_0 the model's right-hand side with the canopy's coefficients
  at zero (gravity, payload drag, fluid and wind terms). Attached-flow samples only, in air without
  gusts (turbulence's rotational gusts are not recorded). Moving toggles are data: every canopy's
  toggles are rate-limited (controls.toggle_rate_limit_per_s), so the deflection is continuous and the
  centred derivative sees it as it acts. Each value is then checked against the flight's two halves
  fitted alone (checked_by_halves): one the halves do not reproduce is reported as not determined.
Each value comes with its standard error (independent residuals) and an error bound: the most the
fit's misfit could move it (Cauchy-Schwarz, |row of the pseudo-inverse| |residual|). A flight's
residuals are not independent (a quasi-steady glide, the model's own discretization), so the standard
error alone is overconfident; a value whose bound exceeds its size (and EXACT_FIT_BOUND) is reported
as not determined.
Rows are scaled to coefficients (forces by q S, moments by q S L). Columns the data never excite,
and groups the data cannot tell apart (a null direction of X), are reported as not identifiable, with
the combination that is, instead of a guess.
"""
import argparse
import math
import sys
from dataclasses import dataclass, fields

import numpy as np
import yaml

from ..common.cli import parse_own_args
from ..model import (DERIVATIVES, ROUND, CanopyFileError, TogglePositions, WindStep, aero_parameters, angle_rate_row,
                     body_to_canopy, canopy_angle_of_attack, canopy_generalized_loads, compiled, dcm_body_to_ned,
                     deflections, load_canopy, mass_parameters, moment_reference_from_cg, quaternion_from_euler,
                     stall_angle, state_derivative, step_inputs, system_mass_properties, trim_glide)

# Keys of an aerodynamics section that are geometry or switches, not coefficients of the loads (the
# loads are not linear in them: the brakes' incidence turns the angle the polar is read at).
NOT_COEFFICIENTS = {"form", "coefficient_source", "trailing_edge_deflection_full_rad",
                    "quarter_chord_ahead_of_centre_m", "riser_tilt_full_rad", "brake_incidence_full_rad"}
OSCILLATION_HZ = 1.0
AMPLITUDE_RAD = math.radians(2.0)
PERIODS = 3
SAMPLE_HZ = 100.0
# A group of columns whose smallest singular value (columns scaled to unit length) is below this
# fraction of the largest is a combination the data cannot split: its columns agree to about 0.1 %,
# so an error of 0.1 % in the loads (below any measurement's) moves the split arbitrarily. Seed 001's
# pitch and yaw oscillations alone leave alpha_dot and q at 9e-4, beta_dot and r at 1e-5.
COLLINEAR = 1e-3
# A coefficient whose unit direction projects by more than this onto the left-out directions (its
# estimate takes that share of what the data leave undetermined) is not
# identified alone (least_squares).
LEAK = 0.05
# An entry of a unit null direction below this is round-off of the near-collinear columns, not a
# member: pivoting on it would mix the other directions (seen with one LAPACK's 1e-8 entries).
PIVOT_FLOOR = 1e-3
STALL_MARGIN_RAD = math.radians(1.0)
# An error bound below this is the round-off of an exact fit (the virtual tunnel's loads are the
# model's own), which fixes a coefficient of zero as well as any other.
EXACT_FIT_BOUND = 1e-9
# The flight_log columns a flight's samples are made of.
FLIGHT_COLUMNS = ("north_m", "east_m", "up_m", "roll_rad", "pitch_rad", "yaw_rad", "vel_east_mps", "vel_north_mps",
                  "vel_up_mps", "p_radps", "q_radps", "r_radps", "wind_east_mps", "wind_north_mps", "wind_up_mps",
                  "rho_kgpm3", "toggle_left", "toggle_right", "landed")
LOAD_ROWS = 6  # rows of the design matrix a sample: [force; moment]
# A value is reported only if the flight's halves, fitted alone, give it within this fraction of each
# other (a choice of this project: on held-toggle flights the well-determined coefficients agree to
# about 1 %, the ones a quasi-steady glide does not fix differ by tens of percent or in sign).
HALVES_AGREE = 0.05


class IdentifyError(ValueError):
    """Data that cannot be used; the message says what is wrong."""


def coefficient_names(canopy):
    return [name for name, value in canopy.aerodynamics.model_dump().items()
            if name not in NOT_COEFFICIENTS and isinstance(value, (int, float)) and not isinstance(value, bool)]


@dataclass(frozen=True)
class Sample:
    """One instant of the canopy's motion, body FRD about the reference point r_canopy_m -> canopy."""

    r_canopy_m: np.ndarray
    v_air_frd_mps: np.ndarray
    omega_frd_radps: np.ndarray
    rho_kgpm3: float
    delta_s: float
    delta_a: float
    alpha_dot_radps: float
    beta_dot_radps: float


def sample_columns(samples):
    """The samples as one array per Sample field (n, ...), in the fields' order, as generalized_loads
    takes them: built once for all the loads a fit asks for."""
    return tuple(np.array([getattr(s, field.name) for s in samples], dtype=float) for field in fields(Sample))


def generalized_loads(aero, columns):
    """[force; moment] (n, 6) of the canopy at each sample (sample_columns), its angle-rate loads included."""
    return _generalized_loads(aero, *columns)


@compiled
def _generalized_loads(aero, r_canopy_m, v_air_frd_mps, omega_frd_radps, rho_kgpm3, delta_s, delta_a,
                       alpha_dot_radps, beta_dot_radps):
    """generalized_loads over the samples' columns, in one compiled loop: a design matrix asks for the
    loads of every sample once per coefficient (30,000 samples and 20 coefficients in a 5 min flight)."""
    loads = np.empty((len(rho_kgpm3), 6))
    for i in range(len(rho_kgpm3)):
        force, moment, g_alpha, g_beta, _, _, _ = canopy_generalized_loads(
            aero, r_canopy_m[i], v_air_frd_mps[i], omega_frd_radps[i], rho_kgpm3[i], delta_s[i], delta_a[i], 0.0)
        for k in range(3):
            loads[i, k] = force[k]
            loads[i, 3 + k] = moment[k]
        if g_alpha.size:
            for k in range(6):
                loads[i, k] += g_alpha[k] * alpha_dot_radps[i] + g_beta[k] * beta_dot_radps[i]
    return loads


def row_scale(aero, s):
    """Per-row weights (6,) that make the loads coefficients: 1/(q S), 1/(q S L)."""
    q_s = 0.5 * s.rho_kgpm3 * float(s.v_air_frd_mps @ s.v_air_frd_mps) * aero.area_m2
    if aero.form == ROUND:
        lengths = (aero.nominal_diameter_m,) * 3
    else:
        lengths = (aero.span_m, aero.chord_m, aero.span_m)
    return 1.0 / (q_s * np.array([1.0, 1.0, 1.0, *lengths]))


def design_matrix(aero, names, samples):
    """X (6 n, p): each column the loads with one coefficient at 1 and the others at 0, scaled; and the
    scales (n, 6)."""
    zero = aero._replace(**{name: 0.0 for name in names})
    scales = np.array([row_scale(aero, s) for s in samples])
    at_samples = sample_columns(samples)
    without = generalized_loads(zero, at_samples)
    columns = [((generalized_loads(zero._replace(**{name: 1.0}), at_samples) - without) * scales).ravel()
               for name in names]
    return np.column_stack(columns), scales


@dataclass
class Estimate:
    values: dict            # NAME -> estimate, for the coefficients the data identify one by one
    standard_errors: dict
    error_bounds: dict      # NAME -> the most the misfit could move the value (least_squares)
    combinations: dict      # "A + r B" -> (estimate, standard error, error bound, (coefficient per NAME)) of a group
    not_identifiable: dict  # NAME -> why
    residual_rms: float
    rows: int
    theta: dict             # NAME -> the fit's value of every excited coefficient, grouped ones included


def reduced_row_echelon(rows):
    """A basis of the row space of `rows` in reduced row echelon form: the null directions of the fit
    written so that each involves as few coefficients as it can (an SVD mixes equal singular values)."""
    matrix = np.array(rows, dtype=float)
    pivot_row = 0
    for column in range(matrix.shape[1]):
        if pivot_row == matrix.shape[0]:
            break
        best = pivot_row + int(np.argmax(np.abs(matrix[pivot_row:, column])))
        if abs(matrix[best, column]) < PIVOT_FLOOR:
            continue
        matrix[[pivot_row, best]] = matrix[[best, pivot_row]]
        matrix[pivot_row] /= matrix[pivot_row, column]
        for other in range(matrix.shape[0]):
            if other != pivot_row:
                matrix[other] -= matrix[other, column] * matrix[pivot_row]
        pivot_row += 1
    return matrix[:pivot_row]


def least_squares(x, y, names):
    """Estimate of y = x theta (module docstring). The fit is a truncated SVD of the columns scaled to
    unit length: directions below COLLINEAR are left out, so an inseparable group costs the others
    nothing; each such group is reported by the combination its first member stands for
    (first + sum_j (x_j . x_first / |x_first|^2) member_j, which the data do determine)."""
    not_identifiable, combinations = {}, {}
    norms = np.linalg.norm(x, axis=0)
    keep = [i for i in range(len(names)) if norms[i] > 1e-12 * max(norms.max(), 1e-300)]
    for i in sorted(set(range(len(names))) - set(keep)):
        not_identifiable[names[i]] = "not excited by these data (its regressor is zero throughout)"
    scaled = x[:, keep] / norms[keep]
    u, singular, vt = np.linalg.svd(scaled, full_matrices=False)
    kept = singular >= COLLINEAR * singular[0]
    coordinates = (u[:, kept].T @ y) / singular[kept]
    theta = (vt[kept].T @ coordinates) / norms[keep]
    residual = y - scaled @ (vt[kept].T @ coordinates)
    misfit = float(math.sqrt(residual @ residual))
    sigma2 = misfit ** 2 / max(len(y) - int(kept.sum()), 1)
    # (X'X)^+ in the coefficients' units: sigma2 times it is the covariance of independent residuals;
    # the square root of its diagonal is the norm of a row of the pseudo-inverse, so times the misfit
    # it bounds what any residual of that size moves the value by.
    unit_covariance = ((vt[kept].T / singular[kept] ** 2) @ vt[kept]) / np.outer(norms[keep], norms[keep])

    def spread(weights):
        """(standard error, error bound) of sum(weights * theta)."""
        share = max(float(weights @ unit_covariance @ weights), 0.0)
        return math.sqrt(sigma2 * share), misfit * math.sqrt(share)
    # A coefficient is identified alone only if the left-out directions hardly involve it: its
    # estimate moves by its share of them times their (unknown) size. A small share is not enough
    # when the coefficient's own column is weak (Cm_q in a quasi-steady glide): the left-out
    # directions' size as the whole fit gives it (their coordinates u'y / s) then moves it by more
    # than HALVES_AGREE of itself, though the halves, leaving out the same directions, agree.
    dropped = vt[~kept]
    grouped = {j for j in range(len(keep)) if np.linalg.norm(dropped[:, j]) > LEAK}
    left_out = dropped.T @ ((u[:, ~kept].T @ y) / singular[~kept]) / norms[keep]
    grouped |= {j for j in range(len(keep)) if abs(left_out[j]) > HALVES_AGREE * abs(theta[j])}
    for direction in reduced_row_echelon(dropped):
        group = [j for j in np.flatnonzero(np.abs(direction) > LEAK * np.abs(direction).max())]
        first = group[0]
        weights = np.zeros(len(keep))
        weights[first] = 1.0
        for j in group[1:]:
            weights[j] = float(scaled[:, j] @ scaled[:, first]) * norms[keep[j]] / norms[keep[first]]
        expression = names[keep[first]] + "".join(
            f" {'+' if weights[j] >= 0 else '-'} {abs(weights[j]):.6g} {names[keep[j]]}" for j in group[1:])
        combinations[expression] = (float(weights @ theta), *spread(weights),
                                    {names[keep[j]]: float(weights[j]) for j in group})
        for j in group:
            not_identifiable[names[keep[j]]] = (f"cannot be told apart from the others of {expression} in these "
                                                f"data: only that combination is identified")
        grouped.update(group)
    for j in sorted(grouped):
        not_identifiable.setdefault(names[keep[j]], "its estimate depends on the combinations these data leave "
                                                     "undetermined (see the others not identifiable)")
    values, errors, bounds = {}, {}, {}
    for j, k in enumerate(keep):
        if j in grouped:
            continue
        error, bound = spread(np.eye(len(keep))[j])
        if bound > max(abs(theta[j]), EXACT_FIT_BOUND):
            not_identifiable[names[k]] = (f"not determined: the misfit could move its value {theta[j]:.4g} by "
                                          f"{bound:.2g}, more than its size")
        else:
            values[names[k]], errors[names[k]], bounds[names[k]] = float(theta[j]), error, bound
    return Estimate(values, errors, bounds, combinations, not_identifiable, math.sqrt(sigma2), len(y),
                    {names[k]: float(theta[j]) for j, k in enumerate(keep)})


def checked_by_halves(x, y, names, estimate):
    """The estimate with each value that the flight's two halves, fitted on their own, do not
    reproduce moved to not_identifiable as not determined. The standard errors assume independent
    residuals, but a flight's are correlated (differencing, a quasi-steady glide that hardly moves
    some regressors), so a coefficient fixed only by them gets a confident, wrong value; an
    independent estimate from each half exposes it."""
    half = (len(y) // LOAD_ROWS // 2) * LOAD_ROWS
    halves = [least_squares(x[:half], y[:half], names), least_squares(x[half:], y[half:], names)]

    def disagreement(weights):
        """None if both halves give the value of sum(w * coefficient) within HALVES_AGREE of each
        other, else the two values."""
        found = [sum(w * fit.theta[name] for name, w in weights.items()) if weights.keys() <= fit.theta.keys()
                 else math.nan for fit in halves]
        if all(math.isfinite(v) for v in found) and abs(found[0] - found[1]) <= HALVES_AGREE * max(map(abs, found)):
            return None
        return found

    for name in list(estimate.values):
        if (found := disagreement({name: 1.0})) is not None:
            del estimate.values[name], estimate.standard_errors[name], estimate.error_bounds[name]
            estimate.not_identifiable[name] = (f"not determined: the flight's two halves give {found[0]:.4g} and "
                                               f"{found[1]:.4g} (a value these data do not fix)")
    for expression, (*_, weights) in list(estimate.combinations.items()):
        if (found := disagreement(weights)) is not None:
            del estimate.combinations[expression]
            estimate.not_identifiable[expression] = (f"not determined: the flight's two halves give {found[0]:.4g} "
                                                     f"and {found[1]:.4g}")
    return estimate


# -- the virtual wind tunnel ---------------------------------------------------------------------
def tunnel_samples(canopy, aero, airspeed_mps, motions="all", rho_kgpm3=1.225):
    """Samples of the forced oscillations (module docstring) about the moment reference point."""
    t = np.arange(0.0, PERIODS / OSCILLATION_HZ, 1.0 / SAMPLE_HZ)
    w = 2.0 * math.pi * OSCILLATION_HZ
    wave, wave_rate = AMPLITUDE_RAD * np.sin(w * t), AMPLITUDE_RAD * w * np.cos(w * t)
    six, eight = math.radians(6.0), math.radians(8.0)
    zero = np.zeros_like(t)
    # (alpha, alpha_dot, beta, beta_dot, p, q, r) per motion, canopy axes
    runs = {"pitch": (six + wave, wave_rate, zero, zero, zero, wave_rate, zero),
            "yaw": (eight + zero, zero, wave, wave_rate, zero, zero, -wave_rate)}
    roll_v = np.column_stack([np.full_like(t, math.cos(eight)), math.sin(eight) * np.sin(wave),
                              math.sin(eight) * np.cos(wave)])
    roll_alpha, roll_beta = np.arctan2(roll_v[:, 2], roll_v[:, 0]), np.arcsin(roll_v[:, 1])
    runs["roll"] = (roll_alpha, np.gradient(roll_alpha, t), roll_beta, np.gradient(roll_beta, t), wave_rate, zero, zero)
    if motions == "all":
        runs["plunge"] = (six + wave, wave_rate, zero, zero, zero, zero, zero)
        runs["sway"] = (eight + zero, zero, wave, wave_rate, zero, zero, zero)
    toggle_sets = [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)]
    # rotate about the moment reference, as the paper does: the canopy centre sits behind it
    r_canopy = -moment_reference_from_cg(aero, np.zeros(3)) if aero.form == DERIVATIVES else np.zeros(3)
    t_mu = body_to_canopy(aero.rigging_angle_rad)
    samples = []
    for left, right in toggle_sets:
        delta_s, delta_a = deflections(TogglePositions(left, right), canopy.controls.brake_mapping)
        for alpha, alpha_dot, beta, beta_dot, p, q, r in runs.values():
            for i in range(len(t)):
                v_c = airspeed_mps * np.array([math.cos(alpha[i]) * math.cos(beta[i]), math.sin(beta[i]),
                                               math.sin(alpha[i]) * math.cos(beta[i])])
                omega_c = np.array([p[i], q[i], r[i]])
                if aero.form == ROUND:  # its reference direction is its axis, body z: x_c -> z, z_c -> -x
                    v_body = np.array([-v_c[2], v_c[1], v_c[0]])
                    omega_body = np.array([-omega_c[2], omega_c[1], omega_c[0]])
                else:
                    v_body, omega_body = t_mu.T @ v_c, t_mu.T @ omega_c
                samples.append(Sample(r_canopy, v_body, omega_body, rho_kgpm3, delta_s, delta_a,
                                      float(alpha_dot[i]), float(beta_dot[i])))
    return samples


def identify_in_tunnel(canopy, payload_mass_kg, motions="all"):
    aero, props = aero_parameters(canopy), system_mass_properties(mass_parameters(canopy), payload_mass_kg)
    v_air, _ = trim_glide(aero, props, 1.225)
    names = coefficient_names(canopy)
    samples = tunnel_samples(canopy, aero, float(np.linalg.norm(v_air)), motions)
    x, scales = design_matrix(aero, names, samples)
    y = (generalized_loads(aero, sample_columns(samples)) * scales).ravel()
    described = ("forced oscillations at 1 Hz, 2 deg: pitch about 6 deg, yaw and roll at 8 deg"
                 + (", plunge and sway" if motions == "all" else "")
                 + ", each hands up, left, right and both toggles at 0.5"
                 + f"; trim airspeed {np.linalg.norm(v_air):.2f} m/s")
    return least_squares(x, y, names), described


# -- a recorded flight ---------------------------------------------------------------------------
def five_point_derivative(values, dt_s):
    """d/dt of a sampled series (n, k) at its interior points 2 .. n-3, fourth order."""
    return (-values[4:] + 8.0 * values[3:-1] - 8.0 * values[1:-3] + values[:-4]) / (12.0 * dt_s)


def flight_samples(canopy, payload_mass_kg, cols):
    """(samples, measured generalized loads) of a recorded flight's usable instants (module docstring)."""
    aero, props = aero_parameters(canopy), system_mass_properties(mass_parameters(canopy), payload_mass_kg)
    t = cols["t_s"]
    if len(t) < 20:
        raise IdentifyError(f"{len(t)} samples: a flight needs at least 20")
    dt = float(np.median(np.diff(t)))
    if not np.allclose(np.diff(t), dt, rtol=1e-3, atol=1e-6):
        raise IdentifyError("the samples are not evenly spaced in time")
    q_b2n = np.array([_q_b2n(r, p, y) for r, p, y in zip(cols["roll_rad"], cols["pitch_rad"], cols["yaw_rad"])])
    velocity_ned = np.column_stack([cols["vel_north_mps"], cols["vel_east_mps"], -cols["vel_up_mps"]])
    omega = np.column_stack([cols["p_radps"], -cols["q_radps"], -cols["r_radps"]])
    # the outputs report the jumper (core/frames.py); the equations are the c.g.'s: v = v_jumper - omega x r
    r_payload = props.r_payload_from_cg_m
    v_body = np.array([dcm_body_to_ned(q).T @ v for q, v in zip(q_b2n, velocity_ned)]) - np.cross(omega, r_payload)
    wind_ned = np.column_stack([cols["wind_north_mps"], cols["wind_east_mps"], -cols["wind_up_mps"]])
    accel = five_point_derivative(np.hstack([v_body, omega]), dt)
    wind_rate = five_point_derivative(wind_ned, dt)
    toggles = np.column_stack([cols["toggle_left"], cols["toggle_right"]])
    stall, phase = cols.get("stall_fraction"), cols.get("phase")
    finite = np.all(np.isfinite(np.column_stack([cols[name] for name in FLIGHT_COLUMNS])), axis=1)
    samples, loads, skipped = [], [], {"stalled": 0, "landed": 0, "not under canopy": 0, "not finite": 0}
    zero = aero._replace(**{name: 0.0 for name in coefficient_names(canopy)})
    for j in range(len(accel)):
        i = j + 2
        if not finite[max(i - 3, 0):i + 4].all():  # a damaged or hand-edited row: nothing to difference
            skipped["not finite"] += 1
            continue
        if cols["landed"][max(i - 2, 0):i + 3].max() > 0:
            skipped["landed"] += 1
            continue
        if phase is not None and any(p != "flying" for p in phase[i - 2:i + 3]):  # freefall, opening (jump.py)
            skipped["not under canopy"] += 1
            continue
        # A row's toggles are those of the step into it (held over that step); the centred derivative
        # at the row spans that step and the next, so the deflection acting at its instant is their mean.
        left, right = 0.5 * (toggles[i] + toggles[i + 1])
        delta_s, delta_a = deflections(TogglePositions(left, right), canopy.controls.brake_mapping)
        c_b2n = dcm_body_to_ned(q_b2n[i])
        v_air = v_body[i] - c_b2n.T @ wind_ned[i]
        if _stalled(canopy, aero, stall, i, v_air, delta_s):
            skipped["stalled"] += 1
            continue
        jumper_ned = np.array([cols["north_m"][i], cols["east_m"][i], -cols["up_m"][i]])
        x = np.concatenate([jumper_ned - c_b2n @ r_payload, q_b2n[i], v_body[i], omega[i]])
        rho = float(cols["rho_kgpm3"][i])
        wind = WindStep(np.zeros(3), 0.0, 0.0, wind_ned[i].copy(), wind_rate[j].copy(), np.zeros(3))
        inputs = step_inputs(props, rho, wind, delta_s, delta_a)
        mass_matrix = np.linalg.inv(inputs.mass_matrix_inverse)
        accel_without_canopy = state_derivative(x, 0.0, props, zero, inputs)[7:13]
        # the angle rates of a derivative canopy, from the measured acceleration
        _, _, _, _, n_alpha, n_beta, r_ref = canopy_generalized_loads(
            zero, props.r_canopy_from_cg_m, v_air, omega[i], rho, delta_s, delta_a, 0.0)
        alpha_dot = beta_dot = 0.0
        if n_alpha.size:
            g_w = np.cross(omega[i], c_b2n.T @ wind_ned[i]) - c_b2n.T @ wind_rate[j]
            alpha_dot = float(angle_rate_row(n_alpha, r_ref) @ accel[j] + n_alpha @ g_w)
            beta_dot = float(angle_rate_row(n_beta, r_ref) @ accel[j] + n_beta @ g_w)
        samples.append(Sample(props.r_canopy_from_cg_m, v_air, omega[i], rho, delta_s, delta_a, alpha_dot, beta_dot))
        loads.append(mass_matrix @ (accel[j] - accel_without_canopy))
    if len(samples) < 10:
        raise IdentifyError(f"only {len(samples)} usable samples (skipped: {skipped})")
    return samples, loads, skipped


def _q_b2n(roll, pitch, yaw):
    from ..core.frames import q_b2n_from_flu_enu
    return q_b2n_from_flu_enu(quaternion_from_euler(roll, pitch, yaw))


def _stalled(canopy, aero, stall_fraction, i, v_air, delta_s):
    """Whether sample i is outside the attached flow the regression models."""
    if canopy.stall is None:
        return False
    if stall_fraction is not None:
        return stall_fraction[i] > 0.0
    alpha_c = canopy_angle_of_attack(aero, math.atan2(v_air[2], v_air[0]), delta_s)
    limit = (stall_angle(canopy.stall.alpha_stall_rad, canopy.stall.alpha_stall_drop_full_brake_rad, delta_s)
             - canopy.stall.reattachment_hysteresis_rad - STALL_MARGIN_RAD)
    return alpha_c > limit


def identify_in_flight(canopy, payload_mass_kg, cols, source):
    aero = aero_parameters(canopy)
    names = coefficient_names(canopy)
    samples, loads, skipped = flight_samples(canopy, payload_mass_kg, cols)
    x, scales = design_matrix(aero, names, samples)
    y = np.concatenate([load * w for load, w in zip(loads, scales)])
    described = (f"flight {source}: {len(samples)} samples of attached flow "
                 f"(skipped {', '.join(f'{n} {k}' for k, n in skipped.items())}), each value checked against "
                 "the two halves' own")
    return checked_by_halves(x, y, names, least_squares(x, y, names)), described


def read_flight(source):
    """flight_log columns of a runner CSV or a recorded bag directory."""
    from pathlib import Path

    path = Path(source)
    if path.is_dir():
        from ..bags.bag_reading import setup_of
        from ..bags.plot import bag_columns
        from ..bags.recorded_setup import recorded_scenario
        if recorded_scenario(setup_of(path)).turbulence:
            raise IdentifyError(f"{source}: the run flew in turbulence, whose gust loads a recording does not "
                                "hold: identify needs a run without it")
        return bag_columns(path)
    from ..core.flight_log import read_csv
    try:
        cols = read_csv(path)
    except (OSError, ValueError) as error:
        raise IdentifyError(f"{source}: cannot read the flight: {error}") from None
    missing = [name for name in ("t_s", *FLIGHT_COLUMNS) if name not in cols]
    if missing:
        raise IdentifyError(f"{source}: not a parafoil-sim-run CSV (no column {missing[0]})")
    return cols


def report(canopy, estimate, described):
    file_values = canopy.aerodynamics.model_dump()
    return {
        "canopy": canopy.name,
        "data": described,
        "rows": estimate.rows,
        "residual_rms": estimate.residual_rms,
        "derivatives": {name: {"value": value, "standard_error": estimate.standard_errors[name],
                               "error_bound": estimate.error_bounds[name],
                               "canopy_file_value": float(file_values[name])}
                        for name, value in estimate.values.items()},
        "combinations": {expression: {"value": value, "standard_error": error, "error_bound": bound,
                                      "canopy_file_value": float(sum(w * file_values[n] for n, w in weights.items()))}
                         for expression, (value, error, bound, weights) in estimate.combinations.items()},
        "not_identifiable": estimate.not_identifiable,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(prog="parafoil-identify", description=__doc__.split("\n\n")[0])
    parser.add_argument("canopy", help="canopy YAML file whose coefficients to estimate")
    parser.add_argument("--payload-mass-kg", type=float, required=True)
    parser.add_argument("--out", required=True, help="YAML file to write the estimates to")
    parser.add_argument("--from", dest="source", help="a parafoil-sim-run CSV or a recorded bag directory")
    parser.add_argument("--motions", choices=("all", "paper"), default="all",
                        help="forced oscillations: the paper's three, or with plunge and sway (default)")
    args = parse_own_args(parser, argv)
    try:
        canopy = load_canopy(args.canopy)
        if not (math.isfinite(args.payload_mass_kg) and 0.0 < args.payload_mass_kg):
            raise IdentifyError(f"--payload-mass-kg must be a finite number > 0, got {args.payload_mass_kg}")
        if args.source is None:
            estimate, described = identify_in_tunnel(canopy, args.payload_mass_kg, args.motions)
        else:
            estimate, described = identify_in_flight(canopy, args.payload_mass_kg, read_flight(args.source),
                                                     args.source)
    except (CanopyFileError, IdentifyError, RuntimeError, ValueError, OSError) as error:
        print(f"parafoil-identify: {error}", file=sys.stderr)
        return 2
    try:
        with open(args.out, "w") as stream:
            yaml.safe_dump(report(canopy, estimate, described), stream, sort_keys=False)
    except OSError as error:
        print(f"parafoil-identify: cannot write {args.out}: {error.strerror}", file=sys.stderr)
        return 2
    print(f"parafoil-identify: {len(estimate.values)} coefficients of {canopy.name} from {described}; "
          f"{len(estimate.not_identifiable)} not identifiable; written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
