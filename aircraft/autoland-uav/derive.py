"""Derive and write the JSBSim model ``autoland-uav`` (a ~30 kg tactical fixed-wing UAV).

Run ``python aircraft/autoland-uav/derive.py`` to regenerate ``autoland-uav.xml``,
``Engines/autoland-uav-motor.xml`` and ``Engines/autoland-uav-prop.xml`` beside this file and print the
derived figures.  The XML files are the artefact; edit the numbers here, not there.

Every number below says where it comes from.  Methods:

* geometry: chosen for a 30 kg, 3.3 m span tactical UAV (aspect ratio 9);
* mass and inertia: component build-up (masses of typical parts of this class), checked
  against Roskam's non-dimensional radii of gyration (Airplane Design V, single-engine
  propeller aircraft: Rx ~ 0.25, Ry ~ 0.38, Rz ~ 0.39);
* wing: Prandtl lifting line (Glauert series, 60 terms) for lift slope, span loading,
  aileron and flap increments, roll damping and induced yaw terms;
* tail and fuselage terms: DATCOM/Raymer ("Aircraft Design: A Conceptual Approach",
  ch. 12 and 16) and Etkin and Reid ("Dynamics of Flight", ch. 5) textbook estimates;
* propeller: Beard & McLain's published quadratic fits C_T(J), C_Q(J) for the Aerosonde
  propeller ("Small Unmanned Aircraft", 2nd-edition supplement, ch. 4), used as the shape of a
  geometrically similar 24x12 prop; cross-checks against the Aerosonde table (B+M App. E) are
  noted where relevant.

All lengths are metres, masses kilograms, angles radians unless a name says ``deg``.
"""

# The XML templates below are kept one element per line, so long lines are allowed here.
# ruff: noqa: E501

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
G0 = 9.80665
RHO0 = 1.225
FT = 0.3048

# ----------------------------------------------------------------------------------------
# Geometry (structural frame: x aft from the propeller plane, y right, z up from the thrust
# line, which is the fuselage axis).
# ----------------------------------------------------------------------------------------
B = 3.30  # wing span
C = 0.3636  # chord (rectangular planform, so MAC = chord)
S = B * C  # 1.20 m^2
AR = B * B / S  # 9.08
X_LE = 0.80  # wing leading edge station
Z_WING = 0.13  # wing chord plane above the thrust line (shoulder/high wing)
DIHEDRAL = math.radians(5.0)
H_CG_MAC = 0.30  # design CG at 30 % MAC
A0_2D = 5.9  # section lift slope, NACA 4415-class at Re 4e5-8e5 (Abbott & von Doenhoff ~0.1/deg)
ALPHA0_2D = math.radians(-4.0)  # section zero-lift angle, 4 % camber
INCIDENCE = 0.0  # wing incidence to the thrust line

# Horizontal tail: tail volume 0.50 (Raymer table 6.4: 0.5 is typical of homebuilt/UAV class).
HT_CHORD = 0.18
HT_X_LE = 2.36
HT_Z = 0.0
V_H = 0.50
# Vertical tail: tail volume 0.040 (Raymer table 6.4, GA single engine 0.04).
VT_CHORD = 0.266
VT_HEIGHT = 0.40
VT_X_LE = 2.33
V_V = 0.040
ZV = 0.22  # fin centre of pressure above the CG (fin root at the boom, 40 % of height)

# Control surfaces (spanwise stations y, m, on each semi-span).
FLAP_Y = (0.12, 0.85)  # plain flap, cf/c = 0.25
AIL_IN_Y = (0.85, 1.20)  # inner aileron section, cf/c = 0.20
AIL_OUT_Y = (1.20, 1.55)  # outer aileron section, cf/c = 0.20
FLAP_MAX_DEG = 30.0
# Airbrakes (glider style: plates rising from the upper and lower surfaces at 45 % chord, ahead
# of the flaps). Sized for the design turbulence (sigma_w = 2 m/s, L = 300 m down to the
# ground): with idle thrust at 24 m/s the aircraft must hold a 3 deg glide path in a steady
# 4 m/s updraft (2 sigma), i.e. sink 5.3 m/s through the air, L/D 4.5, which needs
# dCD ~ 0.07 over the flapped approach polar. Plate height 12 % chord, as on sailplanes.
BRAKE_Y = (0.25, 0.80)
BRAKE_HEIGHT = 0.045  # each plate, above and below the wing
BRAKE_PLATE_CD = 1.0  # drag of a plate normal to the flow in the wing's boundary layer
# Section lift lost behind fully open plates: the separated wake decambers the section;
# sailplane airbrake data put it at a third of the approach section lift (cl ~ 1.2 with flap).
BRAKE_DCL_SECTION = -0.40
BRAKE_TIME_S = 0.5  # servo travel closed -> open
AIL_MAX_DEG = 15.0
ELEV_MAX_DEG = 25.0
RUD_MAX_DEG = 25.0

# Fuselage pod: 0.05 .. 1.65 m, diameter 0.22 m; tail boom 1.55 .. 2.55 m.
FUS_D = 0.22
FUS_L = 1.60

# Propulsion
P_MAX = 3500.0  # motor shaft power [W]
Q_MAX = 8.0  # ESC current limit expressed as shaft torque [N m]
P_START = 0.05  # break-away power at zero RPM [W]


def tau_plain(cf_c: float) -> float:
    """Plain-flap effectiveness d(alpha)/d(delta), thin-aerofoil theory times 0.85 (DATCOM
    empirical correction for real-fluid effects, Etkin and Reid fig. 2.20 / Raymer fig. 16.7)."""
    th = math.acos(2 * cf_c - 1)
    return 0.85 * (1 - (th - math.sin(th)) / math.pi)


def k_large(delta_deg: float) -> float:
    """Large-deflection efficiency of a plain flap (DATCOM fig. 6.1.1.1-40 trend, cf/c 0.2-0.4):
    1 up to 10 deg, then falling to ~0.62 at 30 deg."""
    d = abs(delta_deg)
    return float(np.interp(d, [0, 10, 15, 20, 25, 30, 40], [1, 1, 0.9, 0.8, 0.71, 0.62, 0.5]))


# ----------------------------------------------------------------------------------------
# Mass build-up.  (name, mass kg, x, y, z, own Ixx, Iyy, Izz about the part's centroid)
# ----------------------------------------------------------------------------------------
def mass_items(x_batt: float, x_main: float):
    wing_m = 5.2
    return [
        # 24x12 wooden/composite prop with hub and spinner, 0.25 kg: Ixx = m D^2/12 about the
        # shaft (slender blade), about half of that transverse
        ("propeller 24x12 + spinner", 0.25, 0.02, 0, 0, 0.0077, 0.0039, 0.0039),
        ("motor 3.5 kW outrunner", 0.85, 0.08, 0, 0, 0.0006, 0.0005, 0.0005),
        ("ESC + cooling duct", 0.30, 0.20, 0, 0, 0, 0, 0),
        ("nose gear, steering servo", 0.55, 0.24, 0, -0.25, 0.002, 0.004, 0.002),
        ("EO/IR + SWIR gimbal payload", 3.00, 0.38, 0, -0.10, 0.01, 0.01, 0.01),
        # two 12S LiPo packs, box 0.35 x 0.14 x 0.12 m
        ("battery (2 x 12S)", 9.50, x_batt, 0, -0.03, 9.5 * (0.14**2 + 0.12**2) / 12,
         9.5 * (0.35**2 + 0.12**2) / 12, 9.5 * (0.35**2 + 0.14**2) / 12),
        ("avionics, datalink, GNSS/IMU", 1.60, 1.10, 0, 0.0, 0, 0, 0),
        # thin composite shell: Ixx = m r^2, Iyy = Izz = m (L^2/12 + r^2/2)
        ("fuselage pod shell", 3.40, 0.85, 0, 0.0, 3.40 * 0.11**2,
         3.40 * (FUS_L**2 / 12 + 0.11**2 / 2), 3.40 * (FUS_L**2 / 12 + 0.11**2 / 2)),
        # wing with flaps, 4 aileron sections, 6 servos; uniform along the span (conservative)
        ("wing (incl. surfaces, servos)", wing_m, X_LE + 0.40 * C, 0,
         Z_WING + B / 4 * math.tan(DIHEDRAL),
         wing_m * B**2 / 12, wing_m * C**2 / 12, wing_m * (B**2 + C**2) / 12),
        # bow leg + 2 wheels with brakes; wheels at y = +-0.38
        ("main gear", 1.50, x_main, 0, -0.25, 0.6 * 0.38**2 + 0.9 * 0.76**2 / 12, 0.01,
         0.6 * 0.38**2 + 0.9 * 0.76**2 / 12),
        ("tail boom (CFRP tube)", 0.70, 2.05, 0, 0.0, 0, 0.70 / 12, 0.70 / 12),
        ("horizontal tail + elevator servo", 0.85, HT_X_LE + 0.4 * HT_CHORD, 0, HT_Z,
         0.85 * 0.81**2 / 12, 0.003, 0.85 * 0.81**2 / 12),
        ("vertical tail + rudder servo", 0.55, VT_X_LE + 0.4 * VT_CHORD, 0, 0.25,
         0.55 * VT_HEIGHT**2 / 12, 0.55 * VT_HEIGHT**2 / 12, 0.004),
        ("harness, connectors, recovery chute, misc", 1.80, 0.95, 0, 0.0, 0, 0, 0),
    ]


def build_mass():
    x_cg_target = X_LE + H_CG_MAC * C
    x_main = x_cg_target + 0.13
    # solve battery station for the target CG (mass balance is linear in x_batt)
    items = mass_items(0.0, x_main)
    m = sum(i[1] for i in items)
    mx = sum(i[1] * i[2] for i in items)
    x_batt = (x_cg_target * m - mx) / 9.50
    items = mass_items(x_batt, x_main)
    xc = sum(i[1] * i[2] for i in items) / m
    zc = sum(i[1] * i[4] for i in items) / m
    ixx = iyy = izz = ixz = 0.0
    for _, mi, x, y, z, ox, oy, oz in items:
        dx, dy, dz = x - xc, y - 0.0, z - zc
        ixx += mi * (dy * dy + dz * dz) + ox
        iyy += mi * (dx * dx + dz * dz) + oy
        izz += mi * (dx * dx + dy * dy) + oz
        # JSBSim's ixz is -integral(x z dm) in its structural frame (x aft, z up) equal to
        # the body-axis product with x fwd, z down... use body axes: xb = -dx, zb = -dz
        ixz += mi * (-dx) * (-dz)
    return dict(items=items, m=m, xc=xc, zc=zc, x_batt=x_batt, x_main=x_main,
                ixx=ixx, iyy=iyy, izz=izz, ixz=ixz)


# ----------------------------------------------------------------------------------------
# Lifting line (Prandtl / Glauert) on the rectangular wing.
# ----------------------------------------------------------------------------------------
class LiftingLine:
    def __init__(self, n_terms: int = 60):
        self.n = np.arange(1, n_terms + 1)
        self.th = np.linspace(0, np.pi, n_terms + 2)[1:-1]
        self.y = -0.5 * B * np.cos(self.th)
        mu = A0_2D * C / (4 * B)
        self.mu = mu
        sn = np.sin(np.outer(self.th, self.n))
        self.sn = sn
        self.M = sn * (mu * self.n[None, :] + np.sin(self.th)[:, None])
        self.w = 0.5 * B * np.sin(self.th) * (np.pi / (n_terms + 1))

    def solve(self, alpha):
        A = np.linalg.solve(self.M, self.mu * alpha * np.sin(self.th))
        cl = 2 * B * (self.sn @ A) * 2 / C
        ai = (self.sn @ (self.n * A)) / np.sin(self.th)
        CL = np.sum(cl * C * self.w) / S
        Cl = -np.sum(self.y * cl * C * self.w) / (S * B)  # + = right wing down
        return cl, ai, CL, Cl

    def yaw(self, cl, ai, tilt=0.0):
        cd = cl * (ai - tilt)
        Cn = np.sum(self.y * cd * C * self.w) / (S * B)  # + = nose right
        CDi = np.sum(cd * C * self.w) / S
        return Cn, CDi

    def mask(self, rng, side=None):
        m = (np.abs(self.y) >= rng[0]) & (np.abs(self.y) <= rng[1])
        if side == "L":
            m &= self.y < 0
        elif side == "R":
            m &= self.y > 0
        return m.astype(float)


def wing_derivatives():
    ll = LiftingLine()
    one = np.ones_like(ll.th)
    cl, ai, CLa, _ = ll.solve(one)
    _, CDi = ll.yaw(cl, ai)
    e_inv = CLa**2 / (math.pi * AR * CDi)
    out = dict(CLa_w=CLa, e_inv=e_inv)
    tau_f = tau_plain(0.25)
    _, _, dCL_flap_lin, _ = ll.solve(tau_f * ll.mask(FLAP_Y))
    out["tau_flap"] = tau_f
    out["dCL_flap_per_rad"] = dCL_flap_lin
    tau_a = tau_plain(0.20)
    out["tau_ail"] = tau_a
    for name, rng in (("in", AIL_IN_Y), ("out", AIL_OUT_Y)):
        anti = tau_a * (ll.mask(rng, "L") - ll.mask(rng, "R"))
        _, _, _, Cl = ll.solve(anti)
        out[f"Clda_{name}"] = Cl
        # induced (adverse) yaw per unit CL: superpose a symmetric load CL = 1
        a_sym = one * (1.0 / CLa)
        eps = 0.01
        cl1, ai1, _, _ = ll.solve(a_sym + eps * anti)
        cl0, ai0, _, _ = ll.solve(a_sym)
        out[f"Cnda_{name}_per_CL"] = (ll.yaw(cl1, ai1)[0] - ll.yaw(cl0, ai0)[0]) / eps
    # roll damping and yaw due to roll (wing), per unit pb/2V
    pb2v = 0.01
    twist = pb2v * 2 / B * ll.y
    _, _, _, Clp = ll.solve(twist)
    out["Clp_w"] = Clp / pb2v
    a_sym = one * (1.0 / CLa)
    cl1, ai1, _, _ = ll.solve(a_sym + twist)
    cl0, ai0, _, _ = ll.solve(a_sym)
    out["Cnp_w_per_CL"] = (ll.yaw(cl1, ai1, tilt=twist)[0] - ll.yaw(cl0, ai0)[0]) / pb2v
    # dihedral: a sideslip beta raises the right-wing angle by beta*Gamma
    anti = ll.mask((0.0, B / 2), "R") - ll.mask((0.0, B / 2), "L")
    _, _, _, Cl_anti = ll.solve(anti)
    out["Clb_dihedral_per_rad_gamma"] = Cl_anti  # Cl per (beta*Gamma)
    return out


def helmbold(ar_eff: float, a0: float = A0_2D) -> float:
    """Helmbold/DATCOM lift slope of a straight wing of aspect ratio ar_eff."""
    k = a0 / (2 * math.pi)
    return 2 * math.pi * ar_eff / (2 + math.sqrt(4 + (ar_eff / k) ** 2))


def derive():
    mass = build_mass()
    w = wing_derivatives()
    xc = mass["xc"]
    h_cg = (xc - X_LE) / C
    d = dict(mass=mass, wing=w, h_cg=h_cg)

    # ---------------- longitudinal ----------------
    ht_x_ac = HT_X_LE + 0.25 * HT_CHORD
    lt = ht_x_ac - xc
    St = V_H * S * C / lt
    bt = St / HT_CHORD
    ar_t = bt * bt / St
    a_t = helmbold(ar_t)  # tail lift slope
    eta_t = 0.90  # tail dynamic-pressure ratio (Raymer 16.3: 0.9 for tails in the wake region)
    deda = 2 * w["CLa_w"] / (math.pi * AR)  # downwash gradient, elliptic approx (Etkin 2.4)
    CLa_wb = w["CLa_w"] * 1.0  # fuselage lift carry-over ~1 for d/b = 0.07 (DATCOM K_WB ~ 1)
    CLa = CLa_wb + eta_t * St / S * a_t * (1 - deda)
    # fuselage pitching moment (Raymer eq. 16.25, K_f ~ 0.010 for quarter chord at 30 % of
    # fuselage length; per degree)
    cma_fus = 0.010 * FUS_D**2 * 2.0 / (C * S) * 180 / math.pi
    x_ac = 0.25
    hn = (CLa_wb * x_ac + eta_t * St / S * a_t * (1 - deda) * (ht_x_ac - X_LE) / C
          - cma_fus) / CLa
    Cma = -CLa * (hn - h_cg)
    tau_e = tau_plain(0.40)  # elevator chord 40 % of tail chord
    CLde = eta_t * St / S * a_t * tau_e
    Cmde = -eta_t * V_H * a_t * tau_e
    Cmq = -2 * eta_t * V_H * a_t * lt / C - 0.5  # tail + wing/fuselage (Etkin 5.5; wing ~ -0.5)
    Cmadot = -2 * eta_t * V_H * a_t * lt / C * deda
    CLq = 2 * eta_t * V_H * a_t + 2 * w["CLa_w"] * (h_cg - 0.25)
    CLadot = 2 * eta_t * V_H * a_t * deda
    d.update(lt=lt, St=St, bt=bt, a_t=a_t, deda=deda, CLa=CLa, hn=hn, Cma=Cma, CLde=CLde,
             Cmde=Cmde, Cmq=Cmq, Cmadot=Cmadot, CLq=CLq, CLadot=CLadot, tau_e=tau_e,
             cma_fus=cma_fus)
    # zero-alpha lift: wing at alpha = 0 sits (INCIDENCE - ALPHA0_2D) above zero lift; tail at
    # -2 deg incidence with the downwash at alpha=0 -> small down-load.
    eps0 = 2 * (w["CLa_w"] * (INCIDENCE - ALPHA0_2D)) / (math.pi * AR)
    i_t = math.radians(-2.0)
    CL0_t = eta_t * St / S * a_t * (i_t - eps0)
    CL0 = w["CLa_w"] * (INCIDENCE - ALPHA0_2D) + CL0_t
    d["CL0"] = CL0
    # Cm0: wing section cm_c/4 (-0.09 for 4415) + tail down-load + wing lift ahead of CG
    cm_ac = -0.09
    Cm0 = (cm_ac + (CL0 - CL0_t) * (h_cg - 0.25) - eta_t * V_H * a_t * (i_t - eps0))
    d["Cm0"] = Cm0

    # flaps: lifting-line dCL times large-deflection factor
    flap_deg = [0.0, 10.0, 20.0, 30.0]
    dCL0 = [w["dCL_flap_per_rad"] * math.radians(f) * k_large(f) for f in flap_deg]
    # dCLmax: Raymer eq. 12.21, 0.9 dClmax (S_flapped/S); plain flap dClmax 0.9 at full
    # deflection, scaled with deflection like dCL0
    s_flapped = 2 * (FLAP_Y[1] - FLAP_Y[0]) * C / S
    dclmax_full = 0.9 * 0.9 * s_flapped
    dCLmax = [dclmax_full * x / dCL0[-1] for x in dCL0]
    # drag: Raymer eq. 12.61, dCD0 = 0.0144 (cf/c) (Sflapped/S) (delta_f - 10), plain flap
    dCD0 = [0.0144 * 0.25 * s_flapped * max(f - 10.0, 0.0) + 0.0001 * f for f in flap_deg]
    # pitching moment: section dcm_c/4 = -0.25 dcl x (thin aerofoil, cf/c 0.25 hinge) partly
    # offset by the lift increment ahead of the CG and by the extra downwash on the tail
    dCm = []
    for dcl in dCL0:
        deps = 2 * dcl / (math.pi * AR)
        dCm.append(-0.25 * dcl + dcl * (h_cg - 0.25) + eta_t * V_H * a_t * deps)
    d.update(flap_deg=flap_deg, dCL0=dCL0, dCLmax=dCLmax, dCD0=dCD0, dCm_flap=dCm,
             s_flapped=s_flapped)

    # airbrakes: four plates (upper and lower, both wings) of frontal area span x height; the
    # lift loss is the section decrement carried through the lifting line (the rest of the
    # span loses a little too, through the changed downwash)
    brake_area = 4 * (BRAKE_Y[1] - BRAKE_Y[0]) * BRAKE_HEIGHT
    dCD_brake = BRAKE_PLATE_CD * brake_area / S
    ll = LiftingLine()
    _, _, dCL_brake, _ = ll.solve((BRAKE_DCL_SECTION / A0_2D) * ll.mask(BRAKE_Y))
    d.update(brake_area=brake_area, dCD_brake=dCD_brake, dCL_brake=dCL_brake)

    # parasite drag build-up (Raymer 12.5, component method, V = 28 m/s, sea level)
    nu = 1.46e-5
    V = 28.0

    def cf_turb(re):
        return 0.455 / (math.log10(re) ** 2.58)

    comps = []
    re_w = V * C / nu
    cf_w = 0.8 * cf_turb(re_w) + 0.2 * 1.328 / math.sqrt(re_w)  # 20 % laminar run
    ff_w = (1 + 0.6 / 0.3 * 0.15 + 100 * 0.15**4) * 1.34 * (V / 340) ** 0.18
    comps.append(("wing", cf_w * ff_w * 2.04 * (S - FUS_D * C) / S))
    re_f = V * FUS_L / nu
    f = FUS_L / FUS_D
    comps.append(("fuselage pod", cf_turb(re_f) * (1 + 60 / f**3 + f / 400)
                  * math.pi * FUS_D * FUS_L * 0.8 / S))
    comps.append(("tail boom", cf_turb(V * 1.0 / nu) * 1.05 * math.pi * 0.05 * 1.0 / S))
    re_t = V * HT_CHORD / nu
    comps.append(("horizontal tail", cf_turb(re_t) * 1.2 * 2.04 * St / S))
    comps.append(("vertical tail", cf_turb(V * VT_CHORD / nu) * 1.2 * 2.04
                  * VT_CHORD * VT_HEIGHT / S))
    # fixed tricycle gear, D/q from Raymer table 12.6: wheel+tire 0.25 x frontal area,
    # flat spring leg ~1.0 x frontal area, round nose strut 1.2 x frontal area
    gear_dq = 3 * 0.25 * (0.10 * 0.035) + 2 * 1.0 * (0.30 * 0.010) + 1.2 * (0.25 * 0.012)
    comps.append(("fixed gear", gear_dq / S))
    comps.append(("gimbal ball (sphere CD 0.4, d 0.12 m)", 0.4 * math.pi * 0.06**2 / S))
    sub = sum(c_[1] for c_ in comps)
    comps.append(("leakage + protuberances (10 %)", 0.10 * sub))
    CD0 = sum(c_[1] for c_ in comps)
    # Oswald factor: Raymer eq. 12.48 for straight wings
    e = 1.78 * (1 - 0.045 * AR**0.68) - 0.64
    K = 1 / (math.pi * e * AR)
    d.update(drag_comps=comps, CD0=CD0, e=e, K=K)

    # ---------------- lateral-directional ----------------
    lv = VT_X_LE + 0.25 * VT_CHORD - xc
    Sv = V_V * S * B / lv
    ar_v = VT_HEIGHT**2 / Sv
    a_v = helmbold(1.55 * ar_v)  # end-plate effect of boom/HT (DATCOM fig. 5.3.1.1-22: ~1.55)
    eta_v = 1.0  # eta_v (1 + dsigma/dbeta), DATCOM 5.6.1.1 for a high wing ~ 1.0-1.1
    CYb_v = -a_v * eta_v * Sv / S
    CYb_fus = -2 * 1.5 * (math.pi * FUS_D**2 / 4) / S  # DATCOM 5.2.1.1, K_i ~1.5 high wing
    CYb_dih = -0.0001 * math.degrees(DIHEDRAL) * 57.3  # DATCOM 5.1.2.1
    CYb = CYb_v + CYb_fus + CYb_dih
    Cnb_v = -CYb_v * lv / B
    vol_fus = FUS_L * FUS_D**2 * 0.70
    Cnb_fus = -1.3 * vol_fus / (S * B)  # Raymer eq. 16.48, Df/Wf = 1
    Cnb_prop = -0.005  # tractor propeller side force (Raymer 16.4, small)
    Cnb = Cnb_v + Cnb_fus + Cnb_prop
    Clb_dih = w["Clb_dihedral_per_rad_gamma"] * DIHEDRAL
    Clb_hw = -1.2 * math.sqrt(AR) * (Z_WING / B) * (2 * FUS_D / B)  # Raymer eq. 16.58, per rad
    Clb_v = CYb_v * ZV / B
    Clb = Clb_dih + Clb_hw + Clb_v
    Clp = w["Clp_w"] + 2 * (ZV / B) ** 2 * CYb_v - 0.006  # wing (LL) + fin + HT
    CYp = 2 * (ZV / B) * CYb_v
    Cnp_v = 2 * (lv * ZV / B**2) * CYb_v
    CYr = -2 * (lv / B) * CYb_v
    Cnr_v = 2 * (lv / B) ** 2 * CYb_v
    Clr_v = -2 * (lv / B) * (ZV / B) * CYb_v
    tau_r = tau_plain(0.40)
    CYdr = a_v * eta_v * Sv / S * tau_r
    Cndr = -CYdr * lv / B
    Cldr = CYdr * ZV / B
    d.update(lv=lv, Sv=Sv, a_v=a_v, CYb=CYb, CYb_v=CYb_v, Cnb=Cnb, Clb=Clb, Clb_dih=Clb_dih,
             Clb_hw=Clb_hw, Clb_v=Clb_v, Clp=Clp, CYp=CYp, Cnp_v=Cnp_v, CYr=CYr,
             Cnr_v=Cnr_v, Clr_v=Clr_v, CYdr=CYdr, Cndr=Cndr, Cldr=Cldr, tau_r=tau_r,
             Cnb_fus=Cnb_fus)
    return d


# ----------------------------------------------------------------------------------------
# Tables
# ----------------------------------------------------------------------------------------
ALPHA_GRID = [-90, -45, -30, -24, -20, -18, -16, -14, -12, -10, -8, -6, -4, -2, 0, 2, 4, 6, 7,
              8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 24, 30, 45, 60, 90]
CLMAX_CLEAN = 1.25  # 3-D CLmax ~ 0.9 x section clmax 1.40 (Raymer eq. 12.15, straight wing)
CLMIN_CLEAN = -0.75
ROUND = math.radians(4.0)  # width of the rounded top of the lift curve


def cl_curve(alpha_deg: float, cl0: float, cla: float, clmax: float, clmin: float) -> float:
    a = math.radians(alpha_deg)
    lin = cl0 + cla * a
    fp = 1.2 * math.sin(a) * math.cos(a)  # flat plate post stall, CN = 1.2 sin(alpha)

    def side(lin_v, cmax, sign):
        # rounded top: quadratic from CLmax - cla*ROUND/2 to CLmax over ROUND
        a_s = (cmax - cl0) / cla + ROUND / 2 * sign  # stall angle (rad)
        a_a = a_s - ROUND * sign
        if sign * (a - a_a) <= 0:
            return lin_v
        if sign * (a - a_s) <= 0:
            return cmax - sign * cla / (2 * ROUND) * (a_s - a) ** 2
        da = sign * (a - a_s)
        drop = cmax * (1 - 0.22 * min(1.0, da / math.radians(3)))
        if da <= math.radians(3):
            return drop
        blend = min(1.0, (da - math.radians(3)) / math.radians(15))
        return drop + (fp - drop) * blend

    if a >= (0 - cl0) / cla:
        return side(lin, clmax, +1)
    return side(lin, clmin, -1)


def stall_alpha_deg(cl0, cla, clmax):
    return math.degrees((clmax - cl0) / cla + ROUND / 2)


# ----------------------------------------------------------------------------------------
# XML writers
# ----------------------------------------------------------------------------------------
def fmt(x: float, nd: int = 4) -> str:
    return f"{x:.{nd}f}"


def table1(var: str, rows, indent: str = "          ", nd: int = 4) -> str:
    s = [f"{indent}<table>", f"{indent}  <independentVar>{var}</independentVar>",
         f"{indent}  <tableData>"]
    for x, y in rows:
        s.append(f"{indent}    {x:10.4f} {y:12.{nd}f}")
    s += [f"{indent}  </tableData>", f"{indent}</table>"]
    return "\n".join(s)


def table2(rowvar, colvar, rowvals, colvals, fn, indent="          ", nd=4):
    s = [f"{indent}<table>",
         f'{indent}  <independentVar lookup="row">{rowvar}</independentVar>',
         f'{indent}  <independentVar lookup="column">{colvar}</independentVar>',
         f"{indent}  <tableData>",
         f"{indent}          " + "".join(f"{c:10.1f}" for c in colvals)]
    for r in rowvals:
        s.append(f"{indent}    {r:6.1f}" + "".join(f"{fn(r, c):10.{nd}f}" for c in colvals))
    s += [f"{indent}  </tableData>", f"{indent}</table>"]
    return "\n".join(s)


def main() -> None:  # noqa: C901 - one long, linear writer
    d = derive()
    m = d["mass"]
    w = d["wing"]
    print(f"mass {m['m']:.2f} kg, CG x={m['xc']:.3f} z={m['zc']:.3f} (h={d['h_cg']:.3f} MAC),"
          f" battery x={m['x_batt']:.3f}")
    print(f"Ixx={m['ixx']:.3f} Iyy={m['iyy']:.3f} Izz={m['izz']:.3f} Ixz={m['ixz']:.3f} kg m2")
    L_tot = 2.55
    rx = 2 * math.sqrt(m["ixx"] / m["m"]) / B
    ry = 2 * math.sqrt(m["iyy"] / m["m"]) / L_tot
    rz = 2 * math.sqrt(m["izz"] / m["m"]) / ((B + L_tot) / 2)
    print(f"Roskam radii: Rx={rx:.3f} Ry={ry:.3f} Rz={rz:.3f}")
    for k in ("CLa", "CL0", "Cm0", "hn", "Cma", "CLde", "Cmde", "Cmq", "Cmadot", "CLq", "CLadot",
              "St", "bt", "a_t", "deda", "lt", "CD0", "e", "K", "lv", "Sv", "a_v", "CYb", "Cnb",
              "Clb", "Clb_dih", "Clb_hw", "Clb_v", "Clp", "CYp", "Cnp_v", "CYr", "Cnr_v",
              "Clr_v", "CYdr", "Cndr", "Cldr", "cma_fus"):
        print(f"  {k:8s} = {d[k]: .4f}")
    for k, v in w.items():
        print(f"  wing {k:28s} = {v: .4f}")
    for name, v in d["drag_comps"]:
        print(f"  CD0 part {name:40s} {v:.4f}")
    print("  flap", d["flap_deg"], "dCL0", [round(x, 3) for x in d["dCL0"]], "dCLmax",
          [round(x, 3) for x in d["dCLmax"]], "dCD0", [round(x, 4) for x in d["dCD0"]],
          "dCm", [round(x, 4) for x in d["dCm_flap"]])
    print(f"  airbrakes: plates {d['brake_area']:.4f} m2, dCD {d['dCD_brake']:.4f},"
          f" dCL {d['dCL_brake']:.4f} at full travel")
    W = m["m"] * G0
    for i, f in enumerate(d["flap_deg"]):
        clmax = CLMAX_CLEAN + d["dCLmax"][i]
        vs = math.sqrt(2 * W / (RHO0 * S * clmax))
        print(f"  flap {f:4.0f}: CLmax {clmax:.3f} Vs(1g, no elevator) {vs:.2f} m/s,"
              f" alpha_stall {stall_alpha_deg(d['CL0'] + d['dCL0'][i], d['CLa'], clmax):.1f}")
    write_xml(d)


def write_xml(d) -> None:
    m = d["mass"]
    w = d["wing"]
    xc, zc = m["xc"], m["zc"]
    gear_h = 0.42  # wheel contact below the CG (unloaded struts)
    z_ground = zc - gear_h
    x_nose = 0.24
    x_main = m["x_main"]
    y_main = 0.38
    x_tail = 2.30
    z_tail = -0.05
    y_tip = B / 2
    x_tip = X_LE + 0.25 * C
    z_tip = Z_WING + y_tip * math.tan(DIHEDRAL)
    W = m["m"] * G0
    # static loads and springs (target ~2.3 cm static compression on the mains, ~1 cm nose)
    a_m = x_main - xc
    b_n = xc - x_nose
    n_nose = W * a_m / (a_m + b_n)
    n_main = (W - n_nose) / 2
    k_main = n_main / 0.023
    k_nose = n_nose / 0.010
    # damping: heave mode on the mains, zeta 0.55 in compression, 1.6 in rebound
    wn = math.sqrt(2 * k_main / m["m"])
    c_crit_each = m["m"] * wn  # = 2 m wn / 2 struts
    c_main, c_main_reb = 0.55 * c_crit_each, 1.6 * c_crit_each
    wn_n = math.sqrt(k_nose / (m["m"] * 0.3))  # ~30 % of the mass pitches onto the nose
    c_nose = 0.6 * 2 * m["m"] * 0.3 * wn_n
    c_nose_reb = 2.0 * c_nose
    gear = dict(n_nose=n_nose, n_main=n_main, k_main=k_main, k_nose=k_nose, c_main=c_main,
                c_main_reb=c_main_reb, c_nose=c_nose, c_nose_reb=c_nose_reb)
    print("gear", {k: round(v, 1) for k, v in gear.items()},
          f"tail-strike pitch {math.degrees(math.atan2(z_tail - z_ground, x_tail - x_main)):.1f}"
          f" deg, tip-strike bank {math.degrees(math.atan2(z_tip - z_ground, y_tip - y_main)):.1f}"
          f" deg, prop clearance {-(z_ground + 0.023) - 0.3048:.3f} m")

    cla, cl0 = d["CLa"], d["CL0"]
    flaps = d["flap_deg"]

    def dcl0(f):
        return float(np.interp(f, flaps, d["dCL0"]))

    def dclmax(f):
        return float(np.interp(f, flaps, d["dCLmax"]))

    def cl_tab(a, f):
        return cl_curve(a, cl0 + dcl0(f), cla, CLMAX_CLEAN + dclmax(f),
                        CLMIN_CLEAN + 0.3 * dcl0(f))

    def sep_tab(a, f):
        """Separated-flow drag: rises after stall to a flat plate (CD ~ 1.25 sin^2 alpha)."""
        cmax = CLMAX_CLEAN + dclmax(f)
        cmin = CLMIN_CLEAN + 0.3 * dcl0(f)
        a_s = stall_alpha_deg(cl0 + dcl0(f), cla, cmax)
        a_n = -stall_alpha_deg(-(cl0 + dcl0(f)), cla, -cmin)
        x = (a - a_s) / 8.0 if a > 0 else (a_n - a) / 8.0
        x = min(max(x, 0.0), 1.0)
        s = x * x * (3 - 2 * x)
        return 1.25 * math.sin(math.radians(a)) ** 2 * s + 0.0 * f

    def cd0_tab(a, f):
        return d["CD0"] + float(np.interp(f, flaps, d["dCD0"])) + sep_tab(a, f)

    def cm_alpha_tab(a):
        ar = math.radians(a)
        a_s = stall_alpha_deg(cl0, cla, CLMAX_CLEAN)
        brk = 0.0
        if a > a_s - 1:
            brk = -0.10 * min(1.0, (a - a_s + 1) / 5.0)
        return d["Cm0"] + d["Cma"] * math.sin(ar) + brk

    # ground effect: induced-drag factor phi = (16 h/b)^2 / (1 + (16 h/b)^2) (McCormick,
    # "Aerodynamics, Aeronautics and Flight Mechanics", eq. 9.63), lift-slope factor from the
    # Helmbold slope at the effective aspect ratio AR/phi.  h is the wing height: CG height
    # (aero/h_b-mac-ft * b, AERORP = CG) plus Z_WING - zc.
    ge_rows_d, ge_rows_l = [], []
    for hb in [0.0, 0.02, 0.05, 0.08, 0.10, 0.125, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.75, 1.0,
               1.5]:
        hw = hb + (Z_WING - zc) / B
        x = (16 * hw) ** 2
        phi = x / (1 + x)
        ge_rows_d.append((hb, phi))
        ge_rows_l.append((hb, helmbold(AR / phi) / helmbold(AR)))

    # ------------------------------------------------------------------ propeller
    D_in = 24.0
    J = np.round(np.arange(0.0, 1.201, 0.05), 3)
    ct = 0.09357 - 0.06044 * J - 0.1079 * J**2
    cq = 0.005230 + 0.004970 * J - 0.01664 * J**2
    cp = 2 * math.pi * cq
    prop_xml = f"""<?xml version="1.0"?>
<!--
  autoland-uav propeller: fixed-pitch 24x12-class two-blade propeller (written by derive.py).

  C_THRUST(J) and C_POWER(J) use the shape of Beard & McLain's published quadratic fits for
  the Aerosonde propeller (R. W. Beard, T. W. McLain, "Small Unmanned Aircraft", 2nd-edition
  supplement, ch. 4):  C_T = 0.09357 - 0.06044 J - 0.1079 J^2,
  C_Q = 0.005230 + 0.004970 J - 0.01664 J^2, C_P = 2 pi C_Q,  J = V/(n D).
  They are applied unchanged to a geometrically similar (P/D ~ 0.5) 24-inch propeller
  (non-dimensional coefficients do not depend on size apart from Reynolds effects).
  Peak efficiency J C_T/C_P ~ 0.81 at J ~ 0.5; thrust is zero at J = 0.69 and power at J = 0.73.
  Beyond J = 0.73 C_P < 0, so with the motor unpowered (throttle 0) the propeller windmills at
  J ~ 0.73 and gives a small drag, C_T ~ -0.008 (measured -1.4 N at 21 m/s and -3.5 N at
  30 m/s, at most 1.2 % of the weight).
  The fit is extrapolated to J = 1.2; JSBSim holds the end values beyond the table.

  Ixx: 24x12 wooden/composite blade with hub and spinner, 0.25 kg: m D^2 / 12 = 0.0077 kg m2,
  plus the outrunner bell ~0.0006 and spinner ~0.0003, rounded up to 0.010 kg m2.  Do not go
  below ~0.008: JSBSim's trim finds the propeller's steady state by explicit time marching
  with a 0.5 s step (FGPropulsion::GetSteadyState), which diverges at high power for a
  lighter propeller (checked at 0-40 m/s, throttle 0-1).  With the constant-power motor model
  the thrust then settles with a time constant of ~0.5-1 s after a throttle step.
-->
<propeller name="autoland-uav-prop">
  <ixx unit="KG*M2"> 0.010 </ixx>
  <diameter unit="IN"> {D_in:.1f} </diameter>
  <numblades> 2 </numblades>
  <gearratio> 1.0 </gearratio>
  <!-- Blade angle at 75 % radius of a P/D = 0.5 propeller: atan(0.5 / (0.75 pi)) = 12 deg.
       Equal min and max pitch keep it fixed-pitch (1-D tables); JSBSim uses the angle for
       the torque of a stopped propeller, which lets the airflow start it windmilling, so
       that JSBSim's trim can find the propeller's steady state from rest. -->
  <minpitch> 12 </minpitch>
  <maxpitch> 12 </maxpitch>
  <table name="C_THRUST" type="internal">
    <tableData>
""" + "\n".join(f"      {j:6.3f} {c:9.5f}" for j, c in zip(J, ct, strict=True)) + """
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
""" + "\n".join(f"      {j:6.3f} {c:9.5f}" for j, c in zip(J, cp, strict=True)) + """
    </tableData>
  </table>
</propeller>
"""
    (HERE / "Engines").mkdir(exist_ok=True)
    (HERE / "Engines" / "autoland-uav-prop.xml").write_text(prop_xml)

    motor_xml = f"""<?xml version="1.0"?>
<!--
  autoland-uav motor: brushless outrunner + ESC, 3.5 kW maximum shaft power (written by
  derive.py).  JSBSim's electric engine gives shaft power = throttle x max power, whatever the
  RPM; there is no fuel, mixture or magneto logic.  3.5 kW gives a static thrust of ~147 N
  (T/W ~ 0.50) with the 24-inch propeller and needs ~1.0 kW in cruise at 30 m/s.
-->
<electric_engine name="autoland-uav-motor">
  <power unit="WATTS"> {P_MAX:.1f} </power>
</electric_engine>
"""
    (HERE / "Engines" / "autoland-uav-motor.xml").write_text(motor_xml)

    # ------------------------------------------------------------------ aircraft
    wt = m["m"]
    cd0_str = ", ".join(f"{n} {v:.4f}" for n, v in d["drag_comps"])
    a_st = [stall_alpha_deg(cl0 + dcl0(f), cla, CLMAX_CLEAN + dclmax(f)) for f in flaps]
    inner, outer = w["Clda_in"], w["Clda_out"]
    ail_rad = math.radians(AIL_MAX_DEG)

    def cl_w_fn(a, f):
        return cl_tab(a, f)

    def cd_fn(a, f):
        return cd0_tab(a, f)

    ge_l = "\n".join(f"            {h:6.3f} {v:8.4f}" for h, v in ge_rows_l)
    ge_d = "\n".join(f"            {h:6.3f} {v:8.4f}" for h, v in ge_rows_d)
    eff = [0, 5, 10, 15, 20, 25, 30]

    def eff_rows(maxdeg):
        rows = []
        for dd in [-maxdeg] + [-x for x in reversed(eff) if 0 < x < maxdeg] + \
                  [x for x in eff if x < maxdeg] + [maxdeg]:
            rows.append((math.radians(dd), math.radians(dd) * k_large(dd)))
        return rows

    def eff_table(prop, maxdeg, indent):
        return table1(prop, eff_rows(maxdeg), indent=indent, nd=5)

    cm_rows = [(a, cm_alpha_tab(a)) for a in ALPHA_GRID]
    flap_cols = [0.0, 10.0, 20.0, 30.0]

    xml = f"""<?xml version="1.0"?>
<!--
  autoland-uav: a ~{wt:.0f} kg electric tactical fixed-wing UAV for the autoland simulator.

  WRITTEN BY derive.py (beside this file) - edit the numbers there and re-run it.
  Every coefficient below states its source.  Abbreviations:
    LL      Prandtl lifting line (Glauert series, 60 terms) on this wing, in derive.py;
    DATCOM  USAF Stability and Control DATCOM methods as summarised by Raymer
            ("Aircraft Design: A Conceptual Approach", 5th ed., ch. 12 and 16) and
            Etkin and Reid ("Dynamics of Flight", 3rd ed., ch. 5);
    B+M     Beard & McLain, "Small Unmanned Aircraft" (2012), App. E Aerosonde data, used as
            a plausibility check for a small UAV;
    c172x   the bundled JSBSim c172x model (same sign conventions, used as a cross-check).

  Sign conventions (identical to c172x, checked in JSBSim):
    fcs/aileron-cmd-norm  > 0  -> left surfaces trailing edge down, right up -> p > 0 (roll right)
    fcs/elevator-cmd-norm > 0  -> trailing edge down -> nose DOWN (q < 0)
    fcs/rudder-cmd-norm   > 0  -> trailing edge left  -> nose LEFT (r < 0)
    JSBSim's trim (simulation/do_simple_trim) writes the elevator into fcs/pitch-trim-cmd-norm,
    the aileron into fcs/aileron-cmd-norm and the rudder into fcs/rudder-cmd-norm.

  Frames: structural x aft from the propeller plane, y right, z up from the thrust line
  (fuselage axis), metres.  AERORP = CG = VRP, so all moment coefficients are about the CG.
-->
<fdm_config name="autoland-uav" version="2.0" release="ALPHA"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author>autoland project</author>
    <filecreationdate>2025-01-01</filecreationdate>
    <version>0.1</version>
    <description>Small tactical fixed-wing UAV: {wt:.1f} kg, 3.3 m span, tricycle gear,
      plain flaps, two-section ailerons, electric tractor propeller.</description>
    <note>Engineering estimate from textbook methods; not flight-test data.</note>
  </fileheader>

  <metrics>
    <!-- rectangular wing: b = {B} m, c = {C} m, S = b c, aspect ratio {AR:.2f} -->
    <wingarea unit="M2"> {S:.4f} </wingarea>
    <wingspan unit="M"> {B:.3f} </wingspan>
    <chord unit="M"> {C:.4f} </chord>
    <!-- tail volume V_H = {V_H} (Raymer table 6.4), span {d['bt']:.3f} m x chord {HT_CHORD} m -->
    <htailarea unit="M2"> {d['St']:.4f} </htailarea>
    <htailarm unit="M"> {d['lt']:.3f} </htailarm>
    <!-- fin volume V_V = {V_V} (Raymer table 6.4), height {VT_HEIGHT} m -->
    <vtailarea unit="M2"> {d['Sv']:.4f} </vtailarea>
    <vtailarm unit="M"> {d['lv']:.3f} </vtailarm>
    <location name="AERORP" unit="M">
      <x> {xc:.4f} </x> <y> 0.0 </y> <z> {zc:.4f} </z>
    </location>
    <!-- EYEPOINT: the nose gimbal (camera) position -->
    <location name="EYEPOINT" unit="M">
      <x> 0.38 </x> <y> 0.0 </y> <z> -0.10 </z>
    </location>
    <location name="VRP" unit="M">
      <x> {xc:.4f} </x> <y> 0.0 </y> <z> {zc:.4f} </z>
    </location>
  </metrics>

  <mass_balance>
    <!-- Component build-up in derive.py (mass_items): propeller, motor, ESC, nose gear,
         payload gimbal, battery, avionics, fuselage shell, wing, main gear, boom, tails,
         harness.  Total {wt:.2f} kg, CG at {d['h_cg']*100:.0f} % MAC (battery station
         x = {m['x_batt']:.3f} m sets it).  Roskam radii of gyration (Airplane Design V)
         for a single-engine propeller aircraft give Ixx ~ 5.1, Iyy ~ 7, Izz ~ 10 kg m2
         at this size: the build-up agrees within ~20 %.  Ixz: body-axis product from the
         build-up (small, the wing and tails are close to the x axis). -->
    <ixx unit="KG*M2"> {m['ixx']:.3f} </ixx>
    <iyy unit="KG*M2"> {m['iyy']:.3f} </iyy>
    <izz unit="KG*M2"> {m['izz']:.3f} </izz>
    <ixz unit="KG*M2"> {m['ixz']:.4f} </ixz>
    <emptywt unit="KG"> {wt:.3f} </emptywt>
    <location name="CG" unit="M">
      <x> {xc:.4f} </x> <y> 0.0 </y> <z> {zc:.4f} </z>
    </location>
  </mass_balance>

  <ground_reactions>
    <!-- Indexing as c172x: [0] nose, [1] left main, [2] right main (BOGEY),
         [3] tail bumper, [4] left wing tip, [5] right wing tip (STRUCTURE).
         Wheel contacts {gear_h} m below the CG with the struts extended.  Static loads:
         nose {n_nose:.0f} N ({100*n_nose/W:.0f} %), each main {n_main:.0f} N.  Springs sized
         for ~2.3 cm static compression on the mains and ~1 cm on the nose (stiff nose leg
         against nose-over under braking).  Main damping: zeta {0.55} of the heave mode
         (wn = {wn:.1f} rad/s) in compression, {1.6} in rebound so that a 1 m/s touchdown
         does not bounce.  Friction: small hard wheels on a paved runway - rolling 0.03
         (Raymer table 17.1: 0.03-0.05 for concrete/hard turf), static 0.6 (acts as the
         maximum braking coefficient with brakes at 1), dynamic 0.5.
         Geometry: tip-back angle {math.degrees(math.atan2(a_m, gear_h)):.0f} deg,
         tail-strike pitch ~{math.degrees(math.atan2(z_tail - z_ground, x_tail - x_main)):.0f}
         deg, wing-tip strike bank ~{math.degrees(math.atan2(z_tip - z_ground,
                                                              y_tip - y_main)):.0f} deg,
         propeller tip clearance ~{-(z_ground + 0.023) - 0.3048:.2f} m (not a contact). -->
    <contact type="BOGEY" name="NOSE_GEAR">
      <location unit="M"> <x> {x_nose:.3f} </x> <y> 0.0 </y> <z> {z_ground:.4f} </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> {k_nose:.0f} </spring_coeff>
      <damping_coeff unit="N/M/SEC"> {c_nose:.0f} </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> {c_nose_reb:.0f} </damping_coeff_rebound>
      <max_steer unit="DEG"> 20.0 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="M"> <x> {x_main:.4f} </x> <y> {-y_main:.3f} </y> <z> {z_ground:.4f} </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> {k_main:.0f} </spring_coeff>
      <damping_coeff unit="N/M/SEC"> {c_main:.0f} </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> {c_main_reb:.0f} </damping_coeff_rebound>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="M"> <x> {x_main:.4f} </x> <y> {y_main:.3f} </y> <z> {z_ground:.4f} </z> </location>
      <static_friction> 0.6 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.03 </rolling_friction>
      <spring_coeff unit="N/M"> {k_main:.0f} </spring_coeff>
      <damping_coeff unit="N/M/SEC"> {c_main:.0f} </damping_coeff>
      <damping_coeff_rebound unit="N/M/SEC"> {c_main_reb:.0f} </damping_coeff_rebound>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="STRUCTURE" name="TAIL_BUMPER">
      <location unit="M"> <x> {x_tail:.3f} </x> <y> 0.0 </y> <z> {z_tail:.3f} </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="LEFT_WING_TIP">
      <location unit="M"> <x> {x_tip:.3f} </x> <y> {-y_tip:.3f} </y> <z> {z_tip:.3f} </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
    <contact type="STRUCTURE" name="RIGHT_WING_TIP">
      <location unit="M"> <x> {x_tip:.3f} </x> <y> {y_tip:.3f} </y> <z> {z_tip:.3f} </z> </location>
      <static_friction> 0.3 </static_friction>
      <dynamic_friction> 0.3 </dynamic_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 1000 </damping_coeff>
    </contact>
  </ground_reactions>

  <propulsion>
    <!-- Engine and propeller files are in Engines/ beside this file: JSBSim looks for engine
         files in <aircraft folder>/Engines before its engine path. -->
    <engine file="autoland-uav-motor">
      <thruster file="autoland-uav-prop">
        <location unit="M"> <x> 0.02 </x> <y> 0.0 </y> <z> {zc:.4f} </z> </location>
        <!-- thrust line through the CG height: no thrust pitching moment -->
        <orient unit="DEG"> <roll> 0 </roll> <pitch> 0 </pitch> <yaw> 0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
  </propulsion>

  <system name="autoland-interface">
    <!-- Rotational gust inputs written by the autoland simulator (rad/s, body axes): the
         angular velocity of the air mass (Dryden p_g, q_g, r_g).  JSBSim's own
         velocities/p,q,r-turb-rad_sec are read-only, so the damping terms below use the
         rates relative to the air: p_rel = p_aero - p_gust (same for q and r), where
         velocities/p-aero-rad_sec already removes JSBSim's internal turbulence rates. -->
    <property value="0.0"> autoland/gust-p-rad_sec </property>
    <property value="0.0"> autoland/gust-q-rad_sec </property>
    <property value="0.0"> autoland/gust-r-rad_sec </property>
    <!-- per-section roll commands, added to fcs/aileron-cmd-norm -->
    <property value="0.0"> fcs/aileron-inner-cmd-norm </property>
    <property value="0.0"> fcs/aileron-outer-cmd-norm </property>
    <channel name="relative body rates">
      <fcs_function name="aero/p-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/p-aero-rad_sec </property>
            <property> autoland/gust-p-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="aero/q-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/q-aero-rad_sec </property>
            <property> autoland/gust-q-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
      <fcs_function name="aero/r-rel-rad_sec">
        <function>
          <difference>
            <property> velocities/r-aero-rad_sec </property>
            <property> autoland/gust-r-rad_sec </property>
          </difference>
        </function>
      </fcs_function>
    </channel>
  </system>

{contact_system(xc, zc, [(x_tail, 0.0, z_tail, 'tail-bumper'), (x_tip, -y_tip, z_tip, 'left-tip'),
                          (x_tip, y_tip, z_tip, 'right-tip')])}
  <flight_control name="autoland-uav FCS">
    <!-- Servo model for every surface: 1st-order lag 40 1/s (25 ms, digital UAV servo) and a
         rate limit of 5.2 rad/s (300 deg/s loaded), then the mechanical stop. -->
    <channel name="Pitch">
      <summer name="fcs/pitch-trim-sum">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/elevator-control">
        <input> fcs/pitch-trim-sum </input>
        <range> <min> {-ELEV_MAX_DEG} </min> <max> {ELEV_MAX_DEG} </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/elevator-actuator">
        <input> fcs/elevator-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> {-math.radians(ELEV_MAX_DEG):.4f} </min> <max> {math.radians(ELEV_MAX_DEG):.4f} </max> </clipto>
        <output> fcs/elevator-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/elevator-pos-normalizer">
        <input> fcs/elevator-pos-rad </input>
        <domain> <min> {-math.radians(ELEV_MAX_DEG):.4f} </min> <max> {math.radians(ELEV_MAX_DEG):.4f} </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/elevator-pos-norm </output>
      </aerosurface_scale>
    </channel>

    <channel name="Roll">
      <!-- Two aileron sections per wing.  Section command = clip(common + section, -1, 1);
           +1 -> left section trailing edge down {AIL_MAX_DEG:.0f} deg, right up. -->
{roll_channel()}
    </channel>

    <channel name="Yaw">
      <summer name="fcs/yaw-trim-sum">
        <input> fcs/rudder-cmd-norm </input>
        <input> fcs/yaw-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/rudder-control">
        <input> fcs/yaw-trim-sum </input>
        <range> <min> {-RUD_MAX_DEG} </min> <max> {RUD_MAX_DEG} </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/rudder-actuator">
        <input> fcs/rudder-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> {-math.radians(RUD_MAX_DEG):.4f} </min> <max> {math.radians(RUD_MAX_DEG):.4f} </max> </clipto>
        <output> fcs/rudder-pos-rad </output>
      </actuator>
      <aerosurface_scale name="fcs/rudder-pos-normalizer">
        <input> fcs/rudder-pos-rad </input>
        <domain> <min> {-math.radians(RUD_MAX_DEG):.4f} </min> <max> {math.radians(RUD_MAX_DEG):.4f} </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/rudder-pos-norm </output>
      </aerosurface_scale>
    </channel>

    <channel name="Throttle">
      <!-- Motor torque (current) limit.  JSBSim's electric engine delivers throttle x max
           power at any RPM and its propeller applies a reaction torque P / max(omega, 0.01):
           power at a stopped propeller would give a one-step torque spike of ~10^5 N m.  A real
           ESC limits the phase current, i.e. the torque, so the power the motor can deliver
           is at most Q_max omega.  Q_max = {Q_MAX} N m (1.4 x the torque at full power and
           6000 RPM), plus {P_START} W to break the propeller away from rest. -->
      <fcs_function name="fcs/throttle-torque-limit-norm">
        <function>
          <sum>
            <product>
              <value> {Q_MAX * 2 * math.pi / 60 / P_MAX:.6e} </value>
              <property> propulsion/engine/propeller-rpm </property>
            </product>
            <value> {P_START / P_MAX:.3e} </value>
          </sum>
        </function>
      </fcs_function>
      <fcs_function name="fcs/throttle-limited">
        <function>
          <min>
            <property> fcs/throttle-cmd-norm </property>
            <property> fcs/throttle-torque-limit-norm </property>
          </min>
        </function>
        <clipto> <min> 0 </min> <max> 1 </max> </clipto>
        <output> fcs/throttle-pos-norm </output>
      </fcs_function>
    </channel>

    <channel name="Airbrakes">
      <!-- upper and lower plates, 0..1 in {BRAKE_TIME_S:.1f} s; JSBSim's standard speedbrake
           properties carry them -->
      <actuator name="fcs/speedbrake-actuator">
        <input> fcs/speedbrake-cmd-norm </input>
        <rate_limit> {1.0 / BRAKE_TIME_S:.1f} </rate_limit>
        <clipto> <min> 0 </min> <max> 1 </max> </clipto>
        <output> fcs/speedbrake-pos-norm </output>
      </actuator>
    </channel>

    <channel name="Flaps">
      <!-- plain flaps 0..{FLAP_MAX_DEG:.0f} deg, 10 deg/s (full travel in 3 s) -->
      <kinematic name="fcs/flaps-control">
        <input> fcs/flap-cmd-norm </input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> {FLAP_MAX_DEG:.0f} </position> <time> 3 </time> </setting>
        </traverse>
        <output> fcs/flap-pos-deg </output>
      </kinematic>
      <aerosurface_scale name="fcs/flap-pos-normalizer">
        <input> fcs/flap-pos-deg </input>
        <domain> <min> 0 </min> <max> {FLAP_MAX_DEG:.0f} </max> </domain>
        <range> <min> 0 </min> <max> 1 </max> </range>
        <output> fcs/flap-pos-norm </output>
      </aerosurface_scale>
    </channel>
  </flight_control>

  <aerodynamics>
    <!-- alpha range searched by JSBSim's trim (FGTrimAxis uses these as the alpha control
         limits).  It must end at the stall: the trim brackets wdot = 0 between the limits and
         fails when the post-stall lift drop makes both ends negative. -->
    <alphalimits unit="DEG">
      <min> -10.0 </min>
      <max> 12.0 </max>
    </alphalimits>

    <!-- Derived figures (derive.py): wing lift slope (LL, section slope {A0_2D}/rad)
         {w['CLa_w']:.3f}/rad, tail lift slope {d['a_t']:.3f}/rad (Helmbold, AR {d['bt']**2/d['St']:.1f}),
         downwash d(eps)/d(alpha) = 2 CLa_w/(pi A) = {d['deda']:.3f}, aircraft CLalpha
         {cla:.3f}/rad, stick-fixed neutral point {d['hn']*100:.1f} % MAC (fuselage
         dCm/dalpha {d['cma_fus']:.3f}/rad, Raymer eq. 16.25), CG {d['h_cg']*100:.0f} % MAC,
         static margin {100*(d['hn']-d['h_cg']):.1f} %. -->

    <function name="aero/function/ground-effect-factor-lift">
      <description>Lift-slope ratio in ground effect: Helmbold slope at aspect ratio A/phi over
        the slope at A, phi from McCormick eq. 9.63 at the wing height (CG height + {Z_WING - zc:.2f} m).</description>
      <table>
        <independentVar> aero/h_b-mac-ft </independentVar>
        <tableData>
{ge_l}
        </tableData>
      </table>
    </function>

    <function name="aero/function/ground-effect-factor-drag">
      <description>Induced-drag factor phi = (16 h/b)^2/(1+(16 h/b)^2) (McCormick eq. 9.63),
        h = wing height above ground.</description>
      <table>
        <independentVar> aero/h_b-mac-ft </independentVar>
        <tableData>
{ge_d}
        </tableData>
      </table>
    </function>

    <function name="aero/function/cl-wbt">
      <description>Lift coefficient of wing + body + tail at zero elevator, vs alpha (deg) and
        flap (deg).  Linear part: CL0 = {cl0:.3f} (wing zero-lift angle {math.degrees(ALPHA0_2D):.0f} deg, 0 deg
        incidence, tail at -2 deg), CLalpha = {cla:.3f}/rad.  Flap increments dCL0 =
        {', '.join(f'{x:.3f}' for x in d['dCL0'])} at 0/10/20/30 deg (LL with plain-flap tau
        {w['tau_flap']:.2f}, DATCOM large-deflection factor).  CLmax = {CLMAX_CLEAN} clean
        (0.9 x section clmax 1.40, Raymer eq. 12.15) plus Raymer eq. 12.21 dCLmax
        {', '.join(f'{x:.3f}' for x in d['dCLmax'])}; stall angles
        {', '.join(f'{x:.1f}' for x in a_st)} deg.  Top of the curve rounded over 4 deg, a 22 %
        drop over 3 deg after stall, then a blend to a flat plate (CN = 1.2 sin alpha).</description>
{table2('aero/alpha-deg', 'fcs/flap-pos-deg', ALPHA_GRID, flap_cols, cl_w_fn, indent='      ')}
    </function>

    <function name="aero/function/elevator-eff-rad">
      <description>Effective elevator deflection: deflection times the DATCOM large-deflection
        efficiency (1 to 10 deg, 0.8 at 20, 0.71 at 25 deg).</description>
{eff_table('fcs/elevator-pos-rad', ELEV_MAX_DEG, '      ')}
    </function>

    <function name="aero/function/rudder-eff-rad">
      <description>Effective rudder deflection (same efficiency law as the elevator).</description>
{eff_table('fcs/rudder-pos-rad', RUD_MAX_DEG, '      ')}
    </function>

    <function name="aero/function/pb2v">
      <description>Non-dimensional roll rate relative to the air, p_rel b / 2V.</description>
      <product> <property> aero/p-rel-rad_sec </property> <property> aero/bi2vel </property> </product>
    </function>
    <function name="aero/function/qc2v">
      <description>Non-dimensional pitch rate relative to the air, q_rel c / 2V.</description>
      <product> <property> aero/q-rel-rad_sec </property> <property> aero/ci2vel </property> </product>
    </function>
    <function name="aero/function/rb2v">
      <description>Non-dimensional yaw rate relative to the air, r_rel b / 2V.</description>
      <product> <property> aero/r-rel-rad_sec </property> <property> aero/bi2vel </property> </product>
    </function>

    <axis name="LIFT">
      <function name="aero/coefficient/CL_wbt">
        <description>Lift of wing+body+tail (table above) times the ground-effect factor.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/cl-wbt </property>
          <property> aero/function/ground-effect-factor-lift </property>
        </product>
      </function>
      <function name="aero/coefficient/CLsb">
        <description>Airbrake lift loss {d['dCL_brake']:.3f} at full travel: section decrement
          {BRAKE_DCL_SECTION:.2f} over y = {BRAKE_Y[0]:.2f}..{BRAKE_Y[1]:.2f} m through the lifting line.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/speedbrake-pos-norm </property>
          <value> {d['dCL_brake']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CLde">
        <description>CL_de = eta_t (St/S) a_t tau_e = {d['CLde']:.3f}/rad (DATCOM; eta_t 0.9, tau_e
          {d['tau_e']:.2f} for a 40 % chord elevator; c172x 0.347, B+M 0.36).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/elevator-eff-rad </property>
          <value> {d['CLde']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CLq">
        <description>CL_q = 2 eta_t V_H a_t + 2 CLa_w (h - 0.25) = {d['CLq']:.3f} (Etkin 5.5;
          c172x 3.9).  Uses q relative to the air (gust q removed).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/qc2v </property>
          <value> {d['CLq']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CLadot">
        <description>CL_alphadot = 2 eta_t V_H a_t d(eps)/d(alpha) = {d['CLadot']:.3f} (Etkin 5.7;
          c172x 1.7).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/alphadot-rad_sec </property>
          <property> aero/ci2vel </property>
          <value> {d['CLadot']:.4f} </value>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/coefficient/CD0">
        <description>Parasite + flap + separated-flow drag vs alpha (deg) and flap (deg).
          CD0 = {d['CD0']:.4f} by Raymer's component build-up (12.5) at 28 m/s: {cd0_str}.
          Flap dCD0 = {', '.join(f'{x:.4f}' for x in d['dCD0'])} (Raymer eq. 12.61, plain flap).
          After stall the drag rises smoothly (8 deg) to a flat plate, 1.25 sin^2(alpha).</description>
        <product>
          <property> aero/qbar-area </property>
{table2('aero/alpha-deg', 'fcs/flap-pos-deg', ALPHA_GRID, flap_cols, cd_fn, indent='          ', nd=4)}
        </product>
      </function>
      <function name="aero/coefficient/CDi">
        <description>Induced + lift-dependent profile drag K CL^2, K = 1/(pi e A) = {d['K']:.4f},
          e = {d['e']:.3f} (Raymer eq. 12.48 for straight wings; LL inviscid span efficiency
          {w['e_inv']:.3f}), times the ground-effect factor phi.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/ground-effect-factor-drag </property>
          <property> aero/function/cl-wbt </property>
          <property> aero/function/cl-wbt </property>
          <value> {d['K']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CDbeta">
        <description>Drag due to sideslip, 0.25 beta^2 (fuselage and fin cross-flow; of the order
          of c172x's 0.17 |beta| for |beta| &lt; 20 deg).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/beta-rad </property>
          <property> aero/beta-rad </property>
          <value> 0.25 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDsb">
        <description>Airbrake drag {d['dCD_brake']:.4f} at full travel: four plates of
          {d['brake_area']:.4f} m^2 in all, plate CD {BRAKE_PLATE_CD:.1f}, on the wing area.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/speedbrake-pos-norm </property>
          <value> {d['dCD_brake']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CDde">
        <description>Drag due to elevator deflection, 0.06 |de| (c172x value; small).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> fcs/mag-elevator-pos-rad </property>
          <value> 0.06 </value>
        </product>
      </function>
      <function name="aero/coefficient/CDda">
        <description>Profile drag of deflected ailerons, 0.03 |da| per section pair (plain-flap
          profile drag, Raymer 12.61 scaled to the aileron area).</description>
        <product>
          <property> aero/qbar-area </property>
          <sum>
            <abs> <property> fcs/aileron-inner-pos-rad </property> </abs>
            <abs> <property> fcs/aileron-outer-pos-rad </property> </abs>
          </sum>
          <value> 0.03 </value>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/coefficient/CYb">
        <description>CY_beta = {d['CYb']:.3f}/rad: fin -a_v (Sv/S) = {d['CYb_v']:.3f} (a_v {d['a_v']:.2f}/rad,
          Helmbold at 1.55 x geometric AR for the end-plate effect, DATCOM), fuselage
          -2 K_i S0/S (DATCOM 5.2.1.1), dihedral -0.0001 Gamma_deg/deg.  c172x -0.31, B+M -0.98.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/beta-rad </property>
          <value> {d['CYb']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CYdr">
        <description>CY_dr = a_v (Sv/S) tau_r = {d['CYdr']:.3f}/rad (DATCOM, 40 % chord rudder,
          tau_r {d['tau_r']:.2f}); c172x 0.098, B+M 0.17 (opposite sign convention).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> {d['CYdr']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CYp">
        <description>CY_p = 2 (z_v/b) CY_beta,v = {d['CYp']:.3f} (Etkin 5.6; c172x -0.037).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/pb2v </property>
          <value> {d['CYp']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CYr">
        <description>CY_r = -2 (l_v/b) CY_beta,v = {d['CYr']:.3f} (Etkin 5.6; c172x 0.21).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> aero/function/rb2v </property>
          <value> {d['CYr']:.4f} </value>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/coefficient/Clb">
        <description>Cl_beta = {d['Clb']:.4f}/rad: {math.degrees(DIHEDRAL):.0f} deg dihedral {d['Clb_dih']:.4f} (LL,
          antisymmetric angle beta*Gamma), shoulder wing {d['Clb_hw']:.4f} (Raymer eq. 16.58),
          fin {d['Clb_v']:.4f}.  c172x -0.089, B+M -0.12.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> {d['Clb']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Clp">
        <description>Roll damping Cl_p = {d['Clp']:.3f} (LL {w['Clp_w']:.3f} + fin + tail; c172x -0.47).
          Uses p relative to the air: (p_aero - autoland/gust-p-rad_sec) b/2V, so a rolling gust
          produces a rolling moment.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/pb2v </property>
          <value> {d['Clp']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Clr">
        <description>Cl_r = CL/4 (wing, Etkin 5.6 strip estimate for a straight wing) + fin
          {d['Clr_v']:.4f}; c172x 0.08-0.19 with alpha.  Uses r relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rb2v </property>
          <sum>
            <product> <value> 0.25 </value> <property> aero/function/cl-wbt </property> </product>
            <value> {d['Clr_v']:.4f} </value>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Clda-inner">
        <description>Inner aileron section (y = {AIL_IN_Y[0]}..{AIL_IN_Y[1]} m, 20 % chord):
          Cl_da = {inner:.4f}/rad (LL with tau {w['tau_ail']:.2f}).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-inner-pos-rad </property>
          <value> {inner:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Clda-outer">
        <description>Outer aileron section (y = {AIL_OUT_Y[0]}..{AIL_OUT_Y[1]} m, 20 % chord):
          Cl_da = {outer:.4f}/rad (LL).  Both sections together {inner + outer:.3f}/rad
          (c172x 0.23); full deflection {AIL_MAX_DEG:.0f} deg gives pb/2V ~
          {(inner + outer) * ail_rad / abs(d['Clp']):.3f}.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> fcs/aileron-outer-pos-rad </property>
          <value> {outer:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Cldr">
        <description>Cl_dr = CY_dr z_v/b = {d['Cldr']:.4f} (c172x 0.0147).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> {d['Cldr']:.4f} </value>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/coefficient/Cm_alpha">
        <description>Cm(alpha) about the CG = Cm0 + Cm_alpha sin(alpha) + stall break.
          Cm0 = {d['Cm0']:.4f} (section cm_c/4 -0.09, wing lift ahead of the CG, tail at -2 deg
          incidence); Cm_alpha = -CLalpha (h_n - h) = {d['Cma']:.3f}/rad (c172x -1.8, B+M -0.38);
          -0.10 nose-down break over 5 deg from 1 deg before the clean stall.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
{table1('aero/alpha-deg', cm_rows, indent='          ')}
        </product>
      </function>
      <function name="aero/coefficient/Cmde">
        <description>Cm_de = -eta_t V_H a_t tau_e = {d['Cmde']:.3f}/rad (DATCOM; c172x -1.28, B+M -0.5).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/function/elevator-eff-rad </property>
          <value> {d['Cmde']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Cmq">
        <description>Pitch damping Cm_q = -2 eta_t V_H a_t l_t/c - 0.5 = {d['Cmq']:.2f} (Etkin 5.5;
          c172x -12.4).  Uses q relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/function/qc2v </property>
          <value> {d['Cmq']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Cmadot">
        <description>Cm_alphadot = -2 eta_t V_H a_t (l_t/c) d(eps)/d(alpha) = {d['Cmadot']:.2f}
          (Etkin 5.7; c172x -5.2).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/alphadot-rad_sec </property>
          <property> aero/ci2vel </property>
          <value> {d['Cmadot']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/CmDf">
        <description>Flap pitching moment {', '.join(f'{x:.4f}' for x in d['dCm_flap'])} at 0/10/20/30 deg:
          section dcm = -0.25 dcl (thin aerofoil, 25 % flap), the lift increment ahead of the CG,
          and the extra downwash 2 dCL/(pi A) on the tail (c172x: -0.06 at 30 deg).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/cbarw-ft </property>
{table1('fcs/flap-pos-deg', list(zip(flaps, d['dCm_flap'], strict=True)), indent='          ')}
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/coefficient/Cnb">
        <description>Cn_beta = {d['Cnb']:.4f}/rad: fin -CY_beta,v l_v/b, fuselage {d['Cnb_fus']:.4f}
          (Raymer eq. 16.48), tractor propeller -0.005.  c172x 0.065, B+M 0.25.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> {d['Cnb']:.4f} </value>
        </product>
      </function>
      <function name="aero/coefficient/Cnp">
        <description>Cn_p = {w['Cnp_w_per_CL']:.4f} CL (wing, LL with the tilt of the lift vector)
          + fin 2 l_v z_v/b^2 CY_beta,v = {d['Cnp_v']:.4f}.  c172x -0.03.  p relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/pb2v </property>
          <sum>
            <product> <value> {w['Cnp_w_per_CL']:.4f} </value> <property> aero/function/cl-wbt </property> </product>
            <value> {d['Cnp_v']:.4f} </value>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cnr">
        <description>Yaw damping Cn_r = fin 2 (l_v/b)^2 CY_beta,v = {d['Cnr_v']:.4f} + wing
          -(CD0/4 + 0.02 CL^2) (Etkin 5.6 / DATCOM).  c172x -0.099, B+M -0.35.  r relative to the air.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rb2v </property>
          <sum>
            <value> {d['Cnr_v'] - d['CD0'] / 4:.4f} </value>
            <product>
              <value> -0.02 </value>
              <property> aero/function/cl-wbt </property>
              <property> aero/function/cl-wbt </property>
            </product>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cnda">
        <description>Adverse yaw from the induced drag of the aileron load, proportional to CL (LL):
          inner {w['Cnda_in_per_CL']:.4f} CL, outer {w['Cnda_out_per_CL']:.4f} CL per rad.</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/cl-wbt </property>
          <sum>
            <product> <value> {w['Cnda_in_per_CL']:.4f} </value> <property> fcs/aileron-inner-pos-rad </property> </product>
            <product> <value> {w['Cnda_out_per_CL']:.4f} </value> <property> fcs/aileron-outer-pos-rad </property> </product>
          </sum>
        </product>
      </function>
      <function name="aero/coefficient/Cndr">
        <description>Cn_dr = -CY_dr l_v/b = {d['Cndr']:.4f}/rad (c172x -0.043, B+M -0.032).</description>
        <product>
          <property> aero/qbar-area </property>
          <property> metrics/bw-ft </property>
          <property> aero/function/rudder-eff-rad </property>
          <value> {d['Cndr']:.4f} </value>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
"""
    (HERE / "autoland-uav.xml").write_text(xml)
    print("wrote", HERE / "autoland-uav.xml")


def contact_system(xc: float, zc: float, points) -> str:
    """Heights above the ground of the STRUCTURE contacts (JSBSim binds gear/unit[i]/*
    properties for BOGEY contacts only, in c172x as here)."""
    out = ["""  <system name="autoland-contact-heights">
    <!-- Height above a flat runway of the STRUCTURE contact points [3] tail bumper, [4] left
         and [5] right wing tip, in metres, from the CG height and the Euler angles:
         h = h_cg - (-sin(theta) x_b + sin(phi) cos(theta) y_b + cos(phi) cos(theta) z_b),
         (x_b, y_b, z_b) the point in body axes (x fwd, y right, z down) from the CG.  A value
         <= 0 means the point touches (JSBSim binds gear/unit[i]/WOW for BOGEY contacts only).
         In Python the contact force is also available as
         fdm.get_ground_reactions().get_gear_unit(i).get_body_z_force(). -->
    <channel name="contact heights">"""]
    for xs, ys, zs, name in points:
        xb, yb, zb = -(xs - xc), ys, -(zs - zc)
        out.append(f"""      <fcs_function name="autoland/contact/{name}-agl-m">
        <function>
          <difference>
            <product> <property> position/h-agl-ft </property> <value> 0.3048 </value> </product>
            <sum>
              <product> <value> {-xb:.4f} </value> <sin> <property> attitude/theta-rad </property> </sin> </product>
              <product> <value> {yb:.4f} </value> <sin> <property> attitude/phi-rad </property> </sin>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
              <product> <value> {zb:.4f} </value> <cos> <property> attitude/phi-rad </property> </cos>
                <cos> <property> attitude/theta-rad </property> </cos> </product>
            </sum>
          </difference>
        </function>
      </fcs_function>""")
    out.append("""    </channel>
  </system>""")
    return "\n".join(out)


def roll_channel() -> str:
    ail = math.radians(AIL_MAX_DEG)
    out = []
    for sec in ("inner", "outer"):
        out.append(f"""      <summer name="fcs/aileron-{sec}-sum">
        <input> fcs/aileron-cmd-norm </input>
        <input> fcs/aileron-{sec}-cmd-norm </input>
        <input> fcs/roll-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>""")
        for side, sign in (("left", ""), ("right", "-")):
            out.append(f"""      <aerosurface_scale name="fcs/{side}-aileron-{sec}-control">
        <input> {sign}fcs/aileron-{sec}-sum </input>
        <range> <min> {-AIL_MAX_DEG} </min> <max> {AIL_MAX_DEG} </max> </range>
        <gain> 0.0174533 </gain>
      </aerosurface_scale>
      <actuator name="fcs/{side}-aileron-{sec}-actuator">
        <input> fcs/{side}-aileron-{sec}-control </input>
        <lag> 40 </lag>
        <rate_limit> 5.2 </rate_limit>
        <clipto> <min> {-ail:.4f} </min> <max> {ail:.4f} </max> </clipto>
        <output> fcs/{side}-aileron-{sec}-pos-rad </output>
      </actuator>""")
        out.append(f"""      <summer name="fcs/aileron-{sec}-diff">
        <input> fcs/{'left'}-aileron-{sec}-pos-rad </input>
        <input> -fcs/right-aileron-{sec}-pos-rad </input>
      </summer>
      <pure_gain name="fcs/aileron-{sec}-pos-rad">
        <description> effective (antisymmetric) deflection of the {sec} pair, rad </description>
        <input> fcs/aileron-{sec}-diff </input>
        <gain> 0.5 </gain>
      </pure_gain>
      <aerosurface_scale name="fcs/aileron-{sec}-pos-normalizer">
        <input> fcs/aileron-{sec}-pos-rad </input>
        <domain> <min> {-ail:.4f} </min> <max> {ail:.4f} </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/aileron-{sec}-pos-norm </output>
      </aerosurface_scale>""")
    # c172x-compatible left/right positions: mean of the two sections of each wing
    for side in ("left", "right"):
        out.append(f"""      <summer name="fcs/{side}-aileron-sum-rad">
        <input> fcs/{side}-aileron-inner-pos-rad </input>
        <input> fcs/{side}-aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/{side}-aileron-mean-rad">
        <input> fcs/{side}-aileron-sum-rad </input>
        <gain> 0.5 </gain>
        <output> fcs/{side}-aileron-pos-rad </output>
      </pure_gain>
      <aerosurface_scale name="fcs/{side}-aileron-pos-normalizer">
        <input> fcs/{side}-aileron-pos-rad </input>
        <domain> <min> {-ail:.4f} </min> <max> {ail:.4f} </max> </domain>
        <range> <min> -1 </min> <max> 1 </max> </range>
        <output> fcs/{side}-aileron-pos-norm </output>
      </aerosurface_scale>""")
    out.append("""      <summer name="fcs/effective-aileron-sum">
        <input> fcs/aileron-inner-pos-rad </input>
        <input> fcs/aileron-outer-pos-rad </input>
      </summer>
      <pure_gain name="fcs/effective-aileron-pos">
        <description> mean antisymmetric deflection of both sections, rad (as c172x) </description>
        <input> fcs/effective-aileron-sum </input>
        <gain> 0.5 </gain>
      </pure_gain>""")
    return "\n".join(out)


if __name__ == "__main__":
    main()
