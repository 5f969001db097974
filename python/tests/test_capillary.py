"""packwave.bridge_force against Willett et al. (2000)'s laws written here
independently in NumPy (docs/physics.md section 14): the closed form on the
half gap with 2.1 and 10, the fit from its published coefficients; rupture at
Lian et al.'s distance; broadcasting; bad input."""

import math

import numpy as np
import pytest

import packwave

R = 0.175e-3  # [m]
GAMMA = 0.032  # [N/m]


def willett_half_gap(s, r, v, gamma, theta):
    s_plus = np.maximum(s, 0.0) / 2.0 * np.sqrt(r / v)
    return 2 * np.pi * r * gamma * np.cos(theta) / (1 + 2.1 * s_plus + 10 * s_plus**2)


def willett_fit(s, r, v, gamma, t):
    L = np.log(v / r**3)
    f1 = ((-0.44507 + 0.050832 * t - 1.1466 * t**2) + (-0.1119 - 0.000411 * t - 0.1490 * t**2) * L
          + (-0.012101 - 0.0036456 * t - 0.01255 * t**2) * L**2 + (-0.0005 - 0.0003505 * t - 0.00029076 * t**2) * L**3)
    f2 = ((1.9222 - 0.57473 * t - 1.2918 * t**2) + (-0.0668 - 0.1201 * t - 0.22574 * t**2) * L
          + (-0.0013375 - 0.0068988 * t - 0.01137 * t**2) * L**2)
    f3 = ((1.268 - 0.01396 * t - 0.23566 * t**2) + (0.198 + 0.092 * t - 0.06418 * t**2) * L
          + (0.02232 + 0.02238 * t - 0.009853 * t**2) * L**2 + (0.0008585 + 0.001318 * t - 0.00053 * t**2) * L**3)
    f4 = ((-0.010703 + 0.073776 * t - 0.34742 * t**2) + (0.03345 + 0.04543 * t - 0.09056 * t**2) * L
          + (0.0018574 + 0.004456 * t - 0.006257 * t**2) * L**2)
    s_plus = s / 2.0 * np.sqrt(r / v)
    with np.errstate(divide="ignore"):
        ls = np.log(np.where(s_plus > 0, s_plus, 1.0))
    decay = np.where(s_plus > 0, f2 * np.exp(f3 * ls + f4 * ls**2), 0.0)
    return 2 * np.pi * r * gamma * np.exp(f1 - decay)


@pytest.mark.parametrize("law,reference", [("willett", willett_half_gap), ("willett-fit", willett_fit)])
def test_both_laws_against_independent_forms(law, reference):
    # Unequal beads through the Derjaguin radius; gaps from overlap to just
    # inside rupture. Agreement to a few roundings of log and exp: 1e-12.
    theta_deg = 20.0
    theta = math.radians(theta_deg)
    r1, r2 = 0.1e-3, 0.3e-3
    rd = 2 * r1 * r2 / (r1 + r2)
    v = 1e-3 * rd**3
    sc = (1 + theta / 2) * v ** (1 / 3)
    gaps = np.linspace(-0.1 * sc, 0.999 * sc, 200)
    f = packwave.bridge_force(gaps, r1, r2, v, GAMMA, theta_deg, law=law)
    assert f.shape == gaps.shape
    np.testing.assert_allclose(f, reference(gaps, rd, v, GAMMA, theta), rtol=1e-12)


def test_rupture_plane_and_broadcast():
    v = 1e-3 * R**3
    sc = float(np.cbrt(v))  # the rupture distance, cbrt as the law computes it
    f = packwave.bridge_force([sc, np.nextafter(sc, 1.0)], R, R, v, GAMMA, 0.0)
    assert f[0] > 0 and f[1] == 0.0
    # A bead on a plane is a pair of beads of twice its radius.
    plane = packwave.bridge_force(1e-6, R, np.inf, v, GAMMA, 0.0)
    assert plane == pytest.approx(packwave.bridge_force(1e-6, 2 * R, 2 * R, v, GAMMA, 0.0), rel=1e-15)
    grid = packwave.bridge_force(np.zeros((3, 1)), R, R, np.array([1e-4, 1e-3]) * R**3, GAMMA, 0.0)
    assert grid.shape == (3, 2)
    assert grid[0, 0] == pytest.approx(2 * np.pi * R * GAMMA, rel=1e-14)  # the force at contact


@pytest.mark.parametrize("kwargs,starts", [
    (dict(surface_tension=-0.03), "surface_tension: expects a surface tension in (0, 1] N/m"),
    (dict(contact_angle=95.0), "contact_angle: expects an angle in [0, 90] degrees"),
    (dict(law="willet"), "law: expects one of willett, willett-fit"),
    (dict(volume=[1e-15, -1.0]), "volume[1]: expects a volume > 0"),
    (dict(radius1="big"), "radius1: expects numbers"),
    (dict(volume=0.5 * R**3, law="willett-fit"), "volume[0]: the bridge's V / R^3 = 0.5 is outside"),
    (dict(contact_angle=60.0, law="willett-fit"), "volume[0]: the contact angle 60 degrees is outside"),
])
def test_bad_input_names_the_argument(kwargs, starts):
    args = dict(gap=1e-6, radius1=R, radius2=R, volume=1e-3 * R**3, surface_tension=GAMMA, contact_angle=0.0)
    args.update(kwargs)
    with pytest.raises(packwave.InputError) as e:
        packwave.bridge_force(**args)
    assert str(e.value).startswith(starts), str(e.value)


def test_a_wet_preparation_reports_its_bridges_and_keeps_its_liquid():
    # [capillary] through the Python door (docs/physics.md section 15): a wet D
    # packing of 60 grains, its info's bridges, the liquid conserved (1e-12: a
    # sum of ~100 volumes), its capillary pressure tensile and small beside P.
    cfg = {"capillary": {"liquid_content": 0.005}, "preparation": {"end_game": "dynamics"}}
    state, summary = packwave.prepare("D", grains=60, seed=2, config=cfg)
    assert summary["equilibrium"]
    info = state.info()
    cap = info["capillary"]
    assert cap["liquid_content"] == 0.005 and cap["law"] == "willett"
    assert cap["bridges"] > 0 and cap["lost_at_rebuild"] == 0
    assert math.isclose(cap["liquid_in_bridges"] + cap["liquid_on_grains"], cap["liquid"], rel_tol=1e-12)
    assert -0.2 * info["pressure"] < cap["capillary_pressure"] < 0.0
    # no bridge pulls more than at contact, 2 pi R gamma for the largest beads (R (1 + polydispersity))
    assert 0.0 < cap["mean_bridge_force"] <= 2 * math.pi * 1.2 * R * GAMMA
    dry, _ = packwave.prepare("D", grains=60, seed=2)
    assert "capillary" not in dry.info()
