"""An independent re-implementation of the paper configuration's vehicle model.

Plain numpy/scipy, written from the equations (not from the C++), to cross-check the
simulator: the 10-state two-track car (pose, body velocities, yaw rate, four wheel
spins), the brush tyre, the load transfer with its algebraic loop solved at every
evaluation, the regularised brake torque, the blow-out's linear parameter ramp and the
driver's brake ramp, integrated by scipy's implicit Radau method at a tight tolerance.
The run ends at t_end or when the speed sqrt(vx^2 + vy^2) falls to v_stop.

Only what the open-loop paper cases need is here: no controller, no rolling resistance
or drag (both zero in the paper configuration), a straight road and zero steer by
default (a constant steer angle may be given).

    from reference_model import PaperCar, simulate
    sol = simulate(PaperCar(burst_wheel=0), t_eval=np.arange(0, 15, 0.01))
    sol.t, sol.y, sol.stop_time
"""
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

WHEELS = ("FL", "FR", "RL", "RR")
STATES = ("x_m", "y_m", "psi_rad", "vx_mps", "vy_mps", "r_radps",
          "omega_FL_radps", "omega_FR_radps", "omega_RL_radps", "omega_RR_radps")


@dataclass
class PaperCar:
    """The paper's 1500 kg car and its open-loop case (SI units throughout)."""
    m: float = 1500.0            # vehicle mass
    Iz: float = 2500.0           # yaw moment of inertia
    Lf: float = 1.20             # CG to front axle
    Lr: float = 1.40             # CG to rear axle
    Tf: float = 1.55             # front track
    Tr: float = 1.55             # rear track
    h: float = 0.55              # CG height
    g: float = 9.81              # gravity
    Iw: float = 1.0              # spin inertia of each wheel
    R0: float = 0.30             # nominal rolling radius
    a0: float = 0.10             # nominal half contact length
    ktx0: tuple = (4.0e6, 4.0e6)     # longitudinal tread stiffness per length, front / rear
    kty0: tuple = (2.5e6, 3.25e6)    # lateral tread stiffness per length, front / rear
    mu0: float = 0.9             # tyre-road friction (both directions)
    T_max: float = 3000.0        # brake torque limit per wheel
    v_eps: float = 1.0           # speed floor of the slip denominators
    omega_eps: float = 1.0       # spin rate below which the brake torque fades out
    # Blow-out: which wheel (0..3, or None), onset, ramp duration, burst/nominal ratios.
    burst_wheel: object = 0
    t0: float = 1.0
    burst_duration: float = 0.5
    ratio: dict = field(default_factory=lambda: {
        "ktx": 0.08, "kty": 0.10, "R": 2.0 / 3.0, "a": 2.0, "mu": 20.0})
    # Driver: brake ramp from t_brake over t_ramp to T_front / T_rear per wheel.
    t_brake: float = 1.5
    t_ramp: float = 0.2
    T_front: float = 700.0
    T_rear: float = 350.0
    delta: float = 0.0           # front steer angle (constant)
    v0: float = 100.0 / 3.6      # initial speed
    t_end: float = 15.0
    v_stop: float = 0.5


def wheel_positions(c):
    """(x_i, y_i) of each wheel centre from the CG, body axes (x forward, y left)."""
    return ([c.Lf, c.Lf, -c.Lr, -c.Lr],
            [c.Tf / 2, -c.Tf / 2, c.Tr / 2, -c.Tr / 2])


def tyre_parameters(c, t):
    """Per-wheel ktx, kty, R, a, mu at time t: the nominal values, except the burst
    wheel's, which move linearly from nominal to nominal * ratio over the burst
    duration from the onset, and stay there."""
    ktx = [c.ktx0[0], c.ktx0[0], c.ktx0[1], c.ktx0[1]]
    kty = [c.kty0[0], c.kty0[0], c.kty0[1], c.kty0[1]]
    R = [c.R0] * 4
    a = [c.a0] * 4
    mu = [c.mu0] * 4
    if c.burst_wheel is not None:
        # Burst progress: 0 before the onset, 1 after the ramp, linear in between.
        p = min(max((t - c.t0) / c.burst_duration, 0.0), 1.0)
        i = c.burst_wheel
        # Each parameter: q = q0 (1 + (ratio - 1) p).
        ktx[i] *= 1.0 + (c.ratio["ktx"] - 1.0) * p
        kty[i] *= 1.0 + (c.ratio["kty"] - 1.0) * p
        R[i] *= 1.0 + (c.ratio["R"] - 1.0) * p
        a[i] *= 1.0 + (c.ratio["a"] - 1.0) * p
        mu[i] *= 1.0 + (c.ratio["mu"] - 1.0) * p
    return ktx, kty, R, a, mu


def driver_brake(c, t):
    """The driver's brake torque per wheel: 0 before t_brake, then a linear ramp over
    t_ramp to T_front on each front wheel and T_rear on each rear wheel, then held."""
    s = min(max((t - c.t_brake) / c.t_ramp, 0.0), 1.0) if c.t_ramp > 0 else float(t >= c.t_brake)
    return [s * c.T_front, s * c.T_front, s * c.T_rear, s * c.T_rear]


def brush(sx, sy, Fz, ktx, kty, a, mu):
    """Brush tyre with uniform contact pressure, one wheel: the forces in the wheel frame,
    opposing the slips. Linear (the whole patch adheres) up to a dimensionless slip of
    1/2; beyond it a sliding zone grows from the rear of the patch and |F| tends to
    mu Fz. The two branches meet with equal value and slope."""
    if Fz <= 0.0:                                   # a lifted wheel has no force
        return 0.0, 0.0
    # Dimensionless slips: the linear (adhesion) force over the friction limit.
    phx = 2.0 * ktx * a * a * sx / (mu * Fz)
    phy = 2.0 * kty * a * a * sy / (mu * Fz)
    ph = math.hypot(phx, phy)
    # Reduction factor: 1 while the patch adheres, (1 - 1/(4 phi)) / phi once it slides.
    G = 1.0 if ph <= 0.5 else (1.0 - 1.0 / (4.0 * ph)) / ph
    return -mu * Fz * phx * G, -mu * Fz * phy * G


def static_loads(c):
    """Each wheel's share of the weight: the axle loads split by the lever arms, each
    halved between its two wheels."""
    L = c.Lf + c.Lr
    front = c.m * c.g * c.Lr / (2 * L)
    rear = c.m * c.g * c.Lf / (2 * L)
    return [front, front, rear, rear]


def loads(c, ax, ay):
    """Vertical loads with load transfer: a deceleration (ax < 0) moves load to the
    front axle, equally on its two wheels; a leftward acceleration (ay > 0) moves load
    to the right-hand wheels, the front and rear axles taking shares in proportion to
    their static loads (Lr / L and Lf / L)."""
    L = c.Lf + c.Lr
    st = static_loads(c)
    lon = c.m * ax * c.h / (2 * L)                     # per wheel: front loses, rear gains
    lat_f = c.m * ay * c.h * c.Lr / (c.Tf * L)         # per front wheel: right gains
    lat_r = c.m * ay * c.h * c.Lf / (c.Tr * L)         # per rear wheel: right gains
    return [st[0] - lon - lat_f, st[1] - lon + lat_f, st[2] + lon - lat_r, st[3] + lon + lat_r]


def forces(c, t, x, tol=1e-10, max_iter=200):
    """Tyre forces (wheel frame and body frame), loads, slips and CG accelerations.

    The loads depend on the CG accelerations, which depend on the tyre forces, which
    depend on the loads: an algebraic loop, solved here at every evaluation by
    fixed-point iteration from the static loads until no load changes by more than
    a relative 1e-10."""
    vx, vy, r = x[3], x[4], x[5]
    om = x[6:10]
    ktx, kty, R, a, mu = tyre_parameters(c, t)
    xi, yi = wheel_positions(c)
    d = (c.delta, c.delta, 0.0, 0.0)                  # only the front wheels steer
    cd = [math.cos(v) for v in d]
    sd = [math.sin(v) for v in d]
    sx, sy = [0.0] * 4, [0.0] * 4
    for i in range(4):
        # Velocity of the wheel centre in the body frame (rigid body: v + r z x p) ...
        vxi = vx - r * yi[i]
        vyi = vy + r * xi[i]
        # ... and in the wheel frame: u along the wheel's heading, w to its left.
        u = vxi * cd[i] + vyi * sd[i]
        w = -vxi * sd[i] + vyi * cd[i]
        # Slips: longitudinal (positive when braking: the tread moves slower than the
        # road) and lateral (the tangent of the slip angle), over the wheel's forward
        # speed with a floor that keeps them finite near standstill.
        den = max(abs(u), c.v_eps)
        sx[i] = (u - om[i] * R[i]) / den
        sy[i] = w / den

    def resolve(Fz):
        Fx, Fy, Fbx, Fby = [0.0] * 4, [0.0] * 4, [0.0] * 4, [0.0] * 4
        for i in range(4):
            Fx[i], Fy[i] = brush(sx[i], sy[i], Fz[i], ktx[i], kty[i], a[i], mu[i])
            # The wheel-frame force turned into the body frame by the steer angle.
            Fbx[i] = Fx[i] * cd[i] - Fy[i] * sd[i]
            Fby[i] = Fx[i] * sd[i] + Fy[i] * cd[i]
        # CG accelerations: the resultant force over the mass (no other external force).
        return Fx, Fy, Fbx, Fby, sum(Fbx) / c.m, sum(Fby) / c.m

    Fz = static_loads(c)
    for _ in range(max_iter):
        Fx, Fy, Fbx, Fby, ax, ay = resolve(Fz)
        Fz_new = loads(c, ax, ay)
        change = max(abs(p - q) for p, q in zip(Fz_new, Fz))
        Fz = Fz_new
        if change <= tol * max(abs(v) for v in Fz):
            break
    else:
        raise RuntimeError(f"load transfer loop did not converge at t = {t}")
    Fx, Fy, Fbx, Fby, ax, ay = resolve(Fz)
    return dict(Fx=Fx, Fy=Fy, Fbx=Fbx, Fby=Fby, Fz=Fz, R=R, sx=sx, sy=sy,
                ax=ax, ay=ay, xi=xi, yi=yi)


def derivative(c, t, x):
    """dx/dt of x = [X, Y, psi, vx, vy, r, omega_FL, omega_FR, omega_RL, omega_RR]."""
    psi, vx, vy, r = x[2], x[3], x[4], x[5]
    f = forces(c, t, x)
    Tdrv = driver_brake(c, t)
    dx = np.empty(10)
    # Pose: the body-frame velocity turned into the earth frame; the heading turns at r.
    dx[0] = vx * math.cos(psi) - vy * math.sin(psi)
    dx[1] = vx * math.sin(psi) + vy * math.cos(psi)
    dx[2] = r
    # Newton in the rotating body frame: m (dvx/dt - r vy) = sum Fbx,
    # m (dvy/dt + r vx) = sum Fby.
    dx[3] = f["ax"] + r * vy
    dx[4] = f["ay"] - r * vx
    # Yaw: the moments of the wheels' body-frame forces about the CG, x_i Fby_i - y_i Fbx_i.
    dx[5] = sum(f["xi"][i] * f["Fby"][i] - f["yi"][i] * f["Fbx"][i] for i in range(4)) / c.Iz
    for i in range(4):
        # Wheel spin: the road's force turns the wheel through its rolling radius (a
        # braking force Fx < 0 spins it up), the brake torque slows it. The commanded
        # torque is limited to [0, T_max] and fades out linearly below omega_eps, so that
        # a locked wheel is not driven backwards.
        om = x[6 + i]
        Tb = min(max(Tdrv[i], 0.0), c.T_max)
        Tb_eff = Tb * min(max(om / c.omega_eps, -1.0), 1.0)
        dx[6 + i] = (-f["R"][i] * f["Fx"][i] - Tb_eff) / c.Iw
    return dx


def initial_state(c):
    """Straight ahead at v0 on the origin, every wheel rolling freely (omega = v0 / R0)."""
    x = np.zeros(10)
    x[3] = c.v0
    x[6:10] = c.v0 / c.R0
    return x


class Solution:
    """t (the requested instants up to the end), y (10 x len(t)), stop_time, stopped."""

    def __init__(self, t, y, stop_time, stopped, nfev):
        self.t, self.y, self.stop_time, self.stopped, self.nfev = t, y, stop_time, stopped, nfev


def simulate(c, t_eval, rtol=1e-9, atol=1e-10, method="Radau"):
    """Integrates from t = 0 to t_end, or to the instant the speed falls to v_stop.

    The integration is split at the instants where an input has a kink (the blow-out
    ramp's start and end, the brake ramp's start and end) so that the implicit method
    never steps over one. Returns the states at the t_eval instants before the end and
    at the end itself."""
    t_eval = np.asarray(t_eval, dtype=float)
    breaks = {0.0, c.t_end}
    if c.burst_wheel is not None:
        breaks |= {c.t0, c.t0 + c.burst_duration}
    breaks |= {c.t_brake, c.t_brake + c.t_ramp}
    breaks = sorted(b for b in breaks if 0.0 <= b <= c.t_end)

    def stop(t, x):
        # The run ends when the speed of the CG (not only vx: a sliding car still moves)
        # falls to v_stop.
        return np.hypot(x[3], x[4]) - c.v_stop
    stop.terminal = True
    stop.direction = -1

    x = initial_state(c)
    ts, ys, nfev = [], [], 0
    stop_time, stopped = c.t_end, False
    for a, b in zip(breaks[:-1], breaks[1:]):
        sel = t_eval[(t_eval >= a) & (t_eval < b)] if b < c.t_end else \
            t_eval[(t_eval >= a) & (t_eval <= b)]
        sol = solve_ivp(lambda t, y: derivative(c, t, y), (a, b), x, method=method,
                        rtol=rtol, atol=atol, dense_output=True, events=stop)
        nfev += sol.nfev
        if sol.status == -1:
            raise RuntimeError(sol.message)
        end = sol.t[-1]
        sel = sel[sel <= end]
        if len(sel):
            ts.append(sel)
            ys.append(sol.sol(sel))
        x = sol.y[:, -1]
        if sol.status == 1:                       # the stop event ended the run
            stop_time, stopped = sol.t_events[0][0], True
            x = sol.y_events[0][0]
            break
    t = np.concatenate(ts + [[stop_time]])
    y = np.concatenate(ys + [x[:, None]], axis=1)
    if len(t) > 1 and t[-2] == t[-1]:             # an instant requested exactly at the end
        t, y = t[:-1], np.delete(y, -2, axis=1)
    return Solution(t, y, stop_time, stopped, nfev)
