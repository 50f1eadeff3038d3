"""Contact materials of the terrains: MuJoCo ``solref`` / ``solimp`` / ``friction`` per ground type.

MuJoCo's contacts are soft constraints. At rest, a contact with impedance ``d`` (from ``solimp``)
and reference stiffness ``k = 1 / (dmax^2 timeconst^2 dampratio^2)`` (from ``solref``) settles
where ``d k r = (1 - d) a0``: the penetration ``r`` grows with the load (``a0`` is the
unconstrained acceleration of the contact point, load / effective mass) and with ``timeconst``
(for a given stiffness, a larger ``dampratio`` with a proportionally shorter ``timeconst`` damps
more: the reference damping is ``2 / (dmax timeconst)``).
A rigid ground therefore uses a short time constant and an impedance close to 1, and the
compliant grounds a long time constant and a low, penetration-dependent impedance (``solimp``
width of a fraction of the layer thickness, so that the contact stiffens as the foam densifies).

The values below were tuned in MuJoCo with the 2.5 t hexapod standing on six feet (about
4.1 kN per foot, the foot's effective mass about 60 kg through its leg joint, armature and
actuator damping) at a 0.5 ms time step; the sinkages they give are measured by
``tests/test_sim_terrain.py`` and stated in each docstring. They are equivalent force
stiffnesses, not material laws: MuJoCo scales a contact's stiffness with the effective mass
of the bodies in contact, so they hold for this robot and these actuator settings.

Since the grounds became material laws (:mod:`hexocp.sim.soil`, :mod:`hexocp.sim.ground`), the
terrains use only :data:`RIGID` (floors, rigid slopes) and :data:`PLYWOOD` here. :data:`SOIL` and
:func:`foam` are the elastic-contact grounds of hexocp 0.2, kept for comparison (a terrain geom
given them is an elastic MuJoCo contact, with no plastic sinkage and no footprint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import InvalidInputError

#: Thickness of one EPE plate of the artificial soft terrain [m] (paper, Section 4.2).
EPE_PLATE_THICKNESS = 0.02
#: Foam thickness at which :func:`foam` gives its reference softness: two plates [m].
FOAM_REFERENCE_THICKNESS = 2 * EPE_PLATE_THICKNESS


@dataclass(frozen=True)
class ContactMaterial:
    """Contact parameters of one ground material (assigned to the terrain geoms, priority 1).

    Attributes:
        name: label of the material.
        solref: ``(timeconst [s], dampratio [-])`` of MuJoCo's contact reference dynamics.
        solimp: ``(dmin, dmax, width [m], midpoint, power)`` of MuJoCo's contact impedance.
        friction: ``(sliding [-], torsional [m], rolling [m])`` friction coefficients.
    """

    name: str
    solref: tuple[float, float]
    solimp: tuple[float, float, float, float, float]
    friction: tuple[float, float, float]

    def __post_init__(self):
        timeconst, dampratio = self.solref
        if not (math.isfinite(timeconst) and timeconst > 0 and math.isfinite(dampratio) and dampratio > 0):
            raise InvalidInputError(f"material {self.name!r}: solref={self.solref} must be two positive numbers")
        dmin, dmax, width, mid, power = self.solimp
        if not 0 < dmin <= dmax < 1:
            raise InvalidInputError(
                f"material {self.name!r}: solimp dmin={dmin}, dmax={dmax} need 0 < dmin <= dmax < 1"
            )
        if not (width > 0 and 0 < mid < 1 and power >= 1):
            raise InvalidInputError(
                f"material {self.name!r}: solimp width={width} > 0, 0 < midpoint={mid} < 1, power={power} >= 1 needed"
            )
        if not (len(self.friction) == 3 and all(math.isfinite(f) and f >= 0 for f in self.friction)):
            raise InvalidInputError(f"material {self.name!r}: friction={self.friction} must be 3 non-negative numbers")


#: Concrete or compacted ground: stiff (about 0.2 mm penetration at 4 kN), friction 1.0.
RIGID = ContactMaterial("rigid", (0.004, 1.0), (0.95, 0.99, 0.001, 0.5, 2.0), (1.0, 0.005, 0.0001))

#: An 18 mm plywood board lying on the foam: stiffer than the foam, friction 0.6.
PLYWOOD = ContactMaterial("plywood", (0.006, 2.0), (0.9, 0.95, 0.002, 0.5, 2.0), (0.6, 0.005, 0.0001))

#: Natural soft soil of the slope terrain (paper, Section 4.3), friction 0.7: a standing foot
#: (4.1 kN) sinks by about 30 mm, a foot of a tripod (6.4-11.6 kN) by 35-40 mm. The impedance
#: rises over the 50 mm width, so the soil hardens with depth, as compacting soil does; the damping
#: ratio 3 makes it dead (the robot settles on it within 0.3 s, without rebound).
SOIL = ContactMaterial("soil", (0.01, 3.0), (0.3, 0.9, 0.05, 0.5, 2.0), (0.7, 0.005, 0.0001))


def foam(thickness: float) -> ContactMaterial:
    """EPE foam of total ``thickness`` [m] (paper, Section 4.2: 1 m x 1 m x 0.02 m plates).

    A foam pad in compression is a spring ``k = E A / t``: softer in proportion to its
    thickness. MuJoCo's contact force stiffness scales as ``1 / (timeconst dampratio)^2``, so the
    time constant grows as ``sqrt(t / t_ref)`` from the two-plate base (``t_ref`` = 0.04 m), and
    the impedance width is half the thickness (the foam stiffens as it densifies). The damping
    ratio 2 (viscoelastic foam) lets the robot settle on it within 0.3 s.

    On the two-plate base a standing foot (about 4.1 kN) sinks by 14 mm, 35 % strain of the
    40 mm of foam: an equivalent stiffness near 0.3 MN/m, that is a secant modulus of about
    0.17 MPa over a 0.07 m^2 pad, the plateau of EPE foam of 20-30 kg/m^3 (its compressive
    strength at 10-25 % strain is some 40-100 kPa; the pad pressure is about 60 kPa). The
    impedance rises with the strain, so the foam hardens as it densifies: a tripod foot
    (6.4-11.6 kN) sinks by 16-20 mm. Sinkage scales with the thickness: 35 mm on five layers.

    Args:
        thickness: foam under the foot, from the rigid floor to the contact surface [m], > 0.

    Raises:
        InvalidInputError: ``thickness`` is not a positive finite number.
    """
    if not (math.isfinite(thickness) and thickness > 0):
        raise InvalidInputError(f"foam thickness={thickness} m must be a positive finite number")
    scale = math.sqrt(thickness / FOAM_REFERENCE_THICKNESS)
    return ContactMaterial(
        f"epe_foam_{thickness * 1000:.0f}mm",
        (0.015 * scale, 2.0),
        (0.5, 0.9, 0.5 * thickness, 0.5, 2.0),
        (0.8, 0.005, 0.0001),
    )


__all__ = ["EPE_PLATE_THICKNESS", "FOAM_REFERENCE_THICKNESS", "PLYWOOD", "RIGID", "SOIL", "ContactMaterial", "foam"]
