"""An independent re-implementation of the vehicle model's equations.

Plain numpy/scipy, written from the equations (not from the C++), to cross-check the
simulator: the 10-state two-track car (pose, body velocities, yaw rate, four wheel
spins), the brush tyre, the load transfer with its algebraic loop solved at every
evaluation, the regularised brake torque, the blow-out's linear parameter ramp and the
driver's brake ramp, integrated by scipy's implicit Radau method at a tight tolerance.
The run ends at t_end or when the speed sqrt(vx^2 + vy^2) falls to v_stop.

Beyond the paper configuration (each off by default, which leaves the paper's car):
the rolling-resistance torque with its own blow-out ratio, aerodynamic drag, the front
share of the lateral load transfer, the Magic Formula tyre (PAC2002, steady state, read
from a .tir file, mirrored on the side opposite its TYRESIDE, the blow-out acting on its
scaling factors) on either axle, and the road's friction factor.

Not here: a controller, roads other than straight, steering other than a constant angle.

    from reference_model import PaperCar, simulate, read_tir
    sol = simulate(PaperCar(burst_wheel=0), t_eval=np.arange(0, 15, 0.01))
    sol.t, sol.y, sol.stop_time
    mf = read_tir("data/tyres/pac2002_commonroad.tir")
    sol = simulate(PaperCar(burst_wheel=2, tyre=(mf, mf)), t_eval=...)
"""
import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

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
    # ktx / kty scale LKX / LKY of a Magic Formula tyre, mu its LMUX and LMUY, rr the
    # rolling resistance coefficient; a has no Magic Formula counterpart.
    ratio: dict = field(default_factory=lambda: {
        "ktx": 0.08, "kty": 0.10, "R": 2.0 / 3.0, "a": 2.0, "mu": 20.0, "rr": 1.0})
    # Driver: brake ramp from t_brake over t_ramp to T_front / T_rear per wheel.
    t_brake: float = 1.5
    t_ramp: float = 0.2
    T_front: float = 700.0
    T_rear: float = 350.0
    delta: float = 0.0           # front steer angle (constant)
    v0: float = 100.0 / 3.6      # initial speed
    t_end: float = 15.0
    v_stop: float = 0.5
    # Beyond the paper (the defaults are the paper's car).
    # Tyre model per axle (front, rear): None for the brush tyre above, or a Magic
    # Formula coefficient set from read_tir.
    tyre: tuple = (None, None)
    # Rolling radius per axle when set; None: R0 for a brush axle, the .tir's
    # UNLOADED_RADIUS for a Magic Formula one.
    R_axle: tuple = (None, None)
    # Rolling resistance coefficient per axle; None: 0 for a brush axle, the .tir's
    # QSY1 for a Magic Formula one.
    f_r: tuple = (None, None)
    CdA: float = 0.0             # drag area (m^2)
    rho: float = 1.2             # air density (kg/m^3)
    eps_f: object = None         # front share of the lateral load transfer; None: Lr / L
    friction_factor: float = 1.0  # the road's: multiplies every tyre's friction


def wheel_positions(c):
    """(x_i, y_i) of each wheel centre from the CG, body axes (x forward, y left)."""
    return ([c.Lf, c.Lf, -c.Lr, -c.Lr],
            [c.Tf / 2, -c.Tf / 2, c.Tr / 2, -c.Tr / 2])


def read_tir(path):
    """The coefficients of a .tir property file as one flat dict (KEY -> float, or str
    for quoted values), the section names dropped: '$' starts a comment, '[NAME]' a
    section, 'KEY = value' a coefficient. Scaling factors (L*) missing from the file are
    1, the other coefficients the model reads 0 (the required ones must be there)."""
    return read_tir_text(Path(path).read_text(), path)


def read_tir_text(text, name="<text>"):
    """read_tir of the file's text."""
    P = {}
    for line in text.splitlines():
        line = line.split("$", 1)[0].strip()
        if not line or line.startswith("["):
            continue
        key, value = (v.strip() for v in line.split("=", 1))
        value = value.strip("'\"")
        try:
            P[key.upper()] = float(value)
        except ValueError:
            P[key.upper()] = value
    for k in ("FNOMIN", "UNLOADED_RADIUS", "PCX1", "PDX1", "PKX1", "PCY1", "PDY1", "PKY1",
              "PKY2"):
        if k not in P:
            raise ValueError(f"{name}: {k} missing")
    for k in ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY",
              "LHY", "LVY", "LXAL", "LYKA", "LVYKA"):
        P.setdefault(k, 1.0)
    for k in _MF_COEFFICIENTS:
        P.setdefault(k, 0.0)
    P.setdefault("TYRESIDE", "LEFT")
    return P


# The coefficients magic_formula reads besides the scaling factors and the required ones.
_MF_COEFFICIENTS = (
    "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2",
    "RBX1", "RBX2", "RCX1", "REX1", "REX2", "RHX1",
    "PDY2", "PEY1", "PEY2", "PEY3", "PHY1", "PHY2", "PVY1", "PVY2",
    "RBY1", "RBY2", "RBY3", "RCY1", "REY1", "REY2", "RHY1", "RHY2", "RVY1", "RVY2", "RVY4",
    "RVY5", "RVY6", "QSY1")


def _sgn(v):
    return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


def _shape(B, C, E, x):
    """The Magic Formula's C atan(B x - E (B x - atan(B x)))."""
    return C * math.atan(B * x - E * (B * x - math.atan(B * x)))


def magic_formula(P, Fz, kappa, alpha, lkx=1.0, lky=1.0, lmu=1.0):
    """PAC2002 (MF 5.2) steady-state Fx, Fy (ISO-W: Fx forward, Fy to the left, kappa > 0
    driving, alpha > 0 when the wheel slides to its left) of the tyre the file
    describes, camber 0; lkx, lky, lmu multiply the file's LKX, LKY and LMUX, LMUY."""
    if Fz <= 0.0:
        return 0.0, 0.0
    LKX, LKY = P["LKX"] * lkx, P["LKY"] * lky
    LMUX, LMUY = P["LMUX"] * lmu, P["LMUY"] * lmu
    Fz0 = P["FNOMIN"] * P["LFZO"]
    dfz = (Fz - Fz0) / Fz0
    # Pure longitudinal slip.
    SHx = (P["PHX1"] + P["PHX2"] * dfz) * P["LHX"]
    kx = kappa + SHx
    Cx = P["PCX1"] * P["LCX"]
    Dx = (P["PDX1"] + P["PDX2"] * dfz) * LMUX * Fz
    Ex = min((P["PEX1"] + P["PEX2"] * dfz + P["PEX3"] * dfz * dfz) *
             (1.0 - P["PEX4"] * _sgn(kx)) * P["LEX"], 1.0)
    Kx = Fz * (P["PKX1"] + P["PKX2"] * dfz) * math.exp(P["PKX3"] * dfz) * LKX
    Bx = Kx / (Cx * Dx)
    SVx = Fz * (P["PVX1"] + P["PVX2"] * dfz) * P["LVX"] * LMUX
    Fx0 = Dx * math.sin(_shape(Bx, Cx, Ex, kx)) + SVx
    # Pure lateral slip.
    SHy = (P["PHY1"] + P["PHY2"] * dfz) * P["LHY"]
    ay = alpha + SHy
    Cy = P["PCY1"] * P["LCY"]
    muy = (P["PDY1"] + P["PDY2"] * dfz) * LMUY
    Dy = muy * Fz
    Ey = min((P["PEY1"] + P["PEY2"] * dfz) * (1.0 - P["PEY3"] * _sgn(ay)) * P["LEY"], 1.0)
    Ky = P["PKY1"] * Fz0 * math.sin(2.0 * math.atan(Fz / (P["PKY2"] * Fz0))) * LKY
    By = Ky / (Cy * Dy)
    SVy = Fz * (P["PVY1"] + P["PVY2"] * dfz) * P["LVY"] * LMUY
    Fy0 = Dy * math.sin(_shape(By, Cy, Ey, ay)) + SVy
    # Combined slip: Fx weighted by the slip angle, Fy by the slip ratio.
    SHxa = P["RHX1"]
    Bxa = P["RBX1"] * math.cos(math.atan(P["RBX2"] * kappa)) * P["LXAL"]
    Cxa, Exa = P["RCX1"], P["REX1"] + P["REX2"] * dfz
    Gxa = math.cos(_shape(Bxa, Cxa, Exa, alpha + SHxa)) / math.cos(_shape(Bxa, Cxa, Exa, SHxa))
    SHyk = P["RHY1"] + P["RHY2"] * dfz
    Byk = P["RBY1"] * math.cos(math.atan(P["RBY2"] * (alpha - P["RBY3"]))) * P["LYKA"]
    Cyk, Eyk = P["RCY1"], P["REY1"] + P["REY2"] * dfz
    Gyk = math.cos(_shape(Byk, Cyk, Eyk, kappa + SHyk)) / math.cos(_shape(Byk, Cyk, Eyk, SHyk))
    DVyk = muy * Fz * (P["RVY1"] + P["RVY2"] * dfz) * math.cos(math.atan(P["RVY4"] * alpha))
    SVyk = DVyk * math.sin(P["RVY5"] * math.atan(P["RVY6"] * kappa)) * P["LVYKA"]
    return Gxa * Fx0, Gyk * Fy0 + SVyk


def mf_tyre(P, Fz, sx, sy, left, lkx=1.0, lky=1.0, lmu=1.0):
    """A Magic Formula tyre on the car: our slips (sx > 0 braking, sy the tangent of the
    slip angle) in the file's convention, kappa = -sx and alpha = atan(sy); a tyre on
    the side opposite the file's TYRESIDE is its mirror image, Fx(kappa, -alpha) and
    -Fy(kappa, -alpha)."""
    kappa, alpha = -sx, math.atan(sy)
    if left == (P["TYRESIDE"].upper() == "LEFT"):
        return magic_formula(P, Fz, kappa, alpha, lkx, lky, lmu)
    fx, fy = magic_formula(P, Fz, kappa, -alpha, lkx, lky, lmu)
    return fx, -fy


def tyre_parameters(c, t):
    """Per-wheel parameters at time t, a dict of lists: ktx, kty, a, mu (the brush
    tyre's; mu includes the road's friction factor), lkx, lky, lmu (a Magic Formula
    tyre's multipliers of LKX, LKY and LMUX = LMUY; lmu includes the road's factor), R
    and f_r. All are nominal, except the burst wheel's, which move linearly from
    nominal to nominal * ratio over the burst duration from the onset, and stay there."""
    axle = (0, 0, 1, 1)
    R_nom = [c.R_axle[k] if c.R_axle[k] is not None else
             (c.R0 if c.tyre[k] is None else c.tyre[k]["UNLOADED_RADIUS"]) for k in (0, 1)]
    fr_nom = [c.f_r[k] if c.f_r[k] is not None else
              (0.0 if c.tyre[k] is None else c.tyre[k].get("QSY1", 0.0)) for k in (0, 1)]
    q = dict(
        ktx=[c.ktx0[k] for k in axle], kty=[c.kty0[k] for k in axle], a=[c.a0] * 4,
        mu=[c.mu0 * c.friction_factor] * 4, lkx=[1.0] * 4, lky=[1.0] * 4,
        lmu=[c.friction_factor] * 4, R=[R_nom[k] for k in axle], f_r=[fr_nom[k] for k in axle])
    if c.burst_wheel is not None:
        # Burst progress: 0 before the onset, 1 after the ramp, linear in between.
        p = min(max((t - c.t0) / c.burst_duration, 0.0), 1.0)
        i = c.burst_wheel
        # Each parameter: q = q0 (1 + (ratio - 1) p).
        for name, key in [("ktx", "ktx"), ("kty", "kty"), ("R", "R"), ("a", "a"),
                          ("mu", "mu"), ("lkx", "ktx"), ("lky", "kty"), ("lmu", "mu"),
                          ("f_r", "rr")]:
            q[name][i] *= 1.0 + (c.ratio.get(key, 1.0) - 1.0) * p
    return q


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
    to the right-hand wheels, the front axle taking the share eps_f of it and the rear
    1 - eps_f (by default eps_f = Lr / L: in proportion to the static axle loads)."""
    L = c.Lf + c.Lr
    eps_f = c.Lr / L if c.eps_f is None else c.eps_f
    st = static_loads(c)
    lon = c.m * ax * c.h / (2 * L)                     # per wheel: front loses, rear gains
    lat_f = eps_f * c.m * ay * c.h / c.Tf              # per front wheel: right gains
    lat_r = (1.0 - eps_f) * c.m * ay * c.h / c.Tr      # per rear wheel: right gains
    return [st[0] - lon - lat_f, st[1] - lon + lat_f, st[2] + lon - lat_r, st[3] + lon + lat_r]


def drag(c, vx, vy):
    """Aerodynamic drag on the body, body frame: 0.5 rho CdA v^2 against the velocity of
    the CG, no moment."""
    v = math.hypot(vx, vy)
    if v == 0.0:
        return 0.0, 0.0
    F = 0.5 * c.rho * c.CdA * v * v
    return -F * vx / v, -F * vy / v


def forces(c, t, x, tol=1e-12, max_iter=200):
    """Tyre forces (wheel frame and body frame), loads, slips, drag, rolling-resistance
    torques and CG accelerations.

    The loads depend on the CG accelerations, which depend on the tyre forces, which
    depend on the loads: an algebraic loop, solved here at every evaluation until no
    load changes by more than a relative 1e-10 in one more pass round the loop."""
    vx, vy, r = x[3], x[4], x[5]
    om = x[6:10]
    q = tyre_parameters(c, t)
    R = q["R"]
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
    Fax, Fay = drag(c, vx, vy)
    tyre = [c.tyre[0], c.tyre[0], c.tyre[1], c.tyre[1]]

    def resolve(Fz):
        Fx, Fy, Fbx, Fby = [0.0] * 4, [0.0] * 4, [0.0] * 4, [0.0] * 4
        for i in range(4):
            if tyre[i] is None:
                Fx[i], Fy[i] = brush(sx[i], sy[i], Fz[i], q["ktx"][i], q["kty"][i], q["a"][i],
                                     q["mu"][i])
            else:
                Fx[i], Fy[i] = mf_tyre(tyre[i], Fz[i], sx[i], sy[i], left=i in (0, 2),
                                       lkx=q["lkx"][i], lky=q["lky"][i], lmu=q["lmu"][i])
            # The wheel-frame force turned into the body frame by the steer angle.
            Fbx[i] = Fx[i] * cd[i] - Fy[i] * sd[i]
            Fby[i] = Fx[i] * sd[i] + Fy[i] * cd[i]
        # CG accelerations: the resultant external force (tyres and drag) over the mass.
        return Fx, Fy, Fbx, Fby, (sum(Fbx) + Fax) / c.m, (sum(Fby) + Fay) / c.m

    # The loop in the two accelerations a = (ax, ay), which fix the loads: find a with
    # a = G(a), G(a) the accelerations of the tyre forces at the loads of a. Plain
    # iteration a <- G(a) converges (the loads' effect on the forces is small), but
    # slowly with the Magic Formula, whose forces grow with the load at any slip; so
    # quasi-Newton steps a <- a - H (a - G(a)), H an estimate of the inverse Jacobian of
    # a - G(a) updated by Broyden's rule from the iterates (H = I is the plain iteration).
    # Both a and H start from the previous call's (a = 0 and H = I at the first); the
    # result is the same to the tolerance, the stopping rule being that of the plain
    # iteration: no load changes by more than a relative tol.
    a = getattr(c, "_loop_acc", (0.0, 0.0))
    H = getattr(c, "_loop_H", [[1.0, 0.0], [0.0, 1.0]])
    F_prev = s_prev = None
    for k in range(max_iter):
        Fz = loads(c, *a)
        Fx, Fy, Fbx, Fby, gx, gy = resolve(Fz)
        change = max(abs(p - q) for p, q in zip(loads(c, gx, gy), Fz))
        if change <= tol * max(abs(v) for v in Fz):
            break
        F = (a[0] - gx, a[1] - gy)
        if F_prev is not None:
            # Broyden's update of the inverse: H += (s - H y) s^T H / (s^T H y).
            y = (F[0] - F_prev[0], F[1] - F_prev[1])
            Hy = (H[0][0] * y[0] + H[0][1] * y[1], H[1][0] * y[0] + H[1][1] * y[1])
            sH = (s_prev[0] * H[0][0] + s_prev[1] * H[1][0],
                  s_prev[0] * H[0][1] + s_prev[1] * H[1][1])
            den = s_prev[0] * Hy[0] + s_prev[1] * Hy[1]
            if abs(den) > 1e-300:
                u = ((s_prev[0] - Hy[0]) / den, (s_prev[1] - Hy[1]) / den)
                H = [[H[0][0] + u[0] * sH[0], H[0][1] + u[0] * sH[1]],
                     [H[1][0] + u[1] * sH[0], H[1][1] + u[1] * sH[1]]]
        if k == 20:                  # not converging fast: back to the plain iteration
            H = [[1.0, 0.0], [0.0, 1.0]]
        s_prev = (-(H[0][0] * F[0] + H[0][1] * F[1]), -(H[1][0] * F[0] + H[1][1] * F[1]))
        F_prev = F
        a = (a[0] + s_prev[0], a[1] + s_prev[1])
    else:
        raise RuntimeError(f"load transfer loop did not converge at t = {t}")
    c._loop_acc, c._loop_H = (gx, gy), H
    ax, ay = gx, gy
    # Rolling resistance: a torque against the spin, f_r Fz R, faded out below omega_eps
    # like the brake torque.
    Trr = [q["f_r"][i] * max(Fz[i], 0.0) * R[i] * min(max(om[i] / c.omega_eps, -1.0), 1.0)
           for i in range(4)]
    return dict(Fx=Fx, Fy=Fy, Fbx=Fbx, Fby=Fby, Fz=Fz, R=R, sx=sx, sy=sy, Trr=Trr,
                Fax=Fax, Fay=Fay, ax=ax, ay=ay, xi=xi, yi=yi)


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
        dx[6 + i] = (-f["R"][i] * f["Fx"][i] - Tb_eff - f["Trr"][i]) / c.Iw
    return dx


def initial_state(c):
    """Straight ahead at v0 on the origin, every wheel rolling freely (omega = v0 / R,
    its nominal rolling radius)."""
    x = np.zeros(10)
    x[3] = c.v0
    x[6:10] = [c.v0 / R for R in tyre_parameters(c, -math.inf)["R"]]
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
    # A copy of the car, so that the load loop's warm start (kept on the car) begins
    # anew: the run does not depend on what was evaluated before it.
    c = dataclasses.replace(c)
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
