"""The URDF's visual geometry and the terrain's colours: drawn, but no part of the physics.

The oracles are the URDF itself (read here with ElementTree), scipy's rotations, and the model
built without any of it (``SimConfig(visual_geometry=False)``, the model as it was before the
visual geometry came back): masses, inertias and the whole closed-loop trajectory must be the same,
bit for bit.
"""

import hashlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

pytest.importorskip("mujoco", reason="the sim extra (mujoco) is not installed")

import mujoco  # noqa: E402

from hexocp.exceptions import InvalidInputError, RobotDescriptionError  # noqa: E402
from hexocp.sim import SimConfig, Simulation, build_model  # noqa: E402
from hexocp.sim.appearance import (  # noqa: E402
    COLLISION_GROUP,
    LAYER_RGBA,
    PLYWOOD_RGBA,
    VISUAL_GROUP,
    _rpy_quat,
    urdf_visuals,
)
from hexocp.sim.closed_loop import RunSpec, make_controller  # noqa: E402
from hexocp.sim.contact import PLYWOOD  # noqa: E402

PLAIN = SimConfig(visual_geometry=False)


@pytest.fixture(scope="module")
def urdf(robot):
    return ET.parse(str(robot.urdf_path)).getroot()


@pytest.fixture(scope="module")
def soft(robot):
    return build_model(robot, "soft"), build_model(robot, "soft", config=PLAIN)


def test_one_visual_geom_per_urdf_visual_without_collisions_or_mass(soft, urdf):
    hx, _ = soft
    m = hx.model
    expected = sorted(link.get("name") for link in urdf.iter("link") for _ in link.findall("visual"))
    visual = [g for g in range(m.ngeom) if m.geom_group[g] == VISUAL_GROUP]
    assert sorted(m.body(int(m.geom_bodyid[g])).name for g in visual) == expected
    assert len(visual) == 25
    for g in visual:
        assert m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0, m.geom(g).name
    robot_collision = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0 and m.geom_group[g] != VISUAL_GROUP]
    assert len(robot_collision) == 7  # the body box and six foot spheres
    assert all(m.geom_group[g] == COLLISION_GROUP for g in robot_collision)
    # the feet meet the rigid grounds (contype 1); the body box also meets the law's grounds (contype 3)
    body = set(hx.body_geom_ids.tolist())
    assert sorted(int(m.geom_contype[g]) for g in robot_collision) == [1] * 6 + [3]
    assert all(m.geom_contype[g] == 3 for g in body) and len(body) == 1


def test_masses_and_inertias_are_the_urdfs(soft, urdf):
    hx, plain = soft
    m, p = hx.model, plain.model
    for name in ("body_mass", "body_inertia", "body_ipos", "body_iquat", "body_subtreemass"):
        np.testing.assert_array_equal(getattr(m, name), getattr(p, name), err_msg=name)
    for link in urdf.iter("link"):
        mass = float(link.find("inertial/mass").get("value"))
        assert m.body(link.get("name")).mass[0] == mass
    assert hx.total_mass == 2500.0


def test_visual_boxes_and_spheres_sit_on_the_collision_geoms(robot):
    """Where the URDF gives a link both a visual and a collision of the same shape (the body box,
    the foot spheres), the two compiled geoms have the same pose and size: the visual origins are
    read in the link frames that MuJoCo's importer uses."""
    hx = build_model(robot, "flat")
    m, d = hx.model, mujoco.MjData(hx.model)
    d.qpos[hx.qpos_index] = hx.K * robot.J_nominal.reshape(-1)
    mujoco.mj_forward(m, d)
    pairs = 0
    for body in [hx.body_id, *hx.foot_body_ids]:
        geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == body]
        visual = [g for g in geoms if m.geom_group[g] == VISUAL_GROUP]
        collision = [g for g in geoms if m.geom_group[g] == COLLISION_GROUP]
        assert len(visual) == len(collision) == 1
        v, c = visual[0], collision[0]
        assert m.geom_type[v] == m.geom_type[c]
        np.testing.assert_array_equal(m.geom_size[v], m.geom_size[c])
        np.testing.assert_allclose(d.geom_xpos[v], d.geom_xpos[c], atol=1e-12)
        np.testing.assert_allclose(d.geom_xmat[v], d.geom_xmat[c], atol=1e-12)
        pairs += 1
    assert pairs == 7


def test_urdf_rpy_is_scipys_extrinsic_xyz(rng):
    for rpy in rng.uniform(-3, 3, size=(20, 3)):
        w, x, y, z = _rpy_quat(*rpy)
        expected = Rotation.from_euler("xyz", rpy).as_quat()  # [x, y, z, w], fixed axes x, y, z
        assert abs(abs(np.dot([x, y, z, w], expected)) - 1.0) < 1e-12


def test_shank_cylinders_hang_from_the_pantograph_to_the_foot(robot, urdf):
    """The shank visual (a cylinder, origin z = +0.5 m, length 1 m in the URDF) spans the 1 m
    above the foot centre: its centre is 0.5 m above the foot, along the shank."""
    hx = build_model(robot, "flat")
    m, d = hx.model, mujoco.MjData(hx.model)
    d.qpos[hx.qpos_index] = hx.K * robot.J_nominal.reshape(-1)
    mujoco.mj_forward(m, d)
    for i, foot in enumerate(hx.foot_body_ids, start=1):
        shank = m.body(f"leg{i}_shank").id
        (g,) = [g for g in range(m.ngeom) if m.geom_bodyid[g] == shank and m.geom_group[g] == VISUAL_GROUP]
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
        np.testing.assert_allclose(m.geom_size[g][:2], [0.06, 0.5])
        np.testing.assert_allclose(d.geom_xpos[g] - d.xpos[foot], 0.5 * d.xmat[shank].reshape(3, 3)[:, 2], atol=1e-12)


def test_plates_are_coloured_by_their_layers(soft):
    hx, _ = soft
    m, terrain = hx.model, hx.terrain
    seen = set()
    for k, plate in enumerate(terrain.plates):
        rgba = tuple(np.round(m.geom(f"terrain_plate_{k:02d}").rgba, 6))
        layers = round(plate.top / 0.02)  # the foam law's thickness (hexocp.sim.contact.foam), in 20 mm layers
        expected = PLYWOOD_RGBA if plate.material is PLYWOOD else LAYER_RGBA[layers]
        assert rgba == tuple(np.round(np.array(expected, dtype=np.float32), 6)), (k, plate)
        seen.add(rgba)
    assert tuple(np.round(m.geom("terrain_plate_00").rgba, 6)) == tuple(np.round(np.float32(LAYER_RGBA[2]), 6))
    assert len(seen) >= 4  # the base (2 layers), some thicker plates, and the plywood
    assert len(set(LAYER_RGBA.values()) | {PLYWOOD_RGBA}) == 5


@pytest.mark.parametrize("terrain", ["soft", "slope"])
def test_the_physics_is_the_same_bit_for_bit_without_the_visual_geometry(robot, terrain):
    """1.2 s of WT walking with sensor noise (the C controller when it builds), with and without
    the visual geometry: every state, sensor and metric is equal, bit for bit."""
    spec = RunSpec("WT", terrain, "table2" if terrain == "soft" else "table5", duration=3.0, seed=2)
    digests, metrics = [], []
    for config in (None, PLAIN):
        sim = Simulation(robot, terrain=terrain, seed=spec.seed, noise=True, config=config)
        ctl, _ = make_controller(robot, spec)
        y = sim.sensors()
        h = hashlib.sha256()
        for _ in range(1200):
            sim.step(ctl.step(y))
            y = sim.sensors()
            h.update(y.tobytes())
        for a in (sim.data.qpos, sim.data.qvel, sim.data.qacc, sim.data.sensordata, sim.data.efc_force):
            h.update(np.ascontiguousarray(a).tobytes())
        digests.append(h.hexdigest())
        m = sim.summary(settle_time=0.5)
        metrics.append({k: v for k, v in m.items() if k != "real_time_factor"})
    assert digests[0] == digests[1]
    assert metrics[0] == metrics[1]


def test_visual_geometry_setting_is_checked():
    with pytest.raises(InvalidInputError, match="visual_geometry=1"):
        SimConfig(visual_geometry=1)


def test_a_mesh_visual_is_a_clear_error(tmp_path):
    urdf = tmp_path / "mesh.urdf"
    urdf.write_text(
        '<robot name="r"><link name="a"><visual><geometry><mesh filename="a.stl"/></geometry></visual></link></robot>'
    )
    with pytest.raises(RobotDescriptionError, match=r"link 'a' <visual> has a <mesh>"):
        urdf_visuals(urdf)
