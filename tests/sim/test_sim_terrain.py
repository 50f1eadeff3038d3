"""Terrains: names, reproducibility, geometry against MuJoCo's own ray casts, slope, sinkage."""

import math

import numpy as np
import pytest

from hexocp import InvalidInputError
from hexocp.sim import (
    MAX_SLOPE_DEG,
    NaturalSlope,
    RigidSlope,
    Simulation,
    SoftTerrain,
    TerrainSpec,
    build_model,
    foam,
    make_terrain,
)
from hexocp.sim.contact import PLYWOOD, ContactMaterial

mujoco = pytest.importorskip("mujoco")


# -- names --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name, kind, slope",
    [("flat", "flat", 0.0), ("soft", "soft", 0.0), ("slope", "slope", 0.0), ("slope:10", "rigid_slope", 10.0),
     (" Slope:-5.5 ", "rigid_slope", -5.5), ("slope:30", "rigid_slope", 30.0), ("slope:3deg", "rigid_slope", 3.0),
     ("soil:sandy_loam", "soil", 0.0), ("soil:lete_sand:5", "soil", 5.0), ("Soil:dry_sand:-3deg", "soil", -3.0)],
)  # fmt: skip
def test_parse_terrain_names(name, kind, slope):
    spec = TerrainSpec.parse(name, seed=7)
    assert (spec.kind, spec.slope_deg, spec.seed) == (kind, slope, 7)
    assert TerrainSpec.parse(spec.name, seed=7) == spec
    if kind == "soil":
        assert spec.material == name.strip().lower().split(":")[1]


@pytest.mark.parametrize(
    "name, match",
    [("mud", "unknown terrain 'mud'"), ("slope:31", r"31.0 deg is out of range: \|slope\| <= 30"),
     ("slope:-45", "-45.0 deg is out of range"), ("slope:abc", "'abc' is not a number"), ("slope:nan", "nan deg"),
     ("", "unknown terrain ''"), ("soil:mud", r"unknown soil 'mud'; known: \['clayey_soil'"),
     ("soil:", "write 'soil:NAME' or 'soil:NAME:DEG'"), ("soil:sandy_loam:40", "40.0 deg is out of range"),
     ("soil:sandy_loam:x", "'x' is not a number")],
)  # fmt: skip
def test_bad_terrain_names_raise(name, match):
    with pytest.raises(InvalidInputError, match=match):
        TerrainSpec.parse(name)


def test_bad_specs_raise():
    with pytest.raises(InvalidInputError, match="seed=-3"):
        TerrainSpec("soft", seed=-3)
    with pytest.raises(InvalidInputError, match="only meaningful for kinds 'rigid_slope' and 'soil'"):
        TerrainSpec("flat", slope_deg=5.0)
    with pytest.raises(InvalidInputError, match="kind 'soil' needs a soil preset"):
        TerrainSpec("soil")
    with pytest.raises(InvalidInputError, match="not meaningful for the rigid kind 'flat'"):
        TerrainSpec("flat", material="sandy_loam")
    with pytest.raises(InvalidInputError, match="unknown foam 'pu'"):
        TerrainSpec("soft", material="pu")
    with pytest.raises(InvalidInputError, match="unknown terrain kind 'ice'"):
        TerrainSpec("ice")
    with pytest.raises(InvalidInputError, match="foam thickness=0.0"):
        foam(0.0)
    with pytest.raises(InvalidInputError, match="solimp dmin=0.99, dmax=0.9"):
        ContactMaterial("x", (0.02, 1.0), (0.99, 0.9, 0.001, 0.5, 2.0), (1.0, 0.005, 0.0001))
    assert MAX_SLOPE_DEG == 30.0


# -- reproducibility ------------------------------------------------------------------------------
def _terrain_geoms(model):
    ids = [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0]
    return np.hstack([model.geom_pos[ids], model.geom_size[ids], model.geom_quat[ids]])


@pytest.mark.parametrize("kind", ["soft", "slope"])
def test_same_seed_same_terrain_other_seed_other_terrain(robot, kind):
    a, b, c = (make_terrain(kind, seed=s) for s in (11, 11, 12))
    for key, value in a.geometry().items():
        np.testing.assert_array_equal(value, b.geometry()[key])
    assert any(not np.array_equal(v, c.geometry()[k]) for k, v in a.geometry().items())
    ma, mb, mc = (build_model(robot, kind, seed=s).model for s in (11, 11, 12))
    np.testing.assert_array_equal(_terrain_geoms(ma), _terrain_geoms(mb))
    assert _terrain_geoms(ma).shape != _terrain_geoms(mc).shape or not np.array_equal(
        _terrain_geoms(ma), _terrain_geoms(mc)
    )


# -- geometry against MuJoCo ----------------------------------------------------------------------
_TERRAIN_GROUP = np.array([0, 1, 0, 0, 0, 0], dtype=np.uint8)  # the tests put the terrain's geoms in group 1


def _ray_heights(model, xy):
    """Height of the first terrain surface below (x, y, 5 m), by MuJoCo's mj_ray (terrain geoms only)."""
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    out = []
    for x, y in xy:
        geomid = np.array([-1], dtype=np.int32)
        dist = mujoco.mj_ray(
            model, data, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]), _TERRAIN_GROUP, 1, -1, geomid
        )
        assert geomid[0] >= 0 and model.geom_bodyid[geomid[0]] == 0
        out.append(5.0 - dist)
    return np.array(out)


@pytest.mark.parametrize("name", ["flat", "soft", "slope", "slope:10", "slope:-7"])
def test_height_function_equals_mujoco_geometry(robot, name, rng):
    """terrain.height(x, y) equals the surface that MuJoCo collides with, by ray casting, to 1e-9 m."""
    hexapod = build_model(robot, name, seed=4)
    model = hexapod.model
    for g in range(model.ngeom):  # cast rays at the terrain only
        model.geom_group[g] = 1 if model.geom_bodyid[g] == 0 else 0
    xy = np.column_stack([rng.uniform(-2.5, 11.5, 300), rng.uniform(-2.5, 2.5, 300)])
    if name == "soft":  # also the edges and corners of the plates
        p = hexapod.terrain.plates[5]
        xy = np.vstack([xy, [[p.x + p.half_x - 1e-6, p.y], [p.x + p.half_x + 1e-6, p.y]]])
    expected = hexapod.terrain.height(xy[:, 0], xy[:, 1])
    np.testing.assert_allclose(_ray_heights(model, xy), expected, atol=1e-9)
    np.testing.assert_allclose([hexapod.terrain.height_at(x, y) for x, y in xy], expected, atol=1e-12)


def test_rigid_slope_plane_normal_makes_the_slope_angle(robot):
    """``slope:10``: the compiled plane's normal makes 10 deg with z, tilted uphill along +x."""
    model = build_model(robot, "slope:10").model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    plane = model.geom("terrain_slope").id
    normal = data.geom_xmat[plane].reshape(3, 3)[:, 2]
    assert math.degrees(math.acos(normal[2])) == pytest.approx(10.0, abs=1e-9)
    assert normal[0] < 0 and abs(normal[1]) < 1e-15  # rises along +x: uphill straight ahead
    np.testing.assert_allclose(normal, RigidSlope(TerrainSpec("rigid_slope", 10.0)).normal, atol=1e-15)


def test_soft_terrain_layout():
    """Two foam layers everywhere, plates 1 x 1 x 0.02 m, at most five foam layers, start area clear."""
    t = SoftTerrain(TerrainSpec("soft", seed=2))
    base, *extra = t.plates
    assert (base.bottom, base.top) == (0.0, pytest.approx(0.04))
    foam_plates = [p for p in extra if p.material.name.startswith("epe")]
    plywood = [p for p in extra if p.material.name == "plywood"]
    assert len(foam_plates) == 30 and len(plywood) == 2
    for p in foam_plates:
        assert (2 * p.half_x, 2 * p.half_y, p.top - p.bottom) == pytest.approx((1.0, 1.0, 0.02))
        assert p.top <= 0.10 + 1e-12
        assert abs(p.x - base.x) + p.half_x <= base.half_x and abs(p.y - base.y) + p.half_y <= base.half_y
    assert max(p.top for p in foam_plates) > 0.06  # some stacks are three layers or more
    x, y = np.meshgrid(np.linspace(-1.8, 1.8, 50), np.linspace(-2.9, 2.9, 50))
    np.testing.assert_array_equal(t.height(x, y), 0.04)


def test_natural_slope_angles_and_mounds():
    for seed in range(5):
        t = NaturalSlope(TerrainSpec("slope", seed=seed))
        assert 3.0 <= t.slope_deg <= 6.0 and -1.0 <= t.cross_slope_deg <= 1.0
        assert len(t.mounds) == 12
        for m in t.mounds:
            assert 0.015 <= m.rise <= 0.05 and 15.0 <= m.radius <= 40.0
        # the plane part of the surface: z = x tan(slope) + y tan(cross slope) where no mound is
        assert t.height(-1.0, 0.5) == pytest.approx(
            -math.tan(math.radians(t.slope_deg)) + 0.5 * math.tan(math.radians(t.cross_slope_deg)), abs=1e-12
        )


@pytest.mark.parametrize("name", ["soft", "slope", "slope:12"])
def test_resting_sphere_height_matches_mujoco(robot, name, rng):
    """sphere_center_height: a foot sphere placed there touches the ground (|dist| < 1e-9 m)."""
    hexapod = build_model(robot, name, seed=9)
    model, terrain = hexapod.model, hexapod.terrain
    data = mujoco.MjData(model)
    foot = model.geom([g for g in range(model.ngeom) if model.geom_bodyid[g] == hexapod.foot_body_ids[0]][0]).id
    fromto = np.zeros(6)
    ground = [g for g in range(model.ngeom) if model.geom_bodyid[g] == 0]
    for x, y in np.column_stack([rng.uniform(1.9, 11.0, 60), rng.uniform(-2.0, 2.0, 60)]):
        z = terrain.sphere_center_height(x, y, 0.1)
        data.qpos[:] = 0.0
        data.qpos[3] = 1.0
        data.qpos[hexapod.qpos_index] = hexapod.K * robot.J_nominal.reshape(-1)
        mujoco.mj_kinematics(model, data)
        data.qpos[0:3] = np.array([x, y, z]) - data.xpos[hexapod.foot_body_ids[0]]
        mujoco.mj_kinematics(model, data)
        dist = min(mujoco.mj_geomDistance(model, data, foot, g, 0.5, fromto) for g in ground)
        assert abs(dist) < 1e-9, (x, y, dist)


# -- compliance -----------------------------------------------------------------------------------
def test_deformable_terrains_have_law_pieces_and_no_foot_contact(robot):
    """soft and slope: the feet never meet the foam / soil geoms in MuJoCo (the law acts there);
    the plywood and the floor stay MuJoCo contacts; the body box still meets every ground."""
    for name in ("soft", "slope", "soil:clayey_soil:4"):
        hexapod = build_model(robot, name, seed=3)
        m = hexapod.model
        pieces = hexapod.terrain.ground_pieces()
        assert pieces is not None and len(pieces.rows) > 0
        foot_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] in set(hexapod.foot_body_ids.tolist())]
        plates = getattr(hexapod.terrain, "plates", ())
        plywood = {f"terrain_plate_{k:02d}" for k, p in enumerate(plates) if p.material is PLYWOOD}
        assert (name == "soft") == (len(plywood) > 0), name
        for g in range(m.ngeom):
            if m.geom_bodyid[g] != 0:
                continue
            meets_foot = any((m.geom_contype[f] & m.geom_conaffinity[g]) or (m.geom_contype[g] & m.geom_conaffinity[f])
                             for f in foot_geoms)  # fmt: skip
            meets_body = any(m.geom_contype[b] & m.geom_conaffinity[g] for b in hexapod.body_geom_ids)
            rigid = m.geom(g).name in ("terrain_floor",) or m.geom(g).name in plywood
            assert meets_foot == rigid, (name, m.geom(g).name)
            assert meets_body
    assert SoftTerrain(TerrainSpec("soft", seed=3)).ground_pieces().rows.shape == (31, 9)  # base + 30 foam plates
    assert build_model(robot, "flat").terrain.ground_pieces() is None


@pytest.mark.parametrize("seed", [0, 4])
def test_ground_pieces_are_the_collision_geometry(seed):
    """The law's pieces are the geometry MuJoCo draws and the height functions use: the foam boxes
    are the foam plates, the soil pieces the slope plane and the mounds."""
    soft = SoftTerrain(TerrainSpec("soft", seed=seed))
    rows = soft.ground_pieces().rows
    foam = [p for p in soft.plates if p.material.name != "plywood"]
    np.testing.assert_array_equal(rows[:, 0], 2)  # boxes
    np.testing.assert_allclose(rows[:, 1:7], [[p.x - p.half_x, p.y - p.half_y, p.bottom, p.x + p.half_x,
                                               p.y + p.half_y, p.top] for p in foam])  # fmt: skip
    np.testing.assert_allclose(rows[:, 8], [p.top for p in foam])  # the stack from the floor
    slope = NaturalSlope(TerrainSpec("slope", seed=seed))
    rows = slope.ground_pieces().rows
    np.testing.assert_allclose(rows[0, 1:4], slope.normal)
    np.testing.assert_allclose(rows[1:, 1:5], [[m.x, m.y, m.z, m.radius] for m in slope.mounds])


def test_rigid_ground_is_as_stiff_as_before(robot):
    """slope:5 stays a rigid MuJoCo contact: the standing robot's feet penetrate < 0.2 mm."""
    rigid = Simulation(robot, terrain="slope:5")
    for _ in range(500):
        rigid.step(rigid.J_initial)
    feet = rigid.state.foot_positions
    rest = [
        rigid.terrain.sphere_center_height(x, y, r)
        for (x, y), r in zip(feet[:, :2], rigid.hexapod.foot_radius, strict=True)
    ]
    assert rigid.ground is None
    assert np.all(np.abs(np.array(rest) - feet[:, 2]) < 2e-4)
