"""Deformable ground as material laws: plastic soil (Bekker-Wong) and crushable polyethylene foam.

Two materials, each a frozen dataclass with named presets whose numbers come from published tables:

* :class:`SoilParameters`, natural soil.
  - Loading follows Bekker's pressure-sinkage law ``p = (k_c / b + k_phi) z^n`` (M. G. Bekker,
    *Theory of Land Locomotion*, 1956; J. Y. Wong, *Theory of Ground Vehicles*, Wiley, Ch. 2),
    with ``b`` the radius of the loaded circle.
  - Unloading and reloading follow Wong's elastic line ``p = p_u - k_u (z_u - z)``, with
    ``k_u = k_0 + A_u z_u`` (Wong, *Theory of Ground Vehicles*, Sec. 2.4; *Terramechanics and
    Off-Road Vehicle Engineering*, Ch. 4). ``A_u = 0`` is the constant elastic modulus ``K_e`` of
    Chrono's Soil Contact Model (projectchrono/chrono,
    ``src/chrono_vehicle/terrain/SCMTerrain.cpp``: elastic trial ``K_e (z - z_p)``, yield onto
    the Bekker curve, a permanent sinkage ``z_p``). Below the largest past pressure the sinkage is
    therefore permanent: a foot leaves a footprint.
  - Shear is limited by Mohr-Coulomb, ``tau_max = c + sigma tan(phi)``, and builds up along
    Janosi and Hanamoto's ``tau = tau_max (1 - exp(-j / K))`` (1961).
* :class:`FoamParameters`, crushable closed-cell polyethylene foam (the EPE plates of the paper's
  Section 4.2): linear elastic, a stress plateau, then densification, in the additive form
  ``sigma = sigma_p (1 - exp(-E eps / sigma_p)) + C (eps / (1 - eps))^m`` (a Rusch-type sum of a
  saturating term and a densification term, cf. L. J. Gibson and M. F. Ashby, *Cellular Solids*,
  2nd ed., 1997, Ch. 5, for the three regimes). Unloading is hysteretic and leaves no set
  (polyethylene foam is resilient: U. E. Ozturk and G. Anlas, J. Polym. Eng. 27(8), 2007; the
  paper calls the EPE deformation elastic).

The sphere foot. A sphere of radius ``R`` whose lowest point lies ``delta`` below the ground's
original surface presses the surface point at distance ``rho`` from its axis by
``z(rho) = delta - (R - sqrt(R^2 - rho^2))``. With ``u = sqrt(R^2 - rho^2)`` (so
``rho d rho = -u du``) and ``w = z = u - (R - delta)``, the law integrated over the cap is one
integral over the sinkage ``w`` of the cap's points:
``F = int_0^a p(z(rho)) 2 pi rho d rho = 2 pi int_0^delta p(w) (w + R - delta) dw`` (from
``max(0, delta - R)`` once the sphere has sunk deeper than its radius). For Bekker loading and
Wong unloading with a constant ``k_u`` per footprint, it has a closed form (:func:`sphere_force_soil`); for the foam it
is tabulated (:func:`sphere_force_foam`).

The footprint of a foot is one number, ``delta_max``, its largest past penetration at that place
(the plastic surface of every cap point follows from it, because unloading moves every point of
the cap by the same ``delta_max - delta``). :class:`DeformableGround` keeps it per foot, applies
the force to MuJoCo every physics step (:meth:`DeformableGround.apply`), and keeps the footprints
that remain (:meth:`DeformableGround.footprints`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import InvalidInputError

try:  # numba compiles the per-step kernel; without it the same code runs in the interpreter
    import numba as _numba

    _njit = _numba.njit(cache=True, fastmath=False, nogil=True)
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - numba is in the sim extra
    _numba = None
    HAVE_NUMBA = False

    def _njit(func):
        return func


def _finite(owner: str, name: str, value, low: float | None = None, strict: bool = False) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok and low is not None:
        ok = value > low if strict else value >= low
    if not ok:
        bound = "" if low is None else (f" > {low}" if strict else f" >= {low}")
        raise InvalidInputError(f"{owner}.{name}={value!r} must be a finite number{bound}")


# ------------------------------------------------------------------------------------------------
# Materials
# ------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SoilParameters:
    """A natural soil (Bekker loading, Wong unloading, Mohr-Coulomb and Janosi shear).

    Attributes:
        name: label.
        k_c: cohesive modulus of deformation [N/m^(n+1)].
        k_phi: frictional modulus of deformation [N/m^(n+2)].
        n: exponent of deformation [-].
        cohesion: c of Mohr-Coulomb [Pa].
        friction_deg: angle of internal shearing resistance phi [deg].
        shear_K: Janosi's shear deformation modulus K [m].
        k_0: unloading modulus at zero sinkage, ``k_u = k_0 + A_u z_u`` [Pa/m].
        A_u: growth of the unloading modulus with the sinkage [Pa/m^2].
        damping: viscous pressure per normal speed, SCM's ``R`` [Pa s/m].
        shear_relaxation: Kelvin-Voigt time of the shear spring, the tangential damping over the
            Janosi stiffness [s].
        source: where the numbers come from.
    """

    name: str
    k_c: float
    k_phi: float
    n: float
    cohesion: float
    friction_deg: float
    shear_K: float
    k_0: float
    A_u: float = 0.0
    damping: float = 3.0e4
    shear_relaxation: float = 0.1
    source: str = ""

    def __post_init__(self):
        owner = f"SoilParameters({self.name!r})"
        for name in ("k_c", "cohesion", "A_u", "damping", "shear_relaxation"):
            _finite(owner, name, getattr(self, name), 0.0)
        for name in ("k_phi", "n", "shear_K", "k_0"):
            _finite(owner, name, getattr(self, name), 0.0, strict=True)
        _finite(owner, "friction_deg", self.friction_deg, 0.0)
        if self.friction_deg >= 90.0:
            raise InvalidInputError(f"{owner}.friction_deg={self.friction_deg} must be < 90 deg")
        if self.n > 3.0:
            raise InvalidInputError(f"{owner}.n={self.n} must be <= 3 (Bekker exponents are 0.1-1.5)")

    @property
    def tan_phi(self) -> float:
        return math.tan(math.radians(self.friction_deg))

    def unloading_modulus(self, z_u):
        """Wong's ``k_u = k_0 + A_u z_u`` [Pa/m] for unloading from the sinkage ``z_u`` [m]."""
        return self.k_0 + self.A_u * np.asarray(z_u, dtype=float)


@dataclass(frozen=True)
class FoamParameters:
    """A crushable closed-cell foam: elastic, plateau, densification, hysteretic unloading.

    Loading stress ``sigma_L = plateau (1 - exp(-E eps / plateau)) + C (eps / (1 - eps))^m``.
    Unloading and reloading below the largest past strain ``eps_max``:
    ``sigma_U = sigma_L(eps) (h + (1 - h) (eps / eps_max)^s)``, which meets the loading curve at
    ``eps_max`` and returns to zero stress at zero strain (no set).

    Attributes:
        name: label.
        E: initial (elastic) modulus [Pa].
        plateau: plateau stress of the saturating term [Pa].
        C: densification stress scale [Pa].
        m: densification exponent [-].
        hysteresis: ``h`` in [0, 1], the unloading stress as a fraction of the loading stress
            at small ``eps / eps_max`` [-].
        shape: ``s`` >= 1, the shape of the unloading curve [-].
        friction: foot-foam friction coefficient [-].
        shear_K: shear displacement at which the tangential force approaches its limit [m].
        damping: viscous pressure per normal speed [Pa s/m].
        shear_relaxation: Kelvin-Voigt time of the shear spring [s].
        eps_table: strain where the tabulated law ends; beyond it the stress goes on along its
            tangent, until the rigid floor under the foam stops the foot [-].
        source: where the numbers come from.
    """

    name: str
    E: float
    plateau: float
    C: float
    m: float
    hysteresis: float
    shape: float
    friction: float
    shear_K: float
    damping: float = 3.0e4
    shear_relaxation: float = 0.1
    eps_table: float = 0.9
    source: str = ""

    def __post_init__(self):
        owner = f"FoamParameters({self.name!r})"
        for name in ("E", "plateau", "C", "m", "shear_K", "shape"):
            _finite(owner, name, getattr(self, name), 0.0, strict=True)
        for name in ("damping", "shear_relaxation", "friction"):
            _finite(owner, name, getattr(self, name), 0.0)
        if not (isinstance(self.hysteresis, (int, float)) and 0.0 <= self.hysteresis <= 1.0):
            raise InvalidInputError(f"{owner}.hysteresis={self.hysteresis!r} must lie in [0, 1]")
        if self.shape < 1.0:
            raise InvalidInputError(f"{owner}.shape={self.shape} must be >= 1")
        if not (isinstance(self.eps_table, (int, float)) and 0.5 <= self.eps_table < 1.0):
            raise InvalidInputError(f"{owner}.eps_table={self.eps_table!r} must lie in [0.5, 1)")


#: Wong's tables of Bekker and Mohr-Coulomb values (J. Y. Wong, *Theory of Ground Vehicles*, Wiley,
#: table "Values of terrain parameters", after Bekker and the Land Locomotion Laboratory (LLL) and
#: Wong's own measurements); k_c in N/m^(n+1), k_phi in N/m^(n+2) (the book's kN units x 1000).
#: No k_0 / A_u were found for these soils: the unloading modulus is the constant K_e = 2e8 Pa/m of
#: the "mid" soil of Chrono's SCM (SCMTerrain: soft 4e7, mid 2e8, hard 4e8 Pa/m), with SCM's
#: damping R = 3e4 Pa s/m. Janosi's K: Wong gives about 1 cm for firm sandy soil and 2.5 cm for
#: loose sand and remoulded clay (Theory of Ground Vehicles, Sec. 2.5); 2.5 cm for the loose soils
#: below, 1 cm for the firm ones.
_WONG = "J. Y. Wong, Theory of Ground Vehicles, table of terrain values (k_c, k_phi, n, c, phi)"
_SCM_KE = "K_e, R: Chrono SCM 'mid' soil (projectchrono/chrono SCMTerrain)"
SOILS: dict[str, SoilParameters] = {
    "dry_sand": SoilParameters(
        "dry_sand", 0.99e3, 1528.43e3, 1.1, 1.04e3, 28.0, 0.025, 2.0e8, source=f"{_WONG}: dry sand (LLL); {_SCM_KE}"
    ),
    "sandy_loam": SoilParameters(
        "sandy_loam",
        5.27e3,
        1515.04e3,
        0.7,
        1.72e3,
        29.0,
        0.025,
        2.0e8,
        source=f"{_WONG}: sandy loam, 15 % moisture (LLL); {_SCM_KE}",
    ),
    "clayey_soil": SoilParameters(
        "clayey_soil",
        13.19e3,
        692.15e3,
        0.5,
        4.14e3,
        13.0,
        0.025,
        2.0e8,
        source=f"{_WONG}: clayey soil, 38 % moisture (Thailand); {_SCM_KE}",
    ),
    "rubicon_sandy_loam": SoilParameters(
        "rubicon_sandy_loam",
        6.9e3,
        752e3,
        0.66,
        3.7e3,
        29.8,
        0.025,
        2.0e8,
        source=f"{_WONG}: Rubicon sandy loam (Wong); {_SCM_KE}",
    ),
    "upland_sandy_loam": SoilParameters(
        "upland_sandy_loam",
        74.6e3,
        2080e3,
        1.10,
        3.3e3,
        33.7,
        0.01,
        2.0e8,
        source=f"{_WONG}: upland sandy loam (Wong); {_SCM_KE}",
    ),
    "lete_sand": SoilParameters(
        "lete_sand",
        102e3,
        5301e3,
        0.793,
        1.3e3,
        31.1,
        0.012,
        4.0e8,
        source=f"{_WONG}: LETE sand (Wong); K_e 4e8 Pa/m, K 1.2 cm, R: Chrono SCM 'hard' soil (LETE sand)",
    ),
}
#: The soil of the natural slope (``"slope"``): Wong's LETE sand. The paper does not name its soil.
#: The choice follows from the foot, not from any table: LETE sand is the only preset in which the
#: URDF's sphere foot (r = 0.1 m) stays within its radius under a tripod's 12 kN (62 mm; 31 mm at
#: the standing 4.1 kN), so that the sphere model holds and the 0.15 m step height of Table 5
#: lifts the foot out of its footprint. In Wong's sandy loam it sinks 109-167 mm under 8-12 kN,
#: and the swing feet then plough through the soil (docs/ground.md, docs/results.md).
DEFAULT_SOIL = "lete_sand"

#: Polyethylene foam. The stresses are those of Zotefoams' Plastazote LD33 datasheet (crosslinked
#: LDPE foam, 33 kg/m^3, EN ISO 3386-1: 40 / 75 / 115 / 175 kPa at 25 / 40 / 50 / 60 % compression),
#: fitted by the loading law within 1 %. No stress-strain data of 20-30 kg/m^3 EPE was found: the
#: "epe" preset scales them to 25 kg/m^3 by Gibson and Ashby's square law of density (sigma ~ rho^2,
#: Cellular Solids Ch. 5), a factor (25/33)^2 = 0.574 (an assumption). Its initial modulus,
#: 0.4 MPa, lies within the dynamic modulus 0.22-0.6 MPa that a Russian EPE datasheet (Izolon NPE,
#: 19-35 kg/m^3, compressive strength >= 15 kPa at 25 %) gives; 0.6 MPa for LD33. The unloading
#: curve (h = 0.3, s = 2) is an assumption: no unloading data was found; it dissipates about 40 % of
#: the work of a cycle to 50 % strain. That hysteresis is rate-independent and loses nothing in a
#: small cycle below the largest past strain, where real foam is viscoelastic: a viscous pressure of
#: 3e5 Pa s/m per normal speed (an assumption) damps the robot's bounce on the foam (about 0.3 of
#: critical). Friction 0.8 and K = 5 mm are assumptions too.
_LD33 = "Zotefoams Plastazote LD33 datasheet (40/75/115/175 kPa at 25/40/50/60 %)"
FOAMS: dict[str, FoamParameters] = {
    "epe": FoamParameters(
        "epe",
        E=0.4e6,
        plateau=6.364e3,
        C=59.06e3,
        m=1.157,
        hysteresis=0.3,
        shape=2.0,
        friction=0.8,
        shear_K=0.005,
        damping=3.0e5,
        source=f"{_LD33}, scaled by (25/33)^2 to 25 kg/m^3 EPE (assumption)",
    ),
    "pe33": FoamParameters(
        "pe33",
        E=0.6e6,
        plateau=11.09e3,
        C=102.9e3,
        m=1.157,
        hysteresis=0.3,
        shape=2.0,
        friction=0.8,
        shear_K=0.005,
        damping=3.0e5,
        source=_LD33,
    ),
}
#: The foam of the artificial soft terrain (``"soft"``).
DEFAULT_FOAM = "epe"


def soil_preset(name: str) -> SoilParameters:
    """The soil preset ``name`` (:data:`SOILS`); InvalidInputError names the known ones."""
    key = str(name).strip().lower()
    if key not in SOILS:
        raise InvalidInputError(f"unknown soil {name!r}; known: {sorted(SOILS)}")
    return SOILS[key]


def foam_preset(name: str) -> FoamParameters:
    """The foam preset ``name`` (:data:`FOAMS`); InvalidInputError names the known ones."""
    key = str(name).strip().lower()
    if key not in FOAMS:
        raise InvalidInputError(f"unknown foam {name!r}; known: {sorted(FOAMS)}")
    return FOAMS[key]


# ------------------------------------------------------------------------------------------------
# Soil: point laws
# ------------------------------------------------------------------------------------------------
def bekker_pressure(z, b, soil: SoilParameters):
    """Bekker's ``p = (k_c / b + k_phi) z^n`` [Pa] at sinkage ``z`` [m] under a plate of radius ``b`` [m].

    Negative sinkage gives zero pressure.
    """
    z = np.maximum(np.asarray(z, dtype=float), 0.0)
    b = np.asarray(b, dtype=float)
    if np.any(b <= 0):
        raise InvalidInputError(f"plate radius b={b} m must be > 0")
    return (soil.k_c / b + soil.k_phi) * z**soil.n


def plate_pressure(z, z_max, b, soil: SoilParameters):
    """Pressure under a flat plate along a load path, and the new largest sinkage (Wong).

    Loading beyond ``z_max`` follows Bekker's curve; below it, Wong's line
    ``p = p_u - k_u (z_u - z)`` with ``z_u = z_max``, ``p_u`` Bekker's pressure there and
    ``k_u = k_0 + A_u z_u``; zero where the line goes negative (the plate has left the soil).

    Args:
        z: sinkage [m].
        z_max: largest past sinkage [m] (0 for virgin soil).
        b: plate radius [m].
        soil: the soil.

    Returns:
        ``(p [Pa], z_max' [m])``.
    """
    z = np.asarray(z, dtype=float)
    z_u = np.maximum(np.asarray(z_max, dtype=float), z)
    p_u = bekker_pressure(z_u, b, soil)
    p = np.maximum(p_u - soil.unloading_modulus(z_u) * (z_u - z), 0.0)
    return p, z_u


def residual_sinkage(z_max, b, soil: SoilParameters):
    """Sinkage left after unloading from ``z_max`` [m] under a plate of radius ``b``: ``z_u - p_u / k_u``."""
    p_u = bekker_pressure(z_max, b, soil)
    return np.maximum(np.asarray(z_max, dtype=float) - p_u / soil.unloading_modulus(z_max), 0.0)


def shear_strength(sigma, soil: SoilParameters):
    """Mohr-Coulomb ``tau_max = c + sigma tan(phi)`` [Pa] at normal pressure ``sigma`` [Pa]."""
    return soil.cohesion + np.maximum(np.asarray(sigma, dtype=float), 0.0) * soil.tan_phi


def janosi_shear(j, sigma, soil: SoilParameters):
    """Janosi-Hanamoto ``tau = tau_max (1 - exp(-j / K))`` [Pa] at shear displacement ``j`` [m]."""
    return shear_strength(sigma, soil) * (1.0 - np.exp(-np.abs(np.asarray(j, dtype=float)) / soil.shear_K))


# ------------------------------------------------------------------------------------------------
# The sphere foot's cap
# ------------------------------------------------------------------------------------------------
def cap_radius(delta, R):
    """Radius [m] of the circle where a sphere of radius ``R`` cuts a plane ``delta`` above its bottom."""
    d = np.clip(np.asarray(delta, dtype=float), 0.0, R)
    return np.sqrt(d * (2.0 * R - d))


@_njit
def _soil_cap_force(delta, delta_max, R, k_c, k_phi, n, k_0, A_u):
    """Closed form of ``2 pi int_{w*}^{dm} (k w^n - k_u D)(w + R - dm) dw`` (module docstring)."""
    dm = delta_max
    if dm <= 0.0:
        return 0.0
    b = math.sqrt(dm * (2.0 * R - dm)) if dm < R else R
    k = k_c / b + k_phi
    ku = k_0 + A_u * dm
    D = dm - delta
    if D < 0.0:
        D = 0.0
    w0 = 0.0
    if D > 0.0:
        w0 = (ku * D / k) ** (1.0 / n)
        if w0 >= dm:
            return 0.0
    if w0 < dm - R:  # sunk deeper than the sphere's radius: the rim's points are at dm - R
        w0 = dm - R
    c0 = R - dm
    n1, n2 = n + 1.0, n + 2.0
    P = (dm**n1) * (dm / n2 + c0 / n1) - (w0**n1) * (w0 / n2 + c0 / n1)
    Q = (dm * (0.5 * dm + c0)) - (w0 * (0.5 * w0 + c0))
    return 2.0 * math.pi * (k * P - ku * D * Q)


def sphere_force_soil(delta, delta_max, R: float, soil: SoilParameters):
    """Normal force [N] of the soil on a sphere foot, the point law integrated over its cap.

    Every point of the cap has unloaded by the same ``delta_max - delta`` (Wong's line, with the
    footprint's ``k_u = k_0 + A_u delta_max``); loading (``delta >= delta_max``) is Bekker's curve
    with ``b`` the cap radius at ``delta``. Closed form (module docstring).

    Args:
        delta: penetration of the sphere's bottom below the original surface [m].
        delta_max: the footprint's largest past penetration [m] (raised to ``delta`` if smaller).
        R: sphere radius [m].
        soil: the soil.
    """
    delta = np.asarray(delta, dtype=float)
    dmax = np.maximum(np.asarray(delta_max, dtype=float), delta)
    out = np.empty(np.broadcast(delta, dmax).shape)
    it = np.nditer([*np.broadcast_arrays(delta, dmax), out], op_flags=[["readonly"], ["readonly"], ["writeonly"]])
    for d, dm, o in it:
        o[...] = _soil_cap_force(float(d), float(dm), float(R), soil.k_c, soil.k_phi, soil.n, soil.k_0, soil.A_u)
    return out if out.ndim else float(out)


# ------------------------------------------------------------------------------------------------
# Foam
# ------------------------------------------------------------------------------------------------
def foam_stress(eps, foam: FoamParameters):
    """Loading stress [Pa] of the foam at engineering strain ``eps`` in [0, 1) (class docstring)."""
    e = np.clip(np.asarray(eps, dtype=float), 0.0, None)
    if np.any(e >= 1.0):
        raise InvalidInputError(f"foam strain {np.max(e)} must be < 1")
    return foam.plateau * (1.0 - np.exp(-foam.E * e / foam.plateau)) + foam.C * (e / (1.0 - e)) ** foam.m


def foam_unloading_stress(eps, eps_max, foam: FoamParameters):
    """Stress [Pa] below the largest past strain ``eps_max``: ``sigma_L(eps) (h + (1 - h)(eps / eps_max)^s)``."""
    e = np.clip(np.asarray(eps, dtype=float), 0.0, None)
    em = np.maximum(np.asarray(eps_max, dtype=float), e)
    ratio = np.divide(e, em, out=np.ones(np.broadcast(e, em).shape), where=em > 0)
    return foam_stress(e, foam) * (foam.hysteresis + (1.0 - foam.hysteresis) * ratio**foam.shape)


#: Points of the foam tables over [0, eps_table].
_FOAM_TABLE_POINTS = 4001


@dataclass(frozen=True, eq=False)
class FoamTable:
    """Tabulated loading law of a foam: ``sigma``, ``G0 = int sigma``, ``G1 = int eps sigma`` on a uniform grid.

    Beyond ``eps_table`` the stress goes on along its tangent there (integrated in closed form).
    """

    foam: FoamParameters
    step: float
    values: np.ndarray = field(repr=False)  # (3, N): sigma, G0, G1

    @classmethod
    def build(cls, foam: FoamParameters) -> FoamTable:
        from scipy.integrate import cumulative_simpson

        eps = np.linspace(0.0, foam.eps_table, _FOAM_TABLE_POINTS)
        sigma = foam_stress(eps, foam)
        G0 = cumulative_simpson(sigma, x=eps, initial=0.0)
        G1 = cumulative_simpson(eps * sigma, x=eps, initial=0.0)
        values = np.ascontiguousarray(np.vstack([sigma, G0, G1]))
        values.setflags(write=False)
        return cls(foam, float(eps[1] - eps[0]), values)


@_njit
def _foam_integrals(e, table, step):
    """``G0(e) = int_0^e sigma``, ``G1(e) = int_0^e eps sigma`` from the table, linear beyond its end."""
    n = table.shape[1]
    last = (n - 1) * step
    if e <= last:
        x = e / step
        i = int(x)
        if i >= n - 1:
            i = n - 2
        f = x - i
        return table[1, i] + f * (table[1, i + 1] - table[1, i]), table[2, i] + f * (table[2, i + 1] - table[2, i])
    s0 = table[0, n - 1]  # beyond the table: sigma = s0 + s1 (eps - last)
    s1 = (table[0, n - 1] - table[0, n - 2]) / step
    u = e - last
    G0 = table[1, n - 1] + s0 * u + 0.5 * s1 * u * u
    G1 = table[2, n - 1] + (s0 - s1 * last) * (e * e - last * last) / 2.0 + s1 * (e**3 - last**3) / 3.0
    return G0, G1


@_njit
def _foam_cap_force(delta, delta_max, R, t, table, step, hysteresis, shape):
    """``2 pi [t^2 G1(delta/t) + (R - delta) t G0(delta/t)]`` times the unloading factor."""
    if delta <= 0.0 or t <= 0.0:
        return 0.0
    G0, G1 = _foam_integrals(delta / t, table, step)
    if delta > R:  # deeper than the sphere's radius: the rim's points are at delta - R
        L0, L1 = _foam_integrals((delta - R) / t, table, step)
        G0, G1 = G0 - L0, G1 - L1
    F = 2.0 * math.pi * (t * t * G1 + (R - delta) * t * G0)
    if delta < delta_max:
        F *= hysteresis + (1.0 - hysteresis) * (delta / delta_max) ** shape
    return F


_FOAM_TABLES: dict[FoamParameters, FoamTable] = {}


def foam_table(foam: FoamParameters) -> FoamTable:
    """The :class:`FoamTable` of ``foam`` (built once per process)."""
    if foam not in _FOAM_TABLES:
        _FOAM_TABLES[foam] = FoamTable.build(foam)
    return _FOAM_TABLES[foam]


def sphere_force_foam(delta, delta_max, R: float, thickness: float, foam: FoamParameters):
    """Normal force [N] of a foam layer of ``thickness`` [m] on a sphere foot.

    Loading: the point law at strain ``z(rho) / thickness`` integrated over the cap, from the
    tabulated integrals of the stress. Unloading (``delta < delta_max``): the loading force times
    the unloading factor of the cap's centre, ``h + (1 - h)(delta / delta_max)^s`` (the point
    law's factor applied to the whole cap: an approximation, exact for a flat plate).
    """
    if not (math.isfinite(thickness) and thickness > 0):
        raise InvalidInputError(f"foam thickness={thickness} m must be a positive finite number")
    tab = foam_table(foam)
    d = np.asarray(delta, dtype=float)
    dm = np.maximum(np.asarray(delta_max, dtype=float), d)
    out = np.empty(np.broadcast(d, dm).shape)
    it = np.nditer([*np.broadcast_arrays(d, dm), out], op_flags=[["readonly"], ["readonly"], ["writeonly"]])
    for x, xm, o in it:
        o[...] = _foam_cap_force(
            float(x), float(xm), float(R), float(thickness), tab.values, tab.step, foam.hysteresis, foam.shape
        )
    return out if out.ndim else float(out)
