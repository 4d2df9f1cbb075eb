"""An independent re-implementation of the road's geometry and of the path-following
driver (docs/model.md, "Road and lane" and "The driver"; docs/manoeuvres.md).

The road: the centre line's curvature kappa(s) (straight, an arc after a lead-in and a
clothoid, or curvature points: piecewise linear, held outside), its heading theta(s), the
exact integral of kappa (a piecewise quadratic), and its position, the integral of
(cos theta, sin theta), here by 8-point Gauss-Legendre on spans of at most 0.5 m split at
the curvature's breakpoints, then from the span's start to s. The path coordinates of a
point: s* the arc length of the nearest point of the centre line, found by Newton's method
from the previous projection of the same point (so it follows the point along the road),
the signed offset e_y (positive left) and the heading error e_psi = psi - theta(s*)
wrapped to (-pi, pi].

The driver, at each of its samples t_k = k Ts, from the simulator's timeseries row at
t_k (X, Y, psi, vx, vy, r): the preview distance d = max(d_min, T_p vx), the target
C(s*(rear axle) + d), pure pursuit on the rear axle's direction of motion with the
steady-state steer of the nominal bicycle model, delta_cmd = gain L (1 + K vx^2) 2 sin(a)/l
limited to +-max_angle, and from the blow-out onset t0 the command held at t0 kept for
reaction_time_s. The steer angle is a state: `steer` gives it at every row from the exact
solution of the rate-limited first-order lag under the held commands, started at the
first command (the simulator integrates it, so the two agree to its integration error).

Written from the documentation, not from the C++ road or driver. `mutation` names one
deliberate error, for the tests that check the comparison can fail: see MUTATIONS.
"""
import bisect
import math

import numpy as np

from reference_controller import Params

MUTATIONS = (
    # the road
    "theta_linear_kappa_step",   # the clothoid replaced by a step of curvature at its middle
    "position_midpoint",         # the centre line's position by the midpoint rule on 1 m spans
    "e_y_sign",                  # the lateral offset positive to the right
    "e_psi_unwrapped",           # the heading error not wrapped to (-pi, pi]
    "projection_first_guess",    # s* left at the guess (the previous one + the path since)
    # the lane
    "lane_full_width",           # the lane left at |e_y| > lane_width / 2 (no car width)
    # the driver
    "preview_no_minimum",        # d = preview_time_s vx, without preview_min_m
    "preview_from_cg",           # the target at s*(CG) + d, the pursuit from the CG
    "pursuit_heading_only",      # a from the heading psi, not the direction of motion
    "no_understeer_term",        # delta_cmd = gain L kappa_cmd (K = 0)
    "understeer_sign",           # K's sign flipped
    "l_is_preview",              # l = d instead of the distance to the target
    "no_reaction_hold",          # the driver reacts at once
    "hold_previous_sample",      # the held command from the sample before the onset
    "hold_one_sample_longer",    # the hold ends one sample late
    "no_angle_limit",            # delta_cmd not limited to +-max_angle
    # the arm
    "lag_tau_1pct",              # the lag's time constant 1% longer
    "no_rate_limit",             # the rate limit ignored
    "rate_limit_1pct",           # the rate limit 1% higher
    "lag_previous_command",      # the arm follows the previous sample's command
)

GL_X, GL_W = (a.tolist() for a in np.polynomial.legendre.leggauss(8))


def wrap(a):
    """a wrapped to (-pi, pi]."""
    return a - 2.0 * math.pi * math.ceil((a - math.pi) / (2.0 * math.pi))


class Road:
    """The centre line of the scenario's [road] table."""

    def __init__(self, road, s_max, mutation=None):
        kind = road["type"]
        if kind == "straight":
            knots = []
        elif kind == "arc":
            k = 1.0 / road["radius_m"]
            a, tr = road["start_m"], road["transition_m"]
            if mutation == "theta_linear_kappa_step" and tr > 0.0:
                a, tr = a + 0.5 * tr, 0.0
            # a step of curvature (no transition) is two knots at the same s
            knots = [(a, 0.0), (a + tr, k)]
        elif kind == "points":
            knots = [(float(s), float(c)) for s, c in road["points"]]
        else:
            raise ValueError("no reference for road.type = " + kind)
        self.knots = knots
        self.mutation = mutation
        # G: an antiderivative of kappa at each knot, G(knot 0) = 0
        self.G = [0.0]
        for (s0, k0), (s1, k1) in zip(knots, knots[1:]):
            self.G.append(self.G[-1] + 0.5 * (k0 + k1) * (s1 - s0))
        self._ks = [s for s, _ in knots]
        self._kk = [k for _, k in knots]
        self.G0 = self._G(0.0)
        # the position table: nodes every 0.5 m at most, and at every breakpoint
        lo, hi = -150.0, max(s_max, 0.0) + 150.0
        nodes = set(np.linspace(lo, hi, int(math.ceil((hi - lo) / 0.5)) + 1).tolist())
        nodes |= {s for s, _ in knots if lo < s < hi}
        nodes.add(0.0)
        self.nodes = sorted(nodes)
        i0 = self.nodes.index(0.0)
        assert self.nodes[i0] == 0.0
        pos = [(0.0, 0.0)] * len(self.nodes)
        for i in range(i0 + 1, len(self.nodes)):
            dx, dy = self._span(self.nodes[i - 1], self.nodes[i])
            pos[i] = (pos[i - 1][0] + dx, pos[i - 1][1] + dy)
        for i in range(i0 - 1, -1, -1):
            dx, dy = self._span(self.nodes[i], self.nodes[i + 1])
            pos[i] = (pos[i + 1][0] - dx, pos[i + 1][1] - dy)
        self.pos = pos

    def kappa(self, s):
        kn = self.knots
        if not kn:
            return 0.0
        if s < kn[0][0]:
            return kn[0][1]
        for (s0, k0), (s1, k1) in zip(kn, kn[1:]):
            if s < s1:
                return k0 + (k1 - k0) * (s - s0) / (s1 - s0)
        return kn[-1][1]

    def _G(self, s):
        """The antiderivative at s: on each piece between knots k0 x + (k1 - k0) x^2 /
        (2 (s1 - s0)) from the piece's start, linear outside."""
        ks, kk, G = self._ks, self._kk, self.G
        if not ks:
            return 0.0
        i = bisect.bisect_right(ks, s) - 1  # a zero-length piece is never chosen
        if i < 0:
            return kk[0] * (s - ks[0])
        if i >= len(ks) - 1:
            return G[-1] + kk[-1] * (s - ks[-1])
        x = s - ks[i]
        return G[i] + kk[i] * x + 0.5 * (kk[i + 1] - kk[i]) / (ks[i + 1] - ks[i]) * x * x

    def theta(self, s):
        return self._G(s) - self.G0

    def _span(self, a, b):
        """The integral of (cos theta, sin theta) from a to b, within one smooth piece."""
        if b == a:
            return (0.0, 0.0)
        if self.mutation == "position_midpoint":
            n = max(1, int(math.ceil(abs(b - a))))
            h = (b - a) / n
            th = [self.theta(a + (j + 0.5) * h) for j in range(n)]
            return (h * math.fsum(map(math.cos, th)), h * math.fsum(map(math.sin, th)))
        m, h = 0.5 * (a + b), 0.5 * (b - a)
        th = [self.theta(m + h * x) for x in GL_X]
        return (h * math.fsum(w * math.cos(v) for w, v in zip(GL_W, th)),
                h * math.fsum(w * math.sin(v) for w, v in zip(GL_W, th)))

    def point(self, s):
        i = bisect.bisect_right(self.nodes, s) - 1
        assert 0 <= i < len(self.nodes) - 1, ("beyond the reference's table", s)
        dx, dy = self._span(self.nodes[i], s)
        return (self.pos[i][0] + dx, self.pos[i][1] + dy)

    def project(self, P, guess, mutation=None):
        """(s*, e_y) of the point P, by Newton's method on the tangential offset from the
        guess (steps of at most 5 m), converged to rounding."""
        s = guess
        for _ in range(100):
            (cx, cy), th = self.point(s), self.theta(s)
            c, n = math.cos(th), math.sin(th)
            dx, dy = P[0] - cx, P[1] - cy
            ey = -dx * n + dy * c
            if mutation == "projection_first_guess":
                break
            step = (dx * c + dy * n) / (1.0 - self.kappa(s) * ey)
            step = max(-5.0, min(5.0, step))
            s += step
            if abs(step) < 1e-12 * max(1.0, abs(s)):
                (cx, cy), th = self.point(s), self.theta(s)
                ey = -(P[0] - cx) * math.sin(th) + (P[1] - cy) * math.cos(th)
                break
        else:
            raise AssertionError("the projection did not converge")
        return s, (-ey if mutation == "e_y_sign" else ey)


def road_of(ts, sc, mutation=None):
    v0 = sc["initial"]["speed_mps"]
    return Road(sc["road"], v0 * (ts["t_s"][-1] + 2.0) + 50.0, mutation)


def path_coordinates(ts, sc, mutation=None, road=None):
    """s*, e_y and e_psi of the CG at every row, each projection from the previous row's
    plus the path travelled since (the trapezoidal rule on the speed)."""
    road = road or road_of(ts, sc, mutation)
    n = len(ts["t_s"])
    s_star, ey, epsi = np.zeros(n), np.zeros(n), np.zeros(n)
    speed = np.hypot(ts["vx_mps"], ts["vy_mps"])
    s = 0.0
    for k in range(n):
        if k:
            s += 0.5 * (speed[k] + speed[k - 1]) * (ts["t_s"][k] - ts["t_s"][k - 1])
        s, e = road.project((ts["x_m"][k], ts["y_m"][k]), s, mutation)
        s_star[k], ey[k] = s, e
        d = ts["psi_rad"][k] - road.theta(s)
        epsi[k] = d if mutation == "e_psi_unwrapped" else wrap(d)
    return {"s": s_star, "e_y": ey, "e_psi": epsi, "road": road}


def lane_exit(t, ey, sc, mutation=None):
    """The first row with |e_y| > (lane width - car width) / 2, or None."""
    lane = sc["road"]["lane_width_m"]
    half = 0.5 * lane if mutation == "lane_full_width" else 0.5 * (lane - sc["vehicle"]["width_m"])
    out = np.nonzero(np.abs(ey) > half)[0]
    return float(t[out[0]]) if len(out) else None


class DriverParams:
    def __init__(self, sc):
        d = sc["driver"]
        assert d["model"] == "path_follower"
        self.Ts = d["sample_time_s"]
        self.Tp = d["preview_time_s"]
        self.d_min = d["preview_min_m"]
        self.gain = d["gain"]
        self.reaction = d["reaction_time_s"]
        self.tau = d["lag_s"]
        self.rate = d["rate_limit_radps"]
        self.max_angle = d["max_angle_rad"]
        p = Params(sc)
        self.L, self.Lr = p.L, p.Lr
        self.K = p.understeer()
        self.K_flipped = p.understeer("understeer_sign")
        b = sc["blowout"]
        self.t0 = b["onset_s"] if b["wheel"].lower() != "none" else math.inf


def commands(ts, sc, mutation=None, road=None):
    """The path follower's command at each of its samples (the rows whose time is k Ts).
    Returns a dict of arrays over the samples: t, rows, s_rear (s* of the rear axle),
    d (preview), a, l, kappa, pursuit (the pursuit's command) and cmd (the command
    held from that sample: the pursuit's, or the one held since the onset)."""
    assert mutation is None or mutation in MUTATIONS, mutation
    q = DriverParams(sc)
    road = road or road_of(ts, sc, mutation)
    t = ts["t_s"]
    rows = [k for k in range(len(t)) if abs(t[k] - round(t[k] / q.Ts) * q.Ts) < 1e-9]
    names = ["t", "s_rear", "d", "a", "l", "kappa", "pursuit", "cmd", "held"]
    out = {n: np.zeros(len(rows)) for n in names}
    out["rows"] = np.array(rows)
    K = {"no_understeer_term": 0.0, "understeer_sign": q.K_flipped}.get(mutation, q.K)
    Lr = 0.0 if mutation == "preview_from_cg" else q.Lr
    hold_end = q.t0 + q.reaction + (q.Ts if mutation == "hold_one_sample_longer" else 0.0)
    s = -Lr  # the rear axle starts on the line, Lr behind the origin
    held = None
    prev_cmd = None
    for n, k in enumerate(rows):
        X, Y, psi = ts["x_m"][k], ts["y_m"][k], ts["psi_rad"][k]
        vx, vy, r = ts["vx_mps"][k], ts["vy_mps"][k], ts["r_radps"][k]
        # the projection is searched from the previous sample's
        P = (X - Lr * math.cos(psi), Y - Lr * math.sin(psi))
        s, _ = road.project(P, s)
        d = q.Tp * vx if mutation == "preview_no_minimum" else max(q.d_min, q.Tp * vx)
        T = road.point(s + d)
        v = (T[0] - P[0], T[1] - P[1])
        l = d if mutation == "l_is_preview" else math.hypot(v[0], v[1])
        motion = psi + (0.0 if mutation == "pursuit_heading_only"
                        else math.atan2(vy - q.Lr * r, vx))
        a = wrap(math.atan2(v[1], v[0]) - motion)
        kappa = 2.0 * math.sin(a) / l
        pursuit = q.gain * q.L * (1.0 + K * vx * vx) * kappa
        if mutation != "no_angle_limit":
            pursuit = max(-q.max_angle, min(q.max_angle, pursuit))
        tk = t[k]
        cmd = pursuit
        in_hold = (mutation != "no_reaction_hold" and q.reaction > 0.0
                   and q.t0 - 1e-12 <= tk < hold_end - 1e-9)
        if in_hold:
            if held is None:
                # the command the driver had at t0: this sample's when t0 is one
                held = prev_cmd if (mutation == "hold_previous_sample"
                                    or tk > q.t0 + 1e-9) else pursuit
            cmd = held
        out["held"][n] = 1.0 if in_hold else 0.0
        for name, value in (("t", tk), ("s_rear", s), ("d", d), ("a", a), ("l", l),
                            ("kappa", kappa), ("pursuit", pursuit), ("cmd", cmd)):
            out[name][n] = value
        prev_cmd = cmd
    return out


def lag_step(delta, cmd, h, tau, rate):
    """The exact solution of d delta/dt = clamp((cmd - delta)/tau, -rate, rate) after h."""
    e = cmd - delta
    edge = rate * tau
    if abs(e) > edge:
        t1 = (abs(e) - edge) / rate  # the time at the rate limit
        if h <= t1:
            return delta + math.copysign(rate * h, e)
        h -= t1
        e = math.copysign(edge, e)
    return cmd - e * math.exp(-h / tau)


def steer(ts, sc, ref, mutation=None):
    """The steer angle at every row: from the first command at t = 0, the exact solution
    of the rate-limited lag under each sample's command, held to the next sample."""
    q = DriverParams(sc)
    tau = q.tau * (1.01 if mutation == "lag_tau_1pct" else 1.0)
    rate = {"no_rate_limit": math.inf, "rate_limit_1pct": 1.01 * q.rate}.get(mutation, q.rate)
    cmd = ref["cmd"]
    if mutation == "lag_previous_command":
        cmd = np.concatenate([[cmd[0]], cmd[:-1]])
    tk = ref["t"]
    at_sample = np.zeros(len(tk))
    at_sample[0] = cmd[0]
    for n in range(1, len(tk)):
        at_sample[n] = lag_step(at_sample[n - 1], cmd[n - 1], tk[n] - tk[n - 1], tau, rate)
    t = ts["t_s"]
    last = np.searchsorted(tk, t + 1e-9, side="right") - 1
    return np.array([lag_step(at_sample[j], cmd[j], x - tk[j], tau, rate)
                     for x, j in zip(t, last)])
