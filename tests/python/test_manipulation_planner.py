"""The task search on small PRM* roadmaps: a box with complete knowledge, hand-made grasps."""

import numpy as np
import pytest
from planning_fixtures import TABLE_TOP, environment, opening, translation, urdf_path

import cplace
from cplace.sim import look_at

BOX = np.array([0.05, 0.05, 0.10])
NODES = 400


def rotation_z(angle: float) -> np.ndarray:
    T = np.eye(4)
    T[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
    return T


def box_standing() -> cplace.PlanningObject:
    return cplace.PlanningObject.box(BOX, translation(0.45, 0.25, TABLE_TOP + BOX[2] / 2))


def top_vacuum_grasp() -> cplace.Grasp:
    """The suction cup on the box's top face, tool z pointing down into it."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = (0.0, 0.0, BOX[2] / 2)
    return cplace.Grasp("vacuum", T, 1.0)


def bottom_finger_grasps() -> list[cplace.Grasp]:
    """Fingers around the end of the box opposite the vacuum grasp, approaching along +z."""
    return [
        cplace.Grasp("fingers", rotation_z(k * np.pi / 2) @ translation(0, 0, -0.035), 1.0, BOX[0])
        for k in range(4)
    ]


def placements(vacuum_face_down: bool) -> list[cplace.Placement]:
    """The generator's placements of the box in the opening with the grasped face (+z) pointing
    down into the receptacle or not."""
    all_placements = cplace.PlacementGenerator().generate_for_box(np.eye(4), BOX, opening())
    return [p for p in all_placements if (p.T_world_object[2, 2] < -0.9) == vacuum_face_down]


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    robot = cplace.RobotModel.from_urdf(urdf_path(tmp_path_factory.mktemp("urdf")))
    cache = str(tmp_path_factory.mktemp("roadmaps"))
    params = cplace.PlannerParams(
        roadmap_nodes=NODES, cache_dir=cache, seed=1, world={"acm_samples": 300, "seed": 1}
    )
    planner = cplace.ManipulationPlanner(robot, environment(), params)
    return robot, planner, params


def home(robot):
    return robot.home("left"), robot.home("right")


def released_object_pose(robot, result) -> np.ndarray:
    """Where the plan lets go of the object: the placing arm's tip at the end of the insertion."""
    insert = next(a for a in result.plan.actions if a.type == "insert")
    T_tool_object = (
        result.plan.T_left_tool_object if insert.arm == "left" else result.plan.T_right_tool_object
    )
    return robot.tip_pose(insert.arm, insert.path[-1]) @ T_tool_object


def assert_released_above_target(robot, result):
    T = released_object_pose(robot, result)
    target = result.plan.placement.T_world_object
    np.testing.assert_allclose(T[:3, :3], target[:3, :3], atol=2e-3)
    np.testing.assert_allclose(T[:2, 3], target[:2, 3], atol=2e-3)
    # At or above where the box rests on the receptacle's floor (the placement is the
    # receptacle's centre; the insertion goes down until the robot is stopped).
    placement = result.plan.placement
    assert placement.floor_clearance > 0
    assert target[2, 3] - placement.floor_clearance - 1e-3 <= T[2, 3]
    # Inside the opening: the box's lowest point below the table top.
    assert T[2, 3] - 0.5 * np.abs(T[:3, :3]) @ BOX @ [0, 0, 1] < TABLE_TOP


def test_place_when_the_left_arm_reaches_an_admitted_orientation(setup):
    robot, planner, _ = setup
    candidates = placements(vacuum_face_down=False)
    assert candidates
    q_left, q_right = home(robot)
    box = box_standing()
    result = planner.plan(
        box, [top_vacuum_grasp()], bottom_finger_grasps(), candidates, q_left, q_right
    )
    assert result.solved, result.stats
    assert result.plan.mode == "place"
    labels = [a.label for a in result.plan.actions]
    assert labels == [
        "to_pregrasp", "approach", "attach", "lift_off", "lift",
        "transfer", "insert", "release", "retreat",
    ]  # fmt: skip
    assert {a.arm for a in result.plan.actions} == {"left"}
    assert [a.carrying for a in result.plan.actions if a.type == "move"] == [
        False, False, True, True, True, False,
    ]  # fmt: skip
    np.testing.assert_allclose(result.plan.actions[0].path[0], q_left)
    assert_released_above_target(robot, result)
    # Dense re-check (1 cm / 1 degree) with the object attached while it is carried.
    assert planner.verify(result.plan, box, q_left, q_right) == ""
    assert result.stats.planning_time < 5.0
    assert result.stats.grasps_tried >= 1 and result.stats.roadmap_queries >= 2


def box_model_from_views(T_world_box: np.ndarray) -> cplace.ObjectModel:
    """The box's voxel model from four rendered 640x480 views around it."""
    h = BOX / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    faces = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1]]
    faces += [[2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    raster = cplace.MeshRasterizer()
    meshes = [
        raster.add_mesh(corners, np.array(faces)),
        raster.add_mesh(
            np.array([[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], float),
            np.array([[0, 1, 2], [0, 2, 3]]),
        ),
    ]
    poses = np.stack([T_world_box, translation(0, 0, TABLE_TOP)])
    camera = cplace.CameraIntrinsics.from_vertical_fov(640, 480, 60.0)
    model = None
    for eye in [(1.1, 0.17, 1.45), (0.45, -0.4, 1.4), (0.45, 0.9, 1.4), (0.0, 0.25, 1.5)]:
        T_world_camera = look_at(np.array(eye), T_world_box[:3, 3])
        depth, ids = raster.render(camera, T_world_camera, meshes, poses)
        if model is None:
            model = cplace.ObjectModel.from_view(depth, ids == 0, camera, T_world_camera, TABLE_TOP)
        else:
            model.update(depth, ids == 0, camera, T_world_camera, model.T_world_object)
    return model


def test_place_a_box_modelled_from_views(setup):
    """Over the voxel model's octrees (S and U), whose bounds FCL would make hundreds of metres."""
    robot, planner, _ = setup
    T_world_box = box_standing().T_world_object
    model = box_model_from_views(T_world_box)
    assert model.num_unobserved > 0
    T_world_tool = T_world_box @ top_vacuum_grasp().T_object_tool
    grasp = cplace.Grasp("vacuum", np.linalg.inv(model.T_world_object) @ T_world_tool, 1.0)
    candidates = cplace.PlacementGenerator().generate(model, opening(), True)
    assert candidates
    q_left, q_right = home(robot)
    result = planner.plan(model, [grasp], [], candidates, q_left, q_right)
    assert result.solved, result.stats
    assert result.plan.mode == "place"
    assert planner.verify(result.plan, model, q_left, q_right) == ""
    assert result.stats.planning_time < 2.0


def test_verify_reports_a_collision_the_plan_does_not_avoid(setup):
    robot, planner, _ = setup
    box = box_standing()
    result = planner.plan(box, [top_vacuum_grasp()], [], placements(False), *home(robot))
    assert result.solved
    # A much larger object at the same place: its carried bulk hits the table rim on insertion.
    big = cplace.PlanningObject.box([0.30, 0.30, 0.10], box.T_world_object)
    assert planner.verify(result.plan, big, *home(robot)) != ""


def test_hoff_place_when_only_the_right_arm_can_place(setup):
    robot, planner, _ = setup
    candidates = placements(vacuum_face_down=True)
    assert candidates
    box = box_standing()
    q_left, q_right = home(robot)
    # The vacuum face would point into the receptacle: the left arm alone cannot place.
    alone = planner.plan(box, [top_vacuum_grasp()], [], candidates, q_left, q_right)
    assert alone.status == cplace.PlanStatus.NO_SOLUTION and not alone.solved
    result = planner.plan(
        box, [top_vacuum_grasp()], bottom_finger_grasps(), candidates, q_left, q_right
    )
    assert result.solved, result.stats
    assert result.plan.mode == "hoff-place"
    types = [(a.type, a.arm) for a in result.plan.actions]
    assert ("handoff", "right") in types
    insert = next(a for a in result.plan.actions if a.type == "insert")
    assert insert.arm == "right"
    assert result.plan.finger_grasp.gripper == "fingers"
    assert result.stats.handoffs_tried >= 1
    assert_released_above_target(robot, result)
    assert planner.verify(result.plan, box, q_left, q_right) == ""


def test_not_solvable_when_no_placement_fits(setup):
    robot, planner, _ = setup
    narrow = cplace.Opening(translation(0.52, 0.0, TABLE_TOP), (0.04, 0.04), 0.30)
    assert cplace.PlacementGenerator().generate_for_box(np.eye(4), BOX, narrow) == []
    none_fit = cplace.PlacementGenerator().generate_for_box(np.eye(4), BOX, narrow)
    result = planner.plan(
        box_standing(), [top_vacuum_grasp()], bottom_finger_grasps(), none_fit, *home(robot)
    )
    assert result.status == cplace.PlanStatus.NOT_SOLVABLE
    # Distinct from a search that runs out of candidates: no grasp at all.
    result = planner.plan(box_standing(), [], [], placements(False), *home(robot))
    assert result.status == cplace.PlanStatus.NO_SOLUTION


def test_roadmap_reloaded_from_the_cache_is_identical_and_plans_the_same(setup):
    robot, planner, params = setup
    again = cplace.ManipulationPlanner(robot, environment(), params)
    for arm in ("left", "right"):
        assert again.roadmap_loaded(arm)
        assert again.roadmap_seconds(arm) < planner.roadmap_seconds(arm)
        np.testing.assert_array_equal(again.roadmap_nodes(arm), planner.roadmap_nodes(arm))
        assert again.roadmap_edges(arm) == planner.roadmap_edges(arm)
        # OMPL's PRM reports milestones through their edges: isolated ones (useless) are dropped.
        assert 0.95 * NODES <= len(planner.roadmap_nodes(arm)) <= NODES
        assert len(planner.roadmap_edges(arm)) > NODES
    args = (box_standing(), [top_vacuum_grasp()], bottom_finger_grasps(), placements(True))
    first = planner.plan(*args, *home(robot))
    second = again.plan(*args, *home(robot))
    assert first.status == second.status == cplace.PlanStatus.SOLVED
    assert [a.label for a in first.plan.actions] == [a.label for a in second.plan.actions]
    for a, b in zip(first.plan.actions, second.plan.actions, strict=True):
        np.testing.assert_array_equal(a.path, b.path)


def test_bad_input_names_the_argument(setup):
    robot, planner, _ = setup
    with pytest.raises(ValueError, match="roadmap_nodes"):
        cplace.PlannerParams(roadmap_nodes=1)
    with pytest.raises(ValueError, match="time_limit"):
        cplace.PlannerParams(time_limit=0.0)
    finger = bottom_finger_grasps()[0]
    with pytest.raises(ValueError, match="vacuum_grasps"):
        planner.plan(box_standing(), [finger], [], placements(False), *home(robot))
    with pytest.raises(ValueError, match="finger_grasps"):
        planner.plan(box_standing(), [], [top_vacuum_grasp()], placements(False), *home(robot))
    with pytest.raises(ValueError, match="q_left"):
        planner.plan(box_standing(), [], [], [], np.zeros(3), robot.home("right"))


def lifted(robot, result):
    """The left arm's configuration after the pick's lift and the box's pose there."""
    lift = next(a for a in result.plan.actions if a.label == "lift")
    q = lift.path[-1]
    return q, robot.tip_pose("left", q) @ result.plan.T_left_tool_object


def test_planning_resumes_with_the_object_in_the_hand(setup):
    robot, planner, _ = setup
    q_left, q_right = home(robot)
    first = planner.plan(
        box_standing(), [top_vacuum_grasp()], bottom_finger_grasps(),
        placements(vacuum_face_down=False), q_left, q_right,
    )  # fmt: skip
    assert first.solved
    q_lift, T_held = lifted(robot, first)
    held_box = cplace.PlanningObject.box(BOX, T_held)
    # A sensing viewpoint: the box turned a quarter about the vertical, 15 cm higher.
    view = T_held @ rotation_z(np.pi / 2)
    view[2, 3] += 0.15
    move = planner.plan_move_holding(held_box, top_vacuum_grasp(), view, q_left=q_lift,
                                     q_right=q_right)  # fmt: skip
    assert move.solved, dict(move.stats.rejections)
    assert [a.label for a in move.plan.actions] == ["to_view"]
    path = move.plan.actions[0].path
    np.testing.assert_allclose(path[0], q_lift)
    at_view = robot.tip_pose("left", path[-1]) @ move.plan.T_left_tool_object
    np.testing.assert_allclose(at_view, view, atol=2e-3)
    assert planner.verify(move.plan, held_box, q_lift, q_right, held_by="left") == ""
    # From the viewpoint, the rest of the task: no pick, straight to the transfer.
    viewed_box = cplace.PlanningObject.box(BOX, at_view)
    rest = planner.plan_holding(
        viewed_box, top_vacuum_grasp(), bottom_finger_grasps(),
        placements(vacuum_face_down=False), path[-1], q_right,
    )  # fmt: skip
    assert rest.solved, dict(rest.stats.rejections)
    assert rest.plan.actions[0].label in ("transfer", "to_handoff")
    assert "attach" not in [a.type for a in rest.plan.actions]
    assert planner.verify(rest.plan, viewed_box, path[-1], q_right, held_by="left") == ""
    assert_released_above_target(robot, rest)


def test_rejections_say_why_no_plan_was_found(setup):
    robot, planner, _ = setup
    q_left, q_right = home(robot)
    # The box out of every reach: 3 m in front of the robot.
    far = cplace.PlanningObject.box(BOX, translation(3.0, 0.0, TABLE_TOP + BOX[2] / 2))
    result = planner.plan(far, [top_vacuum_grasp()], [], placements(False), q_left, q_right)
    assert result.status == cplace.PlanStatus.NO_SOLUTION
    assert dict(result.stats.rejections) == {"pick: no IK at the grasp": 1}


def test_a_task_agnostic_pick_ends_with_the_object_lifted(setup):
    robot, planner, _ = setup
    q_left, q_right = home(robot)
    result = planner.plan_pick(box_standing(), [top_vacuum_grasp()], q_left, q_right)
    assert result.solved and result.plan.mode == "pick"
    labels = [a.label for a in result.plan.actions]
    assert labels == ["to_pregrasp", "approach", "attach", "lift_off", "lift"]
    assert planner.verify(result.plan, box_standing(), q_left, q_right) == ""
    _, T_lifted = lifted(robot, result)
    assert T_lifted[2, 3] > box_standing().T_world_object[2, 3] + 0.09
    with pytest.raises(ValueError, match="vacuum_grasps"):
        planner.plan_pick(box_standing(), bottom_finger_grasps(), q_left, q_right)


# ------------------------------------------------------------------ the release height (issue 15)
CRACKER = np.array([0.06, 0.158, 0.21])


def lowest_point(T: np.ndarray, size) -> float:
    """The lowest world z of a box of full sides `size` at pose `T`."""
    return float(T[2, 3] - 0.5 * np.abs(T[2, :3]) @ np.asarray(size))


NARROW = cplace.Opening(translation(0.52, 0.0, TABLE_TOP), (0.178, 0.08), 0.26)


def lying_cracker_box(mass: float = 0.0):
    """A lying cracker box (its 6 cm up) at the left arm, the cup on the centre of its top face,
    two finger grasps across its 6 cm 1.5 cm in from its +z end (approaching along -z; the open
    hand clears the box: across its 15.8 cm the open fingers would be inside it), and its
    placements in the narrow opening ((b + 2 cm) x (a + 2 cm)), where it stands."""
    T_box = np.eye(4)
    T_box[:3, :3] = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]  # the box's x (its 6 cm) up
    T_box[:3, 3] = (0.45, 0.3, TABLE_TOP + CRACKER[0] / 2)
    box = cplace.PlanningObject.box(CRACKER, T_box)
    box.load = cplace.ObjectLoad(mass=mass)
    T_cup = np.eye(4)
    T_cup[:3, :3] = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]  # the cup's axis into the +x face
    T_cup[:3, 3] = (CRACKER[0] / 2, 0.0, 0.0)
    vacuum = [cplace.Grasp("vacuum", T_cup, 1.0)]
    fingers = [
        cplace.Grasp(
            "fingers",
            translation(0, 0, CRACKER[2] / 2 - 0.015) @ np.diag([1.0, -1, -1, 1]) @ rotation_z(a),
            1.0,
            CRACKER[0],
        )
        for a in (np.pi / 2, 1.5 * np.pi)  # the closing direction (the tool's y) along x
    ]
    candidates = cplace.PlacementGenerator().generate_for_box(np.eye(4), CRACKER, NARROW)
    assert candidates
    return box, vacuum, fingers, candidates


def narrow_planner(robot, params, **overrides):
    """A planner for the narrow opening's cell on the module's cached roadmaps."""
    p = cplace.PlannerParams(
        roadmap_nodes=params.roadmap_nodes, cache_dir=params.cache_dir, seed=params.seed,
        world=params.world, **overrides,
    )  # fmt: skip
    env = cplace.Environment.table_with_opening(
        translation(0.60, 0.0, TABLE_TOP), (0.80, 1.20), 0.04, NARROW
    )
    return cplace.ManipulationPlanner(robot, env, p, environment())


def test_a_handoff_is_chosen_when_it_lets_the_object_go_lower(setup):
    """From the vacuum grasp on the lying cracker box's large face the cup is sideways over the
    narrow opening and the tool meets the table with the box partly in; the hand, holding the box
    by its far end, lets it go lower (its open fingers, 10.4 cm across the opening's 8 cm, stay
    above the table top)."""
    robot, _, params = setup
    box, vacuum, fingers, candidates = lying_cracker_box()

    def plan(max_release_height, finger_grasps):
        planner = narrow_planner(robot, params, max_release_height=max_release_height)
        result = planner.plan(box, vacuum, finger_grasps, candidates, *home(robot))
        assert result.solved, result.stats
        assert planner.verify(result.plan, box, *home(robot)) == ""
        # The plan's release height is the box's drop: its lowest point at the release over
        # the receptacle's floor, where it rests (the placement lowered by its floor clearance).
        released = lowest_point(released_object_pose(robot, result), CRACKER)
        placement = result.plan.placement
        resting = lowest_point(placement.T_world_object, CRACKER) - placement.floor_clearance
        assert resting == pytest.approx(TABLE_TOP - NARROW.depth, abs=1e-9)
        assert result.plan.release_height == pytest.approx(released - resting, abs=1e-6)
        return result

    first = plan(np.inf, [])  # the first direct placement found, whatever its height
    direct = plan(0.10, [])  # the lowest direct placement the search finds
    chosen = plan(0.10, fingers)
    assert first.plan.mode == direct.plan.mode == "place"
    assert direct.plan.release_height <= first.plan.release_height
    # Held sideways by the cup the box cannot go deep: a direct placement drops it from high.
    assert direct.plan.release_height > 0.1 and direct.stats.high_releases >= 1
    # The handoff lets go lower than any direct placement from the same pick, within the limit.
    assert chosen.plan.mode == "hoff-place"
    assert chosen.plan.release_height <= min(0.10, direct.plan.release_height)


def carried_loads(robot, plan, load: cplace.ObjectLoad):
    """(arm, utilization) at every state of every carried path of `plan`, computed here from the
    arms' tool poses (the seal's for the left arm, the grip's for the right)."""
    out = []
    for action in plan.actions:
        if action.type not in ("move", "insert") or not action.carrying:
            continue
        left = action.arm == "left"
        T_tool_object = plan.T_left_tool_object if left else plan.T_right_tool_object
        for q in action.path:
            T_tool = robot.tip_pose(action.arm, q)
            com = (T_tool @ T_tool_object @ np.append(load.center_of_mass, 1.0))[:3]
            w = cplace.grasp_load(T_tool, com, load.mass)
            out.append(
                (action.arm, cplace.seal_utilization(w) if left else cplace.grip_utilization(w))
            )
    return out


def test_the_seal_rejects_a_sideways_carry_of_a_heavy_box(setup):
    """The lying cracker box as heavy as 1.2 kg: its pick holds (the cup's axis is down), but
    standing in the narrow opening it would hang sideways from the cup, which cannot bear it."""
    robot, _, params = setup
    planner = narrow_planner(robot, params)
    light, vacuum, _, candidates = lying_cracker_box()
    direct = planner.plan(light, vacuum, [], candidates, *home(robot))
    assert direct.solved and direct.plan.mode == "place"
    sideways = [u for _, u in carried_loads(robot, direct.plan, cplace.ObjectLoad(mass=1.2))]
    assert max(sideways) > 1.0  # the light box's plan would overload the heavy box's seal
    heavy, *_ = lying_cracker_box(mass=1.2)
    refused = planner.plan(heavy, vacuum, [], candidates, *home(robot))
    assert not refused.solved
    assert refused.stats.rejections["place: the grasp cannot bear the object at the placement"] > 0
    # The pick alone is fine: the cup's axis points down through the centre of mass.
    picked = planner.plan_pick(heavy, vacuum, *home(robot))
    assert picked.solved
    assert max(u for _, u in carried_loads(robot, picked.plan, heavy.load)) <= 1.0


def test_a_handoff_takes_what_the_seal_cannot_carry(setup):
    """A 1.2 kg box held at its top end: the cup bears it hanging straight down, but not on its
    side; the hand, holding the other end, places it upside down. Every carried state of the plan
    keeps the seal's and the grip's load within their capacity (computed here independently)."""
    robot, planner, _ = setup
    lying = [p for p in placements(vacuum_face_down=False) if abs(p.T_world_object[2, 2]) < 0.1]
    candidates = lying + placements(vacuum_face_down=True)
    box = box_standing()
    box.load = cplace.ObjectLoad(mass=1.2)
    result = planner.plan(
        box, [top_vacuum_grasp()], bottom_finger_grasps(), candidates, *home(robot)
    )
    assert result.solved, result.stats
    assert result.plan.mode == "hoff-place"
    assert result.stats.rejections["place: the grasp cannot bear the object at the placement"] > 0
    loads = carried_loads(robot, result.plan, box.load)
    assert {arm for arm, _ in loads} == {"left", "right"}
    assert max(u for _, u in loads) <= 1.0
    assert planner.verify(result.plan, box, *home(robot)) == ""
    # With a tenth of the squeeze the hand cannot take it either: no plan.
    _, _, params = setup
    weak = cplace.ManipulationPlanner(
        robot, environment(),
        cplace.PlannerParams(
            roadmap_nodes=params.roadmap_nodes, cache_dir=params.cache_dir, seed=params.seed,
            world=params.world, grip={"grip_force": 2.0},
        ),
    )  # fmt: skip
    refused = weak.plan(box, [top_vacuum_grasp()], bottom_finger_grasps(), candidates, *home(robot))
    assert not refused.solved
    assert refused.stats.rejections["handoff: the grip cannot bear the object"] > 0


def test_a_handoff_out_of_the_arms_reach_says_so(setup):
    """The handoff of the box above (its load not checked), with its poses sampled 2.5 m in front
    of the robot: neither arm reaches them, and the search says which (the cup's arm first; the
    hand is never tried)."""
    robot, _, params = setup
    lying = [p for p in placements(vacuum_face_down=False) if abs(p.T_world_object[2, 2]) < 0.1]
    box = box_standing()
    far = cplace.ManipulationPlanner(
        robot, environment(),
        cplace.PlannerParams(
            roadmap_nodes=params.roadmap_nodes, cache_dir=params.cache_dir, seed=params.seed,
            world=params.world, handoff_centre=(2.5, 0.0, 1.1),
            handoff_half_extent=(0.0, 0.0, 0.0),
        ),
    )  # fmt: skip
    result = far.plan(box, [top_vacuum_grasp()], bottom_finger_grasps(), lying, *home(robot))
    assert not result.solved
    rejections = dict(result.stats.rejections)
    # Every pose sampled: the random turns and those between the lift's and the placements'.
    tried = far.params.handoff_samples
    assert rejections["handoff: no IK for the cup at the handoff pose"] == tried, rejections
    assert "handoff: no IK for the hand at the grasp" not in rejections


def top_finger_grasps() -> list[cplace.Grasp]:
    """Fingers around the box's top end from above, tool z pointing down, turned by quarters."""
    down = np.diag([1.0, -1.0, -1.0, 1.0])
    return [
        cplace.Grasp(
            "fingers", translation(0, 0, 0.035) @ rotation_z(k * np.pi / 2) @ down, 1.0, BOX[0]
        )
        for k in range(4)
    ]


def test_a_finger_grasp_whose_hand_meets_the_cup_is_not_tried_at_a_handoff(setup):
    # The hand around the box's top end, where the cup holds it: the two tools meet at every
    # handoff pose (their relative pose is the grasps'), and no handoff pose is spent on them.
    robot, planner, params = setup
    box, candidates = box_standing(), placements(vacuum_face_down=True)
    q_left, q_right = home(robot)
    reason = "handoff: the hand meets the cup at the grasp (at every handoff pose)"
    top = top_finger_grasps()
    world = cplace.CollisionWorld(robot, environment(), params.world)
    T_cup = top_vacuum_grasp().T_object_tool
    assert all(world.tips_collide("left", T_cup, "right", f.T_object_tool) for f in top)
    assert not any(
        world.tips_collide("left", T_cup, "right", f.T_object_tool) for f in bottom_finger_grasps()
    )
    blocked = planner.plan(box, [top_vacuum_grasp()], top, candidates, q_left, q_right)
    assert blocked.stats.rejections[reason] == len(top)
    assert blocked.stats.handoffs_tried == 0
    assert not blocked.solved or blocked.plan.mode == "hand-place"
    both = planner.plan(
        box, [top_vacuum_grasp()], top + bottom_finger_grasps(), candidates, q_left, q_right
    )
    assert both.solved and both.plan.mode == "hoff-place", both.stats
    assert both.stats.rejections[reason] == len(top)
    assert both.plan.finger_grasp.T_object_tool[2, 3] < 0  # one from below
    assert planner.verify(both.plan, box, q_left, q_right) == ""


def test_the_hand_picks_with_its_own_grasps_when_given_them(setup):
    """Without a vacuum grasp only the hand can pick. The finger grasps from below (a handoff's)
    would put the hand into the table; given the grasps from above as the hand's picks, it picks
    with one of those and places the box (mode "hand-place")."""
    robot, planner, _ = setup
    args = (box_standing(), [], bottom_finger_grasps(), placements(False), *home(robot))
    assert planner.plan(*args).status != cplace.PlanStatus.SOLVED
    picks = top_finger_grasps()
    result = planner.plan(*args, hand_pick_grasps=picks)
    assert result.status == cplace.PlanStatus.SOLVED and result.plan.mode == "hand-place"
    used = result.plan.finger_grasp.T_object_tool
    assert any(np.allclose(used, g.T_object_tool) for g in picks)
    assert {a.arm for a in result.plan.actions} == {"right"}  # the cup never moves
    with pytest.raises(ValueError, match="hand_pick_grasps"):
        planner.plan(*args, hand_pick_grasps=[top_vacuum_grasp()])
