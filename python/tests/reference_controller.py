"""An independent re-implementation of the stability controller's sampled arithmetic
(docs/controller.md): the bicycle-model reference yaw rate, the sliding surface, the
SMC, PID and LQR yaw-moment demands, the allocation to the side opposite the burst
wheel, the brake limit, the wheel-speed detector's ratio, the two-threshold ABS with its
refinements (repeated release, stepped reapply, the step's low-speed scaling), the
continuous slip limiter and the brake actuator's first-order lag.

It reads, at each controller sample t_k = k Ts, the measured quantities the simulator
records in its timeseries row at t_k (r, vx, vy, delta, the loads and rolling radii,
the wheel speeds and slips) and the scenario's parameters, and returns what the
controller should have computed there. Written from the model's description, not from
the C++ controller.

The LQR's model is at the measurement's speed estimate (the mean of omega_i R0_i of the
second and third fastest wheels), but at least the slip speed floor v_eps: its gains are
computed at that speed and kept until it has moved by more than 1 m/s, and the steady
lateral velocity vy_ss is taken at the current one. Its Riccati equation is solved to rounding (scipy, then Newton steps).

The actuated control torque with a lag is a state: `applied` gives the brake torque at
every row of a run from the exact solution of the lag's linear equation under the held
commands (the simulator integrates it, so the two agree to its integration error).

`mutation` names one deliberate error, for the tests that check the comparison can
fail: see MUTATIONS.
"""
import math

import numpy as np

WHEELS = ["fl", "fr", "rl", "rr"]
LEFT = {"fl", "rl"}

MUTATIONS = (
    "understeer_sign",      # K = m/L^2 (Lf/Cf - Lr/Cr): the understeer factor's sign flipped
    "no_friction_bound",    # r_d not limited to 0.85 mu0 g / v
    "no_rd_dot",            # the equivalent control without Iz dr_d/dt
    "mhat_sign",            # dM = ... + Mhat
    "boundary_layer_x2",    # Phi doubled on this side
    "wrong_side",           # the burst side braked instead of the opposite one
    "weights_swapped",      # w_f and w_r exchanged
    "no_cos_delta",         # the front lever arm without cos(delta)
    "nominal_radius",       # the torques from the nominal radii R0, not the current ones
    "E_excludes_current",   # E_k = sum of e_j Ts over j < k
    "abs_no_hysteresis",    # the ABS releases above slip_high and reapplies at once below it
    "detector_no_yaw_term", # the detector compares wheel speeds without the r (y_j - y_i) term
    # the LQR
    "lqr_gain_1pct",        # the gains K 1% larger
    "lqr_vy_ss_sign",       # the steady lateral velocity's sign flipped
    "lqr_euler",            # the model discretised by Euler's method instead of the ZOH
    "lqr_recompute_late",   # the gains' speed taken one sample late (the previous estimate)
    "lqr_speed_vx",         # the gains at vx rather than the wheel-speed estimate
    # the ABS's refinements
    "abs_no_repeat",        # abs_release_repeat ignored
    "abs_step_1pct",        # the reapply step 1% larger
    "abs_no_speed_scaling", # abs_reapply_speed_mps ignored
    "abs_previous_slip",    # the ABS reads the previous sample's slip
    # the slip limiter
    "limiter_band_1pct",    # the band 0.202 limit instead of 0.2 limit
    "limiter_control_only", # the driver's torque not limited
    "limiter_previous_slip",# the limiter reads the slip of the previous row
    "limiter_before_clamp", # the limiter scales driver + control before the T_max clamp
    # the actuator lag
    "lag_tau_1pct",         # the time constant 1% longer
    "lag_previous_command", # the lag follows the previous sample's command
    "lag_none",             # the command applied at once
)


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


class Params:
    """The scenario's parameters the controller may use (nominal car, gains)."""

    def __init__(self, sc):
        v, tf, tr, c = sc["vehicle"], sc["tyre"]["front"], sc["tyre"]["rear"], sc["controller"]
        for t in (tf, tr):
            assert t["model"] == "brush", "the reference controller knows brush tyres only"
        self.m = v["mass_kg"]
        self.Iz = v["yaw_inertia_kgm2"]
        self.Lf = v["cg_to_front_axle_m"]
        self.Lr = v["cg_to_rear_axle_m"]
        self.L = self.Lf + self.Lr
        self.Tf = v["track_front_m"]
        self.Tr = v["track_rear_m"]
        self.g = v["gravity_mps2"]
        self.Tmax = v["brake_torque_max_Nm"]
        # nominal axle cornering stiffnesses: two tyres of C_alpha = 2 kty a0^2
        self.Cf = 2.0 * (2.0 * tf["tread_stiffness_y_Npm2"] * tf["half_contact_length_m"] ** 2)
        self.Cr = 2.0 * (2.0 * tr["tread_stiffness_y_Npm2"] * tr["half_contact_length_m"] ** 2)
        self.mu0 = tf["friction"]  # the front tyre's own friction, never the road's factor
        self.R0 = {"fl": tf["rolling_radius_m"], "fr": tf["rolling_radius_m"],
                   "rl": tr["rolling_radius_m"], "rr": tr["rolling_radius_m"]}
        self.y = {"fl": self.Tf / 2, "fr": -self.Tf / 2, "rl": self.Tr / 2, "rr": -self.Tr / 2}
        self.x = {"fl": self.Lf, "fr": self.Lf, "rl": -self.Lr, "rr": -self.Lr}
        self.v_eps = sc["numerics"]["slip_speed_floor_mps"]
        self.Ts = c["sample_time_s"]
        self.type = c["type"]
        self.k = c.get("gain_k")
        self.Phi = c.get("boundary_layer")
        self.lam = c.get("lambda")
        self.kp, self.ki, self.kd = c.get("pid_kp_Nms"), c.get("pid_ki_Nm"), c.get("pid_kd_Nms2")
        self.lqr_q = (c.get("lqr_q_lateral_velocity"), c.get("lqr_q_yaw_rate"),
                      c.get("lqr_q_integral"))
        self.lqr_r = c.get("lqr_r_moment")
        self.allocation = c["allocation"]
        self.detection = c["detection"]
        self.detect_delay = c["detect_delay_s"]
        self.detect_threshold = c.get("detect_threshold")
        self.detect_samples = c.get("detect_samples")
        self.abs = c["abs"]
        self.abs_high, self.abs_low = c.get("abs_slip_high"), c.get("abs_slip_low")
        self.abs_release = c.get("abs_release_factor")
        self.abs_repeat = c.get("abs_release_repeat", False)
        self.abs_step = c.get("abs_reapply_step", 1.0)
        self.abs_step_speed = c.get("abs_reapply_speed_mps", 0.0)
        self.slip_limit = c["slip_limit"]
        self.tau = c["actuator_time_constant_s"]
        b = sc["blowout"]
        self.burst = b["wheel"].lower()
        self.t0 = b["onset_s"]
        br = sc["driver"]["brake"]
        self.brake = (br["start_s"], br["ramp_s"], br["front_Nm"], br["rear_Nm"])

    def understeer(self, mutation=None):
        if mutation == "understeer_sign":
            return self.m / self.L ** 2 * (self.Lf / self.Cf - self.Lr / self.Cr)
        return self.m / self.L ** 2 * (self.Lr / self.Cf - self.Lf / self.Cr)

    def driver_torque(self, w, t):
        start, ramp, front, rear = self.brake
        full = front if w in ("fl", "fr") else rear
        if ramp <= 0.0:
            return full if t >= start else 0.0
        return full * clamp((t - start) / ramp, 0.0, 1.0)

    def limiter(self, sx, mutation=None):
        """The continuous slip limiter's factor on a wheel's brake torque (1 when off)."""
        if self.slip_limit <= 0.0:
            return 1.0
        band = (0.202 if mutation == "limiter_band_1pct" else 0.2) * self.slip_limit
        return clamp((self.slip_limit - sx) / band, 0.0, 1.0)


def detector_q(p, row, mutation=None):
    """The wheel-speed detector's ratios q_i at one sample, and their denominators (the
    fastest other wheel moved to wheel i's track: the car's speed as the detector sees
    it), as dicts wheel -> value."""
    r = 0.0 if mutation == "detector_no_yaw_term" else row["r_radps"]
    q, speed = {}, {}
    for i in WHEELS:
        speed[i] = max(row["omega_" + j + "_radps"] * p.R0[j] + r * (p.y[j] - p.y[i])
                       for j in WHEELS if j != i)
        q[i] = row["omega_" + i + "_radps"] * p.R0[i] / speed[i]
    return q, speed


def speed_estimate(p, row):
    """The measurement's speed from the wheel speeds: the mean of omega_i R0_i of the
    second and third fastest wheels."""
    s = sorted(row["omega_" + w + "_radps"] * p.R0[w] for w in WHEELS)
    return 0.5 * (s[1] + s[2])


def lqr_gains(p, v, mutation=None):
    """The discrete LQR's gains (K_vy, K_e, K_E) on the nominal linear bicycle model at
    the speed v: states (vy - vy_ss, e, E), input the yaw moment, sampled over Ts with a
    zero-order hold, cost sum(q_vy x1^2 + q_r x2^2 + q_E x3^2 + r_M M^2)."""
    import scipy.linalg

    m, Iz, Lf, Lr, Cf, Cr = p.m, p.Iz, p.Lf, p.Lr, p.Cf, p.Cr
    a_vy, a_r = (Cf + Cr) / (m * v), (Lf * Cf - Lr * Cr) / (m * v) + v
    b_vy, b_r = (Lf * Cf - Lr * Cr) / (Iz * v), (Lf ** 2 * Cf + Lr ** 2 * Cr) / (Iz * v)
    A = np.array([[-a_vy, -a_r, 0.0],
                  [-b_vy, -b_r, 0.0],
                  [0.0, 1.0, 0.0]])
    B = np.array([[0.0], [1.0 / Iz], [0.0]])
    if mutation == "lqr_euler":
        Ad, Bd = np.eye(3) + A * p.Ts, B * p.Ts
    else:
        # ZOH: exp([[A, B], [0, 0]] Ts) = [[Ad, Bd], [0, I]]
        aug = np.zeros((4, 4))
        aug[:3, :3], aug[:3, 3:] = A, B
        e = scipy.linalg.expm(aug * p.Ts)
        Ad, Bd = e[:3, :3], e[:3, 3:]
    Q, R = np.diag(p.lqr_q), np.array([[p.lqr_r]])
    # the discrete algebraic Riccati equation: scipy's Schur method, whose answer is off
    # by up to 1e-10 at some speeds, then two Newton (Hewer) steps, each a Lyapunov
    # equation for the closed loop, which take it to rounding
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    for _ in range(2):
        Acl = Ad - Bd @ K
        P = scipy.linalg.solve_discrete_lyapunov(Acl.T, Q + K.T @ R @ K)
        K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    K = K[0]
    return K * (1.01 if mutation == "lqr_gain_1pct" else 1.0)


def wheel_heading_speed(p, row, w):
    """u: the wheel centre's speed along the wheel's heading."""
    d = row["delta_rad"] if w in ("fl", "fr") else 0.0
    vxi = row["vx_mps"] - row["r_radps"] * p.y[w]
    vyi = row["vy_mps"] + row["r_radps"] * p.x[w]
    return vxi * math.cos(d) + vyi * math.sin(d)


def reference(ts, sc, mutation=None):
    """What the controller computes at each sample. Returns a dict of arrays over the
    samples k (the rows whose time is k Ts): t, active, r_ref, s, dM, Tctrl_<w>, Tb_<w>,
    abs_<w>, with wheel-speed detection q_max and detected, and for the LQR the speed
    of the gains in use (lqr_v, nan before the first gains)."""
    assert mutation is None or mutation in MUTATIONS, mutation
    p = Params(sc)
    Ts = p.Ts
    t = ts["t_s"]
    rows = [k for k in range(len(t)) if abs(t[k] - round(t[k] / Ts) * Ts) < 1e-9]
    K = p.understeer(mutation)
    Phi = p.Phi * (2.0 if mutation == "boundary_layer_x2" else 1.0) if p.Phi else None
    out = {n: np.zeros(len(rows)) for n in
           ["t", "active", "r_ref", "s", "dM", "q_max", "detected", "lqr_v"]
           + ["Tctrl_" + w for w in WHEELS] + ["Tb_" + w for w in WHEELS]
           + ["abs_" + w for w in WHEELS] + ["limiter_" + w for w in WHEELS]}
    out["rows"] = np.array(rows)
    out["lqr_v"][:] = np.nan

    burst = p.burst if p.detection == "known" else None
    start = p.t0 + p.detect_delay if p.detection == "known" else math.inf
    if burst == "none":  # no blow-out: told nothing, active from detect_delay_s
        start = p.detect_delay
    run_count = {w: 0 for w in WHEELS}
    E = 0.0
    rd_prev = None
    e_prev = None
    factor = {w: 1.0 for w in WHEELS}
    sx_prev = {w: 0.0 for w in WHEELS}
    lqr_v, lqr_K, v_est_prev = None, None, None

    for n, k in enumerate(rows):
        row = {c: ts[c][k] for c in ts}
        tk = row["t_s"]
        out["t"][n] = tk
        # detection from wheel speeds (before the law: the sample that fires may act)
        if p.detection == "wheel_speed":
            q, speed = detector_q(p, row, mutation)
            out["q_max"][n] = max(q.values())
            if burst is None:
                for w in WHEELS:
                    ok = q[w] > 1.0 + p.detect_threshold and speed[w] > 5.0
                    run_count[w] = run_count[w] + 1 if ok else 0
                ready = [w for w in WHEELS if run_count[w] >= p.detect_samples]
                if ready:
                    burst = max(ready, key=lambda w: q[w])
                    start = tk + p.detect_delay
            out["detected"][n] = 1.0 if burst is not None else 0.0
        else:
            # told: fires at the onset, never without a blow-out
            out["detected"][n] = 1.0 if p.burst != "none" and tk >= p.t0 - 1e-12 else 0.0

        tctrl = {w: 0.0 for w in WHEELS}
        active = p.type != "none" and burst is not None and tk >= start - 1e-12
        v_est = speed_estimate(p, row)
        if active:
            vx, vy, r, d = row["vx_mps"], row["vy_mps"], row["r_radps"], row["delta_rad"]
            v = max(vx, p.v_eps)
            rd = v * d / (p.L * (1.0 + K * v * v))
            if mutation != "no_friction_bound":
                bound = 0.85 * p.mu0 * p.g / v
                rd = clamp(rd, -bound, bound)
            e = r - rd
            if mutation == "E_excludes_current":
                s_E = E
                E += e * Ts
            else:
                E += e * Ts
                s_E = E
            rd_dot = 0.0 if rd_prev is None else (rd - rd_prev) / Ts
            e_dot = 0.0 if e_prev is None else (e - e_prev) / Ts
            rd_prev, e_prev = rd, e
            if p.type == "smc":
                s = e + p.lam * s_E
                alpha_f = d - (vy + p.Lf * r) / v
                alpha_r = -(vy - p.Lr * r) / v
                mhat = p.Lf * p.Cf * alpha_f - p.Lr * p.Cr * alpha_r
                if mutation == "mhat_sign":
                    mhat = -mhat
                eq = (0.0 if mutation == "no_rd_dot" else p.Iz * rd_dot) - mhat
                dM = eq - p.Iz * p.k * clamp(s / Phi, -1.0, 1.0)
            elif p.type == "pid":
                s = e
                dM = -(p.kp * e + p.ki * s_E + p.kd * e_dot)
            elif p.type == "lqr":
                s = e
                # the gains at the speed estimate, recomputed when it has moved by more
                # than 1 m/s from the speed of the gains in use
                v_now = v_est
                if mutation == "lqr_recompute_late" and v_est_prev is not None:
                    v_now = v_est_prev
                elif mutation == "lqr_speed_vx":
                    v_now = vx
                v_now = max(v_now, p.v_eps)  # the model's 1/v terms
                if lqr_v is None or abs(v_now - lqr_v) > 1.0:
                    lqr_v, lqr_K = v_now, lqr_gains(p, v_now, mutation)
                out["lqr_v"][n] = lqr_v
                # vy's steady value in a turn at r_d, at the current speed estimate (the
                # speed the LQR's model is at; r_d itself keeps the reference's v)
                vy_ss = rd * (p.Lr - p.m * p.Lf * v_now * v_now / (p.L * p.Cr))
                if mutation == "lqr_vy_ss_sign":
                    vy_ss = -vy_ss
                dM = -(lqr_K[0] * (vy - vy_ss) + lqr_K[1] * e + lqr_K[2] * s_E)
            else:
                raise ValueError("no reference for controller.type = " + p.type)
            out["r_ref"][n], out["s"][n], out["dM"][n] = rd, s, dM
            # allocation: dM > 0 brakes the left side, dM < 0 the right one
            side_left = dM > 0.0
            burst_left = burst in LEFT
            if mutation == "wrong_side":
                burst_left = not burst_left
            # (opposite_side never acts without a burst tyre to be opposite to)
            allowed = p.allocation == "both_sides" or (burst != "none"
                                                       and side_left != burst_left)
            if dM != 0.0 and allowed:
                f, rr = ("fl", "rl") if side_left else ("fr", "rr")
                wf = row["Fz_" + f + "_N"] / (row["Fz_" + f + "_N"] + row["Fz_" + rr + "_N"])
                wr = 1.0 - wf
                if mutation == "weights_swapped":
                    wf, wr = wr, wf
                arm_f = p.Tf / 2 * (1.0 if mutation == "no_cos_delta" else math.cos(d))
                dF = abs(dM) / (wf * arm_f + wr * p.Tr / 2)
                radius = ((lambda w: p.R0[w]) if mutation == "nominal_radius"
                          else (lambda w: row["R_" + w + "_m"]))
                tctrl[f] = wf * dF * radius(f)
                tctrl[rr] = wr * dF * radius(rr)
        out["active"][n] = 1.0 if active else 0.0
        v_est_prev = v_est

        for w in WHEELS:
            out["Tctrl_" + w][n] = tctrl[w]
            if p.abs:
                sx = row["sx_" + w]
                if mutation == "abs_previous_slip":
                    sx, sx_prev[w] = sx_prev[w], sx
                if mutation == "abs_no_hysteresis":
                    factor[w] = p.abs_release if sx > p.abs_high else 1.0
                elif sx > p.abs_high:
                    # released to the factor; with abs_release_repeat, the current factor
                    # times it at every release (again at every further sample above the
                    # threshold, and from a level a stepped reapply reached)
                    repeat = p.abs_repeat and mutation != "abs_no_repeat"
                    factor[w] = factor[w] * p.abs_release if repeat else p.abs_release
                elif sx < p.abs_low:
                    # reapplied: at once, or in steps of abs_reapply_step of the command
                    # per sample, the step shrinking in proportion to the wheel's speed
                    # along its heading below abs_reapply_speed_mps
                    step = p.abs_step * (1.01 if mutation == "abs_step_1pct" else 1.0)
                    if p.abs_step_speed > 0.0 and mutation != "abs_no_speed_scaling":
                        u = wheel_heading_speed(p, row, w)
                        step *= clamp(u / p.abs_step_speed, 0.0, 1.0)
                    factor[w] = min(1.0, factor[w] + step)
            out["abs_" + w][n] = factor[w]
            out["limiter_" + w][n] = p.limiter(row["sx_" + w], mutation)
    tb = applied(ts, sc, out, mutation, rows_only=True)
    for w in WHEELS:
        out["Tb_" + w] = tb[w]
    return out


def applied(ts, sc, ref, mutation=None, rows_only=False):
    """The brake torque applied to each wheel at every row of the run (only the sample
    rows with rows_only): clamp(Tdriver(t) + Tcontrol, 0, T_max), scaled by the slip
    limiter at the row's slip, times the ABS factor held from the last sample. Tcontrol
    is the command held from the last sample, or with a lag tau the actuated torque, the
    exact solution of dT/dt = (T_cmd - T)/tau from T = 0 at t = 0 under the held
    commands: over a hold of length h from T_k, T = T_cmd + (T_k - T_cmd) exp(-h/tau)."""
    p = Params(sc)
    t = ts["t_s"]
    idx = ref["rows"] if rows_only else np.arange(len(t))
    tk = ref["t"]
    last = np.searchsorted(tk, t[idx] + 1e-9, side="right") - 1  # the sample at or before t
    assert np.all(last >= 0)
    tau = p.tau * (1.01 if mutation == "lag_tau_1pct" else 1.0)
    lagged = tau > 0.0 and mutation != "lag_none"
    out = {}
    for w in WHEELS:
        cmd = ref["Tctrl_" + w]
        if mutation == "lag_previous_command":
            cmd = np.concatenate([[0.0], cmd[:-1]])
        if lagged:
            # the actuated torque at each sample, before its new command acts
            at_sample = np.zeros(len(tk))
            for n in range(1, len(tk)):
                at_sample[n] = cmd[n - 1] + (at_sample[n - 1] - cmd[n - 1]) * math.exp(
                    -(tk[n] - tk[n - 1]) / tau)
            h = t[idx] - tk[last]
            control = cmd[last] + (at_sample[last] - cmd[last]) * np.exp(-h / tau)
        else:
            control = cmd[last]
        driver = np.array([p.driver_torque(w, x) for x in t[idx]])
        sx = ts["sx_" + w][idx]
        if mutation == "limiter_previous_slip":
            sx = np.concatenate([[ts["sx_" + w][idx][0]], sx[:-1]])
        lim = np.array([p.limiter(x, mutation) for x in sx])
        if mutation == "limiter_control_only":
            tb = np.clip(driver + control * lim, 0.0, p.Tmax)
        elif mutation == "limiter_before_clamp":
            tb = np.clip((driver + control) * lim, 0.0, p.Tmax)
        else:
            tb = np.clip(driver + control, 0.0, p.Tmax) * lim
        out[w] = tb * ref["abs_" + w][last]
        if lagged:
            out["actuated_" + w] = control
    return out
