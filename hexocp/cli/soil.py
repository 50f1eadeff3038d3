"""``hexocp soil PRESET``: a soil or foam preset's parameters, its plate test, and the sphere foot's sinkage."""

from __future__ import annotations

import json

import numpy as np

#: Loads of the sphere-foot table [N]: the standing robot (4.1 kN a foot) and a tripod (8-12 kN).
LOADS = (4.1e3, 8e3, 10e3, 12e3)
#: Plate radii of the bevameter test [m].
PLATES = (0.15, 0.3)
#: Radius of the URDF's foot sphere [m].
FOOT_RADIUS = 0.1


def add_arguments(parser) -> None:
    from ..sim.soil import FOAMS, SOILS

    parser.add_argument("preset", help=f"a soil ({', '.join(sorted(SOILS))}) or a foam ({', '.join(sorted(FOAMS))})")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--plot", default=None, metavar="FILE", help="write the plate-test curves to this PNG")


def _sinkage(force, loads, hi):
    """Static sinkage [m] for each load, None where the foot would go past ``hi`` (the floor under a foam stack)."""
    from scipy.optimize import brentq

    return [float(brentq(lambda d, F=F: force(d) - F, 1e-7, hi, xtol=1e-9)) if force(hi) > F else None for F in loads]


def describe(name: str) -> dict:
    """The preset's parameters and its sinkages: plate (soil) or stack (foam), and the sphere foot."""
    from dataclasses import asdict

    from ..sim.soil import FOAMS, SOILS, foam_preset, soil_preset, sphere_force_foam, sphere_force_soil

    key = name.strip().lower()
    R = FOOT_RADIUS
    if key in SOILS or key not in FOAMS:
        soil = soil_preset(key)
        plate = {
            f"plate_{b:g}m": _sinkage(
                lambda z, b=b: (soil.k_c / b + soil.k_phi) * z**soil.n * np.pi * b * b, LOADS, 2.0
            )
            for b in PLATES
        }
        sphere = _sinkage(lambda d: sphere_force_soil(d, d, R, soil), LOADS, 2.0)
        return {"kind": "soil", "parameters": asdict(soil), "loads_N": list(LOADS), **plate, "sphere_0.1m": sphere}
    foam = foam_preset(key)
    stacks = {}
    for layers in (2, 3, 5):
        t = 0.02 * layers
        stacks[f"stack_{layers}_plates"] = _sinkage(lambda d, t=t: sphere_force_foam(d, d, R, t, foam), LOADS, t)
    return {"kind": "foam", "parameters": asdict(foam), "loads_N": list(LOADS), **stacks}


def plot(name: str, path) -> None:
    """Plate test (soil: load, unload, reload on two plates; foam: stress-strain cycles) and the sphere foot."""
    from ..sim.plots import _pyplot
    from ..sim.soil import (
        FOAMS,
        foam_preset,
        foam_stress,
        foam_unloading_stress,
        plate_pressure,
        soil_preset,
        sphere_force_foam,
        sphere_force_soil,
    )

    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    key = name.strip().lower()
    R = FOOT_RADIUS
    if key in FOAMS:
        foam = foam_preset(key)
        e = np.linspace(0.0, 0.85, 400)
        axes[0].plot(100 * e, foam_stress(e, foam) / 1e3, "k", label="loading")
        for em in (0.5, 0.8):
            eu = np.linspace(0.0, em, 200)
            axes[0].plot(
                100 * eu, foam_unloading_stress(eu, em, foam) / 1e3, "--", label=f"unloading from {100 * em:.0f} %"
            )
        axes[0].set_xlabel("strain [%]")
        axes[0].set_ylabel("stress [kPa]")
        axes[0].set_title(f"{foam.name}: compression of the foam", fontsize=9)
        for layers in (2, 3, 5):
            t = 0.02 * layers
            d = np.linspace(0.0, 0.95 * t, 300)
            axes[1].plot(1e3 * d, [sphere_force_foam(x, x, R, t, foam) / 1e3 for x in d], label=f"{layers} plates")
        axes[1].set_title(f"sphere foot r = {R} m on a stack of 20 mm plates", fontsize=9)
    else:
        soil = soil_preset(key)
        for b in PLATES:
            z1, z2 = 0.04, 0.07
            path_z = np.concatenate(
                [np.linspace(0, z1, 200), np.linspace(z1, 0.9 * z1, 60), np.linspace(0.9 * z1, z2, 200)]
            )
            z_max, ps = 0.0, []
            for z in path_z:
                p, z_max = plate_pressure(z, z_max, b, soil)
                ps.append(float(p))
            axes[0].plot(1e3 * path_z, np.array(ps) / 1e3, label=f"plate r = {b:g} m")
        axes[0].set_xlabel("sinkage [mm]")
        axes[0].set_ylabel("pressure [kPa]")
        axes[0].set_title(f"{soil.name}: plate test (load, unload, reload)", fontsize=9)
        dm = 0.12
        d = np.linspace(0, 0.18, 400)
        axes[1].plot(1e3 * d, [sphere_force_soil(x, x, R, soil) / 1e3 for x in d], "k", label="virgin")
        du = np.linspace(dm - 0.004, dm, 100)
        axes[1].plot(1e3 * du, [sphere_force_soil(x, dm, R, soil) / 1e3 for x in du], "--", label="unload/reload")
        axes[1].set_title(f"sphere foot r = {R} m", fontsize=9)
    axes[1].set_xlabel("sinkage [mm]")
    axes[1].set_ylabel("normal force [kN]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args) -> int:
    info = describe(args.preset)
    if args.plot:
        plot(args.preset, args.plot)
    if args.json:
        print(json.dumps(info))
        return 0
    p = info["parameters"]
    print(f"{p['name']} ({info['kind']}): {p['source']}")
    for k, v in p.items():
        if k not in ("name", "source"):
            print(f"  {k} = {v:g}")
    loads = ", ".join(f"{F / 1e3:g}" for F in info["loads_N"])
    print(f"static sinkage [mm] under {loads} kN:")
    for k, v in info.items():
        if k.startswith(("plate", "sphere", "stack")):
            text = ", ".join("floor" if x is None else f"{1e3 * x:.1f}" for x in v)
            print(f"  {k:<16} {text}")
    return 0
