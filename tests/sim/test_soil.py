"""The soil and foam laws against independent references: the closed-form Bekker curve, a bevameter
plate test, scipy quadrature of the cap integral, and the foam datasheet's points."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from hexocp import InvalidInputError
from hexocp.sim.soil import (
    FOAMS,
    SOILS,
    FoamParameters,
    SoilParameters,
    bekker_pressure,
    foam_preset,
    foam_stress,
    foam_unloading_stress,
    janosi_shear,
    plate_pressure,
    residual_sinkage,
    shear_strength,
    soil_preset,
    sphere_force_foam,
    sphere_force_soil,
)

R = 0.1  # the foot sphere of the URDF [m]
#: A soil with Wong's growing unloading modulus (k_u = k_0 + A_u z_u), besides the presets' constant K_e.
WONG_SOIL = SoilParameters("wong", 5.27e3, 1515.04e3, 0.7, 1.72e3, 29.0, 0.025, k_0=2.0e7, A_u=3.0e9)


# -- a bevameter plate test --------------------------------------------------------------------------
def _plate_test(soil, b, z1, z2, n=400):
    """Prescribed sinkage: load 0 -> z1, unload until the plate leaves the soil, reload to z2 > z1."""
    load = np.linspace(0.0, z1, n)
    unload = np.linspace(z1, 0.0, n)
    reload = np.linspace(0.0, z2, 2 * n)
    z_max, out = 0.0, []
    for z in np.concatenate([load, unload, reload]):
        p, z_max = plate_pressure(z, z_max, b, soil)
        out.append((z, float(p)))
    zs, ps = np.array(out).T
    return zs, ps, (slice(0, n), slice(n, 2 * n), slice(2 * n, 4 * n))


@pytest.mark.parametrize("soil", [SOILS["sandy_loam"], SOILS["clayey_soil"], WONG_SOIL], ids=lambda s: s.name)
def test_plate_test_load_unload_reload(soil):
    """Plate r = 0.15 m: loading on the Bekker curve within 2 %, unloading slope k_u, residual
    sinkage z1 - p1 / k_u, reloading rejoins the virgin curve at p1."""
    b, z1, z2 = 0.15, 0.04, 0.07
    zs, ps, (load, unload, reload) = _plate_test(soil, b, z1, z2)
    bekker = (soil.k_c / b + soil.k_phi) * zs**soil.n  # the closed-form curve, written here
    m = zs[load] > 1e-3
    np.testing.assert_allclose(ps[load][m], bekker[load][m], rtol=0.02)
    p1 = (soil.k_c / b + soil.k_phi) * z1**soil.n
    k_u = soil.k_0 + soil.A_u * z1  # Wong's unloading modulus at z1
    zu, pu = zs[unload], ps[unload]
    on = pu > 0.05 * p1
    slope = np.polyfit(zu[on], pu[on], 1)[0]
    assert slope == pytest.approx(k_u, rel=0.01)
    residual = z1 - p1 / k_u
    assert zu[np.argmax(pu <= 0.0)] == pytest.approx(residual, abs=2 * z1 / 400)
    assert residual_sinkage(z1, b, soil) == pytest.approx(residual, rel=1e-9)
    zr, pr = zs[reload], ps[reload]
    below = zr < residual - 1e-4
    assert np.all(pr[below] == 0.0)  # the plate is above the permanent footprint
    at = np.argmin(np.abs(zr - z1))
    assert pr[at] == pytest.approx(p1, rel=0.01)
    beyond = zr > z1 + 1e-3
    np.testing.assert_allclose(pr[beyond], bekker[reload][beyond], rtol=0.02)


def test_two_plate_radii_recover_kc_and_kphi():
    """Bevameter: from log p = log k(b) + n log z on two plates, and k(b) = k_c / b + k_phi, a
    linear fit recovers the soil's k_c, k_phi and n within 1 %."""
    soil = SOILS["clayey_soil"]
    z = np.linspace(0.005, 0.06, 50)
    ks, ns = [], []
    for b in (0.1, 0.2):
        p = np.array([float(plate_pressure(zi, 0.0, b, soil)[0]) for zi in z])
        n, logk = np.polyfit(np.log(z), np.log(p), 1)
        ks.append(math.exp(logk))
        ns.append(n)
    k_c, k_phi = np.polyfit([1 / 0.1, 1 / 0.2], ks, 1)
    assert ns == pytest.approx([soil.n, soil.n], rel=0.01)
    assert k_c == pytest.approx(soil.k_c, rel=0.01)
    assert k_phi == pytest.approx(soil.k_phi, rel=0.01)


# -- the cap integral --------------------------------------------------------------------------------
def _quad_sphere_soil(delta, delta_max, soil, R=R):
    """Point law over the cap by scipy quadrature in rho (the plastic surface under each point is
    the cap at delta_max; Wong's line with the footprint's k_u)."""
    a_m = math.sqrt(delta_max * (2 * R - delta_max)) if delta_max < R else R
    k = soil.k_c / a_m + soil.k_phi
    k_u = soil.k_0 + soil.A_u * delta_max

    def p(rho):
        h = R - math.sqrt(R * R - rho * rho)
        z_u, z = delta_max - h, delta - h
        if z_u <= 0:
            return 0.0
        return max(k * z_u**soil.n - k_u * (z_u - z), 0.0) * 2 * math.pi * rho

    return quad(p, 0.0, a_m, limit=200, epsabs=1e-9, epsrel=1e-10)[0]


@pytest.mark.parametrize("soil", [SOILS["sandy_loam"], SOILS["lete_sand"], WONG_SOIL], ids=lambda s: s.name)
@pytest.mark.parametrize(
    "delta, delta_max", [(0.01, 0.01), (0.05, 0.05), (0.049, 0.05), (0.0495, 0.05), (0.03, 0.05), (0.13, 0.13)]
)
def test_sphere_soil_force_is_the_cap_integral(soil, delta, delta_max):
    """Closed form against scipy quadrature of the point law, 1e-6 relative (loading, unloading, sunk past R)."""
    expected = _quad_sphere_soil(delta, delta_max, soil)
    got = sphere_force_soil(delta, delta_max, R, soil)
    assert got == pytest.approx(expected, rel=1e-6, abs=1e-6)


def test_sphere_soil_unloads_to_a_footprint():
    """After loading to 8 kN the sphere is free above the residual depth and loaded below it."""
    soil = SOILS["sandy_loam"]
    from scipy.optimize import brentq

    dm = brentq(lambda d: _quad_sphere_soil(d, d, soil) - 8000.0, 1e-4, 0.3)
    resid = dm - (soil.k_c / math.sqrt(dm * (2 * R - dm)) + soil.k_phi) * dm**soil.n / soil.k_0
    assert 0 < resid < dm
    assert sphere_force_soil(resid - 1e-5, dm, R, soil) == 0.0
    assert sphere_force_soil(resid + 1e-4, dm, R, soil) > 0.0
    assert sphere_force_soil(dm, dm, R, soil) == pytest.approx(8000.0, rel=1e-6)


# -- foam ----------------------------------------------------------------------------------------------
def test_pe33_foam_passes_the_datasheet_points():
    """Plastazote LD33: 40 / 75 / 115 / 175 kPa at 25 / 40 / 50 / 60 % (within 2 %); 'epe' is that
    scaled by (25/33)^2."""
    eps = np.array([0.25, 0.40, 0.50, 0.60])
    data = np.array([40e3, 75e3, 115e3, 175e3])
    np.testing.assert_allclose(foam_stress(eps, FOAMS["pe33"]), data, rtol=0.02)
    np.testing.assert_allclose(foam_stress(eps, FOAMS["epe"]), data * (25 / 33) ** 2, rtol=0.02)
    f = FOAMS["epe"]
    assert foam_stress(1e-6, f) / 1e-6 == pytest.approx(f.E, rel=0.03)  # the initial modulus


def test_foam_hysteresis_loop():
    """Unloading lies below loading, meets it at eps_max, ends at zero stress (no set), and the
    loop dissipates 20-60 % of the loading work to 50 % strain."""
    f = foam_preset("epe")
    e = np.linspace(0, 0.5, 2001)
    up, down = foam_stress(e, f), foam_unloading_stress(e, 0.5, f)
    assert np.all(down[1:-1] < up[1:-1]) and down[-1] == pytest.approx(up[-1]) and down[0] == 0.0
    loss = 1 - np.trapezoid(down, e) / np.trapezoid(up, e)
    print(f"foam loop loss: {100 * loss:.1f} %")
    assert 0.2 < loss < 0.6


@pytest.mark.parametrize(
    "t, delta", [(0.04, 0.005), (0.04, 0.02), (0.04, 0.035), (0.1, 0.005), (0.1, 0.035), (0.1, 0.085)]
)
def test_sphere_foam_force_is_the_cap_integral(t, delta):
    """Tabulated cap force against scipy quadrature of the loading stress over the cap, 1e-4 relative
    (strains up to 0.875, within the table)."""
    f = FOAMS["epe"]

    def integrand(rho):
        z = delta - (R - math.sqrt(R * R - rho * rho))
        return float(foam_stress(z / t, f)) * 2 * math.pi * rho if z > 0 else 0.0

    a = math.sqrt(delta * (2 * R - delta))
    expected = quad(integrand, 0, a, limit=200, epsrel=1e-10)[0]
    assert sphere_force_foam(delta, delta, R, t, f) == pytest.approx(expected, rel=1e-4)
    # unloading: the centre's factor h + (1 - h)(delta / delta_max)^s
    ratio = 0.8
    F_u = sphere_force_foam(ratio * delta, delta, R, t, f)
    assert F_u == pytest.approx(
        sphere_force_foam(ratio * delta, ratio * delta, R, t, f) * (f.hysteresis + (1 - f.hysteresis) * ratio**f.shape),
        rel=1e-12,
    )


# -- shear ---------------------------------------------------------------------------------------------
def test_mohr_coulomb_and_janosi():
    s = SOILS["sandy_loam"]
    assert shear_strength(100e3, s) == pytest.approx(1.72e3 + 100e3 * math.tan(math.radians(29.0)))
    assert janosi_shear(s.shear_K, 100e3, s) == pytest.approx(shear_strength(100e3, s) * (1 - math.exp(-1)))
    assert janosi_shear(1.0, 100e3, s) == pytest.approx(shear_strength(100e3, s), rel=1e-12)


# -- bad input -----------------------------------------------------------------------------------------
def test_bad_parameters_raise():
    with pytest.raises(InvalidInputError, match=r"unknown soil 'mud'; known: \['clayey_soil'"):
        soil_preset("mud")
    with pytest.raises(InvalidInputError, match="unknown foam 'eps'"):
        foam_preset("eps")
    with pytest.raises(InvalidInputError, match=r"k_phi=-1.0 must be a finite number > 0"):
        SoilParameters("x", 1.0, -1.0, 1.0, 0.0, 30.0, 0.01, 1e8)
    with pytest.raises(InvalidInputError, match="friction_deg=95"):
        SoilParameters("x", 1.0, 1e6, 1.0, 0.0, 95, 0.01, 1e8)
    with pytest.raises(InvalidInputError, match="hysteresis=1.5"):
        FoamParameters("x", 1e5, 1e4, 1e4, 1.0, 1.5, 2.0, 0.8, 0.005)
    with pytest.raises(InvalidInputError, match="plate radius b="):
        bekker_pressure(0.01, 0.0, SOILS["dry_sand"])
    with pytest.raises(InvalidInputError, match="foam thickness=0.0"):
        sphere_force_foam(0.01, 0.01, R, 0.0, FOAMS["epe"])
    with pytest.raises(InvalidInputError, match="foam strain 1.0 must be < 1"):
        foam_stress(1.0, FOAMS["epe"])
