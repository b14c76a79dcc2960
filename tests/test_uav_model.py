"""Checks of the project's JSBSim airframe ``aircraft/autoland-uav`` (jsbsim used directly).

Thresholds come from the model's brief (controls inside their range with margin, positive
aileron gives positive roll rate, ...) or are set well inside the values measured when the
model was built (``aircraft/autoland-uav/README.md``); each test says which.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import numpy as np
import pytest

AIRCRAFT_DIR = Path(__file__).resolve().parents[1] / "aircraft"
MODEL = "autoland-uav"
FT = 0.3048
KT_PER_MS = 1 / 0.514444
LBF = 4.448222


def load_uav() -> jsbsim.FGFDMExec:
    """A fresh FGFDMExec with autoland-uav loaded (engine files are in its Engines/ folder)."""
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(AIRCRAFT_DIR))
    assert fdm.load_model(MODEL)
    fdm.disable_output()
    return fdm


def trim_uav(
    fdm: jsbsim.FGFDMExec, v_ms: float, gamma_deg: float, flap_norm: float, h_m: float = 100.0
) -> jsbsim.FGFDMExec:
    """Full trim at true airspeed ``v_ms`` [m/s], flight-path angle ``gamma_deg`` [deg] and
    flap command ``flap_norm`` (0..1) with the plain JSBSim sequence (ic/, run_ic,
    set-running, do_simple_trim).  JSBSim's trim puts the elevator in fcs/pitch-trim-cmd-norm
    and moves the flaps to their commanded position at once."""
    fdm["ic/h-agl-ft"] = h_m / FT
    fdm["ic/vt-kts"] = v_ms * KT_PER_MS
    fdm["ic/gamma-deg"] = gamma_deg
    fdm["ic/psi-true-deg"] = 0.0
    fdm["fcs/flap-cmd-norm"] = flap_norm
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["simulation/do_simple_trim"] = 1
    return fdm


def run(fdm: jsbsim.FGFDMExec, seconds: float) -> None:
    for _ in range(int(round(seconds * 120))):
        fdm.run()


def xml_value(function_name: str) -> float:
    """The constant <value> of an aerodynamic coefficient function in the model file."""
    root = ET.parse(AIRCRAFT_DIR / MODEL / f"{MODEL}.xml").getroot()
    for fn in root.iter("function"):
        if fn.get("name") == function_name:
            return float(fn.find("product/value").text)
    raise KeyError(function_name)


@pytest.fixture(scope="module")
def cruise():
    return trim_uav(load_uav(), 30.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def approach():
    return trim_uav(load_uav(), 21.0, -3.0, 1.0)


def test_loads_with_interface_properties():
    fdm = load_uav()
    for prop in (
        "fcs/aileron-cmd-norm",
        "fcs/aileron-inner-cmd-norm",
        "fcs/aileron-outer-cmd-norm",
        "fcs/elevator-cmd-norm",
        "fcs/pitch-trim-cmd-norm",
        "fcs/rudder-cmd-norm",
        "fcs/throttle-cmd-norm",
        "fcs/flap-cmd-norm",
        "fcs/left-brake-cmd-norm",
        "fcs/right-brake-cmd-norm",
        "fcs/steer-cmd-norm",
        "fcs/elevator-pos-rad",
        "fcs/elevator-pos-norm",
        "fcs/rudder-pos-rad",
        "fcs/rudder-pos-norm",
        "fcs/flap-pos-deg",
        "fcs/flap-pos-norm",
        "fcs/aileron-inner-pos-rad",
        "fcs/aileron-outer-pos-rad",
        "fcs/left-aileron-pos-rad",
        "fcs/right-aileron-pos-rad",
        "fcs/throttle-pos-norm",
        "autoland/gust-p-rad_sec",
        "autoland/gust-q-rad_sec",
        "autoland/gust-r-rad_sec",
        "autoland/contact/tail-bumper-agl-m",
        "autoland/contact/left-tip-agl-m",
        "autoland/contact/right-tip-agl-m",
    ):
        assert fdm.get_property_manager().hasNode(prop), prop
    for prop in ("autoland/gust-p-rad_sec", "autoland/gust-q-rad_sec", "autoland/gust-r-rad_sec"):
        assert fdm[prop] == 0.0
    # mass inside the brief's 25-35 kg
    fdm.run_ic()
    assert 25.0 < fdm["inertia/weight-lbs"] * 0.45359237 < 35.0


def test_model_file_has_no_output_directive():
    root = ET.parse(AIRCRAFT_DIR / MODEL / f"{MODEL}.xml").getroot()
    assert root.find("output") is None


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")  # jsbsim returns np.matrix
def test_contact_indexing_matches_c172x():
    """[0] nose, [1] left main, [2] right main (BOGEY); [3] tail, [4]/[5] left/right tip."""
    fdm = load_uav()
    gr = fdm.get_ground_reactions()
    assert gr.get_num_gear_units() == 6
    # structural frame (x aft, y right, z up), inches
    loc = [np.asarray(gr.get_gear_unit(i).get_location()).ravel() for i in range(6)]
    fdm.run_ic()
    x_cg = fdm["inertia/cg-x-in"]
    assert loc[0][0] < x_cg and loc[0][1] == 0.0  # nose wheel ahead of the CG
    assert loc[1][0] > x_cg and loc[1][1] < 0.0  # left main behind the CG
    assert loc[2][0] > x_cg and loc[2][1] > 0.0  # right main
    assert loc[3][0] > loc[1][0] + 20.0 and loc[3][1] == 0.0  # tail point well aft
    assert loc[4][1] < -60.0 and loc[5][1] > 60.0  # wing tips at -/+ b/2
    for i in range(3):  # BOGEY units have WOW properties, STRUCTURE ones do not (as in c172x)
        assert fdm.get_property_manager().hasNode(f"gear/unit[{i}]/WOW")


def _controls(fdm):
    return dict(
        throttle=fdm["fcs/throttle-cmd-norm"],
        elevator=fdm["fcs/pitch-trim-sum"],  # trim writes fcs/pitch-trim-cmd-norm; this is the sum
        aileron=fdm["fcs/aileron-cmd-norm"],
        rudder=fdm["fcs/rudder-cmd-norm"],
        alpha=fdm["aero/alpha-deg"],
    )


def test_trim_level_cruise_30ms(cruise):
    c = _controls(cruise)
    # Brief: throttle inside (0, 1) and elevator inside (-1, 1) "with margin": we require at
    # least half of the elevator and 30 % of the throttle travel left (measured: throttle 0.29,
    # elevator +0.01, alpha 1.6 deg).
    assert 0.05 < c["throttle"] < 0.7
    assert abs(c["elevator"]) < 0.5
    assert abs(c["aileron"]) < 0.1 and abs(c["rudder"]) < 0.1
    assert -2.0 < c["alpha"] < 6.0
    assert cruise["velocities/vt-fps"] * FT == pytest.approx(30.0, abs=0.1)


def test_trim_minus3deg_approach_21ms_full_flap(approach):
    c = _controls(approach)
    # same margins as cruise (measured: throttle 0.14, elevator -0.07, alpha 2.2 deg)
    assert 0.05 < c["throttle"] < 0.7
    assert abs(c["elevator"]) < 0.5
    assert abs(c["aileron"]) < 0.1 and abs(c["rudder"]) < 0.1
    assert approach["fcs/flap-pos-deg"] == pytest.approx(30.0)
    gamma = math.degrees(
        math.asin(approach["velocities/h-dot-fps"] / approach["velocities/vt-fps"])
    )
    assert gamma == pytest.approx(-3.0, abs=0.05)


@pytest.mark.parametrize(
    "prop", ["fcs/aileron-cmd-norm", "fcs/aileron-inner-cmd-norm", "fcs/aileron-outer-cmd-norm"]
)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_aileron_sections_roll_the_aircraft(prop, sign):
    """Positive command -> positive p (as c172x).  Measured at 21 m/s after 0.5 s: 29 deg/s
    (inner), 32 deg/s (outer), 62 deg/s (both); the threshold 5 deg/s is a wide margin."""
    fdm = trim_uav(load_uav(), 21.0, -3.0, 1.0)
    fdm[prop] = fdm[prop] + sign
    run(fdm, 0.5)
    assert sign * math.degrees(fdm["velocities/p-rad_sec"]) > 5.0


def test_full_aileron_roll_rate_is_sensible():
    """Brief: full aileron ~60-120 deg/s (measured 70 deg/s at 21 m/s)."""
    fdm = trim_uav(load_uav(), 21.0, -3.0, 1.0)
    fdm["fcs/aileron-cmd-norm"] = 1.0
    p_max = 0.0
    for _ in range(180):
        fdm.run()
        p_max = max(p_max, math.degrees(fdm["velocities/p-rad_sec"]))
    assert 50.0 < p_max < 130.0


def test_elevator_and_rudder_signs_as_c172x():
    fdm = trim_uav(load_uav(), 30.0, 0.0, 0.0)
    fdm["fcs/elevator-cmd-norm"] = 0.1  # positive = trailing edge down = nose down
    run(fdm, 0.3)
    assert fdm["velocities/q-rad_sec"] < -0.02
    fdm = trim_uav(load_uav(), 30.0, 0.0, 0.0)
    fdm["fcs/rudder-cmd-norm"] = fdm["fcs/rudder-cmd-norm"] + 0.3  # positive = nose left
    run(fdm, 0.3)
    assert fdm["velocities/r-rad_sec"] < -0.02


def test_trim_is_repeatable_after_reset():
    """One FGFDMExec is reused per worker: a trim after reset_to_initial_conditions (which
    stops the propeller) must give the same controls as a fresh one (1e-3, far below any
    control resolution; measured identical to 1e-4)."""
    fresh = _controls(trim_uav(load_uav(), 21.0, -3.0, 1.0))
    fdm = trim_uav(load_uav(), 30.0, 0.0, 0.0)
    run(fdm, 2.0)
    fdm.reset_to_initial_conditions(0)
    again = _controls(trim_uav(fdm, 21.0, -3.0, 1.0))
    for key in ("throttle", "elevator", "alpha"):
        assert again[key] == pytest.approx(fresh[key], abs=1e-3)


def test_rotational_gust_changes_rolling_moment(approach):
    """A rolling gust p_g acts through the damping term: dCl = -Cl_p p_g b/2V.  The roll
    damping coefficient function alone is compared with that figure (2 %: p itself moves
    by well under 1 % of p_g in the one 1/120 s step between the two evaluations)."""
    fdm = trim_uav(load_uav(), 21.0, -3.0, 1.0)
    fdm.run()
    before = fdm["aero/coefficient/Clp"]
    p_g = 0.3
    fdm["autoland/gust-p-rad_sec"] = p_g
    fdm.run()
    after = fdm["aero/coefficient/Clp"]
    clp = xml_value("aero/coefficient/Clp")
    expected = -clp * fdm["aero/qbar-area"] * fdm["metrics/bw-ft"] * fdm["aero/bi2vel"] * p_g
    assert after - before == pytest.approx(expected, rel=0.02)
    assert after - before > 0.0  # the airframe is pushed to roll with the air
    run(fdm, 1.0)
    assert fdm["velocities/p-rad_sec"] > 0.1


def test_throttle_zero_gives_near_zero_thrust():
    """Brief: throttle 0 -> near-zero thrust.  The unpowered propeller windmills; its drag is
    |T| < 2 % of the weight (measured about -1.4 N at 21 m/s, weight 295 N)."""
    fdm = trim_uav(load_uav(), 21.0, -3.0, 1.0)
    fdm["fcs/throttle-cmd-norm"] = 0.0
    run(fdm, 3.0)
    weight = fdm["inertia/weight-lbs"]
    assert abs(fdm["propulsion/engine/thrust-lbs"]) < 0.02 * weight


def test_mains_touchdown_at_1ms_does_not_bounce():
    """Brief: a 1 m/s sink touchdown on the mains does not bounce over ~0.1 m (measured: the
    mains never leave the ground)."""
    fdm = trim_uav(load_uav(), 18.0, -math.degrees(math.asin(1.0 / 18.0)), 1.0, h_m=20.0)
    alpha, theta = fdm["aero/alpha-deg"], math.radians(fdm["attitude/theta-deg"])
    # put the main wheels 3 cm above the runway in the same flight state
    fdm["ic/h-agl-ft"] = (0.03 + 0.13 * math.sin(theta) + 0.42 * math.cos(theta)) / FT
    fdm["ic/alpha-deg"] = alpha
    fdm.run_ic()
    fdm["fcs/throttle-cmd-norm"] = 0.0
    touched, max_height = False, 0.0
    for _ in range(360):
        fdm.run()
        touched = touched or fdm["gear/unit[1]/WOW"] > 0
        if touched:
            max_height = max(max_height, fdm["gear/unit[1]/AGL-ft"] * FT)
    assert touched
    assert max_height < 0.1


def test_braked_ground_roll_stops_without_tipping():
    """15 m/s, throttle 0, brakes 1: stops within 50 m (measured 31 m) with no tail or wing-tip
    contact and the nose wheel staying on the ground."""
    fdm = load_uav()
    fdm["ic/h-agl-ft"] = 0.40 / FT
    fdm["ic/vt-kts"] = 15.0 * KT_PER_MS
    fdm["ic/psi-true-deg"] = 0.0
    fdm.run_ic()
    fdm["propulsion/set-running"] = -1
    fdm["fcs/throttle-cmd-norm"] = 0.0
    fdm["fcs/left-brake-cmd-norm"] = 1.0
    fdm["fcs/right-brake-cmd-norm"] = 1.0
    gr = fdm.get_ground_reactions()
    dist, t = 0.0, 0.0
    while fdm["velocities/vt-fps"] * FT > 0.05 and t < 20.0:
        fdm.run()
        t += 1 / 120
        dist += fdm["velocities/vt-fps"] * FT / 120
        assert all(gr.get_gear_unit(i).get_body_z_force() == 0.0 for i in (3, 4, 5))
        assert fdm["gear/unit[0]/WOW"] > 0
    assert t < 20.0
    assert 10.0 < dist < 50.0


def test_airbrakes_are_sized_for_an_updraft_on_the_glide_path():
    """The airbrakes' design case (derive.py): at 24 m/s with idle thrust the UAV must hold a
    3 deg path in a steady 4 m/s updraft, i.e. glide at -12.7 deg through the air. With the
    plates open the trim at -12.7 deg needs some (small) thrust, so the idle glide is steeper;
    closed, it cannot even trim at -9 deg (it would need negative thrust)."""
    def trimmed_throttle(speedbrake: float, gamma_deg: float) -> float | None:
        fdm = load_uav()
        fdm["fcs/speedbrake-cmd-norm"] = speedbrake
        fdm["fcs/speedbrake-pos-norm"] = speedbrake
        try:
            trim_uav(fdm, 24.0, gamma_deg, 1.0)
        except Exception:  # JSBSim's trim raises when no thrust in 0..1 trims it
            return None
        assert fdm["fcs/speedbrake-pos-norm"] == pytest.approx(speedbrake)
        return fdm["fcs/throttle-cmd-norm"]

    open_throttle = trimmed_throttle(1.0, -12.7)
    assert open_throttle is not None and 0.0 <= open_throttle < 0.2
    assert trimmed_throttle(0.0, -9.0) is None
    # the drag increment is the one the model file states, q S dCD at full travel
    fdm = load_uav()
    trim_uav(fdm, 24.0, -6.0, 1.0)
    closed = fdm["aero/coefficient/CDsb"]
    fdm["fcs/speedbrake-cmd-norm"] = 1.0
    run(fdm, 1.0)
    qbar_area = fdm["aero/qbar-area"]
    assert closed == 0.0
    expected = qbar_area * xml_value("aero/coefficient/CDsb")
    assert fdm["aero/coefficient/CDsb"] == pytest.approx(expected, rel=1e-9)
