"""The FCL collision world against PyBullet's contact queries on the same URDF."""

import numpy as np
import pybullet as pb
import pytest
from planning_fixtures import environment, random_configuration, urdf_path

import cplace


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    path = urdf_path(tmp_path_factory.mktemp("urdf"))
    robot = cplace.RobotModel.from_urdf(path)
    world = cplace.CollisionWorld(
        robot, environment(), cplace.CollisionWorldParams(acm_samples=300)
    )
    client = pb.connect(pb.DIRECT)
    body = pb.loadURDF(path, useFixedBase=True, physicsClientId=client)
    link_index = {pb.getBodyInfo(body, physicsClientId=client)[0].decode(): -1}
    joint_index = {}
    for j in range(pb.getNumJoints(body, physicsClientId=client)):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        link_index[info[12].decode()] = j
        joint_index[info[1].decode()] = j
    boxes = []
    for box in environment().boxes:
        shape = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=(np.asarray(box.size) / 2).tolist(), physicsClientId=client
        )
        T = box.pose
        boxes.append(
            pb.createMultiBody(0, shape, basePosition=T[:3, 3].tolist(), physicsClientId=client)
        )
    yield robot, world, client, body, link_index, joint_index, boxes
    pb.disconnect(client)


def bullet_distance(setup, q, limit=0.05):
    """PyBullet's smallest signed distance over the pairs the world checks (capped at limit)."""
    robot, world, client, body, link_index, joint_index, boxes = setup
    for arm, qa in zip(robot.arm_names, q, strict=True):
        for name, value in zip(robot.joint_names(arm), qa, strict=True):
            pb.resetJointState(body, joint_index[name], value, physicsClientId=client)
    best = limit
    for a, b in world.checked_link_pairs():
        points = pb.getClosestPoints(
            body, body, limit, link_index[a], link_index[b], physicsClientId=client
        )
        best = min([best] + [p[8] for p in points])
    moving = [n for n in world.collision_links() if link_index[n] >= 0 and "panda_link0" not in n]
    for box in boxes:
        for name in moving:
            points = pb.getClosestPoints(
                body, box, limit, linkIndexA=link_index[name], physicsClientId=client
            )
            best = min([best] + [p[8] for p in points])
    return best


def test_agrees_with_pybullet_on_1000_random_configurations(setup):
    robot, world = setup[0], setup[1]
    rng = np.random.default_rng(0)
    agree = 0
    collisions = 0
    far_disagreements = []
    for _ in range(1000):
        q = random_configuration(robot, rng)
        ours = world.in_collision(q)
        theirs_distance = bullet_distance(setup, q)
        theirs = theirs_distance < 0.0
        collisions += ours
        if ours == theirs:
            agree += 1
            continue
        # A disagreement must be a near-contact: within 5 mm by both measures.
        if ours and theirs_distance > 0.005:
            far_disagreements.append((q, "ours", theirs_distance))
        if theirs and world.min_distance(q) > 0.005:
            far_disagreements.append((q, "pybullet", world.min_distance(q)))
    assert 100 < collisions < 900  # both verdicts well represented
    assert agree >= 990, f"{agree} / 1000 agree"
    assert not far_disagreements, far_disagreements[:3]


def test_collision_free_home_and_checked_pairs(setup):
    robot, world = setup[0], setup[1]
    home = [robot.home(arm) for arm in robot.arm_names]
    assert not world.in_collision(home)
    assert world.min_distance(home) > 0.0
    assert world.colliding_pairs(home) == []
    checked = {frozenset(p) for p in world.checked_link_pairs()}
    allowed = {frozenset(p) for p in world.allowed_link_pairs()}
    assert not checked & allowed
    assert frozenset(("left_panda_link5", "left_panda_link6")) in allowed  # adjacent
    assert frozenset(("left_vacuum_tool", "right_panda_hand")) not in allowed
    assert "acm_samples=300" in repr(cplace.CollisionWorldParams(acm_samples=300))


def test_bad_configuration_raises(setup):
    world = setup[1]
    with pytest.raises(ValueError, match="q"):
        world.in_collision([np.zeros(7)])
    with pytest.raises(ValueError, match="q"):
        world.in_collision([np.zeros(7), np.full(7, np.nan)])


def test_the_tip_check_needs_no_configuration_and_is_part_of_the_full_check(setup):
    robot, world = setup[0], setup[1]
    rng = np.random.default_rng(3)
    found = 0
    for _ in range(400):
        q = random_configuration(robot, rng)
        for i, arm in enumerate(robot.arm_names):
            if world.tip_in_collision(arm, robot.tip_pose(arm, q[i])):
                found += 1
                assert world.in_collision(q)
    assert found > 0
    # The tool pointing down: 20 cm above the table top it is free, 1 cm into it it is not.
    down = np.diag([1.0, -1.0, -1.0, 1.0])
    down[:3, 3] = (0.45, 0.35, 0.95)
    assert not world.tip_in_collision("left", down)
    down[2, 3] = 0.74
    assert world.tip_in_collision("left", down)
    with pytest.raises(ValueError, match="arm"):
        world.tip_in_collision("middle", down)
    with pytest.raises(ValueError, match="T_world_tip"):
        world.tip_in_collision("left", np.eye(3))
