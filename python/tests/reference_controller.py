"""An independent re-implementation of the stability controller's sampled arithmetic
(docs/controller.md): the bicycle-model reference yaw rate, the sliding surface, the
SMC and PID yaw-moment demands, the allocation to the side opposite the burst wheel,
the brake limit, the wheel-speed detector's ratio and the two-threshold ABS.

It reads, at each controller sample t_k = k Ts, the measured quantities the simulator
records in its timeseries row at t_k (r, vx, vy, delta, the loads and rolling radii,
the wheel speeds and slips) and the scenario's parameters, and returns what the
controller should have computed there. Written from the model's description, not from
the C++ controller.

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
        self.v_eps = sc["numerics"]["slip_speed_floor_mps"]
        self.Ts = c["sample_time_s"]
        self.type = c["type"]
        self.k = c.get("gain_k")
        self.Phi = c.get("boundary_layer")
        self.lam = c.get("lambda")
        self.kp, self.ki, self.kd = c.get("pid_kp_Nms"), c.get("pid_ki_Nm"), c.get("pid_kd_Nms2")
        self.allocation = c["allocation"]
        self.detection = c["detection"]
        self.detect_delay = c["detect_delay_s"]
        self.detect_threshold = c.get("detect_threshold")
        self.detect_samples = c.get("detect_samples")
        self.abs = c["abs"]
        self.abs_high, self.abs_low = c.get("abs_slip_high"), c.get("abs_slip_low")
        self.abs_release = c.get("abs_release_factor")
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


def reference(ts, sc, mutation=None):
    """What the controller computes at each sample. Returns a dict of arrays over the
    samples k (the rows whose time is k Ts): t, active, r_ref, s, dM, Tctrl_<w>, Tb_<w>,
    abs_<w> and, with wheel-speed detection, q_max and detected."""
    assert mutation is None or mutation in MUTATIONS, mutation
    p = Params(sc)
    Ts = p.Ts
    t = ts["t_s"]
    rows = [k for k in range(len(t)) if abs(t[k] - round(t[k] / Ts) * Ts) < 1e-9]
    K = p.understeer(mutation)
    Phi = p.Phi * (2.0 if mutation == "boundary_layer_x2" else 1.0) if p.Phi else None
    out = {n: np.zeros(len(rows)) for n in
           ["t", "active", "r_ref", "s", "dM", "q_max", "detected"]
           + ["Tctrl_" + w for w in WHEELS] + ["Tb_" + w for w in WHEELS]
           + ["abs_" + w for w in WHEELS]}
    out["rows"] = np.array(rows)

    burst = p.burst if p.detection == "known" else None
    start = p.t0 + p.detect_delay if p.detection == "known" else math.inf
    run_count = {w: 0 for w in WHEELS}
    E = 0.0
    rd_prev = None
    e_prev = None
    released = {w: False for w in WHEELS}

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
            out["detected"][n] = 1.0 if tk >= p.t0 - 1e-12 else 0.0  # told: fires at the onset

        tctrl = {w: 0.0 for w in WHEELS}
        active = p.type != "none" and burst is not None and tk >= start - 1e-12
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
            else:
                raise ValueError("no reference for controller.type = " + p.type)
            out["r_ref"][n], out["s"][n], out["dM"][n] = rd, s, dM
            # allocation: dM > 0 brakes the left side, dM < 0 the right one
            side_left = dM > 0.0
            burst_left = burst in LEFT
            if mutation == "wrong_side":
                burst_left = not burst_left
            allowed = p.allocation == "both_sides" or side_left != burst_left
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

        for w in WHEELS:
            out["Tctrl_" + w][n] = tctrl[w]
            cmd = clamp(p.driver_torque(w, tk) + tctrl[w], 0.0, p.Tmax)
            factor = 1.0
            if p.abs:
                sx = row["sx_" + w]
                if mutation == "abs_no_hysteresis":
                    released[w] = sx > p.abs_high
                elif sx > p.abs_high:
                    released[w] = True
                elif sx < p.abs_low:
                    released[w] = False
                factor = p.abs_release if released[w] else 1.0
            out["abs_" + w][n] = factor
            out["Tb_" + w][n] = cmd * factor
    return out
