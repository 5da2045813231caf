"""HumanSeparationLimit: the person as a value, the rows, and the limit in stock mink."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest
from _qp_helpers import gripper, place_hand

from qp_psdapf import ConfigError, DataError
from qp_psdapf.human.bodies import BodyPart, HumanBodies
from qp_psdapf.qp.limits import (
    HumanSeparationLimit,
    arm_geoms,
    robot_collision_geoms,
)
from qp_psdapf.qp.limits.human_separation import MAX_UNCERTAINTY
from qp_psdapf.qp.separation import LAG_FROM, LAG_TO, ProtectiveSeparation, approach_lag

DT = 0.01


def _configuration(scene, q, hand):
    configuration = mink.Configuration(scene)
    place_hand(configuration, hand, q)
    return configuration


def test_a_row_is_kept_still_violated_moving_in_and_satisfied_moving_out(scene, ready):
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    for gap, inside in ((0.16, False), (0.04, True)):
        limit.update(HumanBodies.hand(x0 + np.array([gap + 0.045, 0.0, 0.0])))
        assert limit.compute_rows(configuration, DT) >= 1
        G, h = limit.G[: limit.n_active], limit.h[: limit.n_active]
        assert (h.min() < 0.0) == inside  # standing still keeps the rows only outside
        jac = np.zeros((3, scene.nv))
        mujoco.mj_jacSite(scene, configuration.data, jac, None, scene.site("gripper").id)
        towards = np.linalg.lstsq(jac, np.array([0.02, 0.0, 0.0]), rcond=None)[0]
        assert (G @ towards > h).any()  # moving the gripper 2 cm at the hand breaks a row
        if not inside:
            assert (G @ -towards <= h).all()  # moving away keeps them


def test_a_far_person_makes_no_row_and_mink_sees_an_inactive_constraint(scene, ready):
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    limit.update(HumanBodies.hand(gripper(scene, ready) + np.array([1.5, 0.0, 0.0])))
    assert limit.compute_qp_inequalities(configuration, DT).inactive
    limit.update(HumanBodies())
    assert limit.compute_qp_inequalities(configuration, DT).inactive


def test_an_approaching_part_has_a_tighter_row_and_a_predicted_one_is_still(scene, ready):
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    hand = x0 + np.array([0.25, 0.0, 0.0])
    h = {}
    for label, velocity, kind in (
        ("still", None, "measured"),
        ("coming", (-1.0, 0.0, 0.0), "measured"),
        ("predicted", (-1.0, 0.0, 0.0), "predicted"),
    ):
        limit.update(HumanBodies.of([BodyPart.sphere(hand, 0.045, velocity, kind=kind)]))
        limit.compute_rows(configuration, DT)
        h[label] = limit.h[: limit.n_active].min()
    assert h["coming"] < h["still"] - 0.01
    assert h["predicted"] == pytest.approx(h["still"])


def test_a_path_is_kept_from_by_the_arm_only_and_rows_are_named(scene, ready):
    limit = HumanSeparationLimit(scene, max_rows=20)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    torso = scene.geom("torso_lift_link_collision")
    centre = configuration.data.geom_xpos[torso.id]
    path = BodyPart.capsule(
        centre + np.array((0.3, -0.3, 0.0)),
        centre + np.array((0.3, 0.3, 0.0)),
        0.05,
        kind="path",
        name="path",
    )
    hand = BodyPart.sphere(centre + np.array((0.3, 0.0, 0.0)), 0.045, name="hand")
    limit.update(HumanBodies.of([path, hand]))
    limit.compute_rows(configuration, DT)
    names = limit.row_names
    assert [limit.row_name(i) for i in range(limit.n_active)] == names  # one row, or all
    assert "separation:torso_lift_link_collision/hand" in names
    assert "separation:torso_lift_link_collision/path" not in names
    assert limit.row_kind.count("path") >= 1


def test_uncertainty_widens_the_bound_and_the_reach(scene, ready):
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    far = x0 + np.array([0.9, 0.0, 0.0])
    limit.update(HumanBodies.hand(far))
    assert limit.compute_rows(configuration, DT) == 0
    limit.update(HumanBodies.hand(far, uncertainty=0.8))  # a lost track, 0.4 s at 2 m/s
    assert limit.compute_rows(configuration, DT) >= 1
    assert limit.h[: limit.n_active].min() < 0.0  # the arm must leave


def test_bad_parts_are_refused():
    with pytest.raises(ConfigError):
        BodyPart.sphere((0.0, np.nan, 0.0), 0.05)
    with pytest.raises(ConfigError):
        BodyPart.sphere((0.0, 0.0, 0.0), -0.05)
    with pytest.raises(ConfigError):
        BodyPart.sphere((0.0, 0.0, 0.0), 0.05, kind="ghost")
    with pytest.raises(ConfigError):
        HumanBodies.of([], extra_delay=-1.0)


@pytest.mark.parametrize(
    "fields",
    [
        {"start": np.zeros((2, 3))},
        {"radius": np.array([np.nan])},
        {"velocity": np.full((1, 3), np.inf)},
        {"uncertainty": np.array([-0.01])},
        {"kind": np.array([99])},
        {"kind": np.array([0.5])},
        {"names": "hand"},
        {"start": "here"},
    ],
    ids=lambda f: f"{f}"[:40],
)
def test_the_limit_refuses_malformed_parts_its_compiled_rows_would_misread(scene, ready, fields):
    """A user of stock mink hands the parts to the limit directly: malformed ones are
    refused there (the rows' kernels index without bounds checks), and the limit keeps
    the last good parts."""
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    good = HumanBodies.hand(gripper(scene, ready) + np.array([0.1, 0.0, 0.0]))
    limit.update(good)
    with pytest.raises(DataError):
        limit.update(good._replace(**fields))
    assert limit.bodies.names == good.names
    np.testing.assert_array_equal(limit.bodies.start, good.start)
    assert limit.compute_rows(configuration, DT) >= 1


def test_in_stock_mink_a_sphere_coming_at_the_arm_is_given_way_to(scene, ready):
    """mink.solve_ik with mink's CollisionAvoidanceLimit lets a sphere moving at the arm
    through d_min; the same solve with HumanSeparationLimit instead keeps it."""
    x0 = gripper(scene, ready)
    start = x0 + np.array([0.45, 0.0, 0.0])
    robot = robot_collision_geoms(scene)
    hand_geom = scene.geom("human_hand_geom").id
    mocap = scene.body_mocapid[scene.body("human_hand").id]
    d_min = 0.05

    def hand_at(t):
        return start + np.array([-0.5 * min(t, 0.8), 0.0, 0.0])

    def episode(limit_of):
        configuration = mink.Configuration(scene)
        configuration.update(ready)
        task = mink.FrameTask("gripper", "site", position_cost=1.0, orientation_cost=0.0)
        task.set_target_from_configuration(configuration)
        clearance = []
        for k in range(150):
            t = k * DT
            configuration.data.mocap_pos[mocap] = hand_at(t)
            configuration.update(configuration.q)
            clearance.append(
                min(
                    mujoco.mj_geomDistance(
                        scene, configuration.data, g, hand_geom, 10.0, np.zeros(6)
                    )
                    for g in robot
                )
            )
            limits = [mink.ConfigurationLimit(scene), mink.VelocityLimit(scene), limit_of(t)]
            velocity = mink.solve_ik(configuration, [task], DT, "daqp", limits=limits)
            configuration.integrate_inplace(velocity, DT)
        return min(clearance)

    names = [scene.geom(g).name for g in robot]
    stock_limit = mink.CollisionAvoidanceLimit(
        scene,
        [(names, ["human_hand_geom"])],
        minimum_distance_from_collisions=d_min,
        collision_detection_distance=0.3,
    )
    assert episode(lambda t: stock_limit) < d_min

    # The arm's geoms: in a hard QP a row the robot cannot keep (the hand at the head,
    # which only the slow torso lift moves) is infeasible, and mink raises.
    ours = HumanSeparationLimit(scene, robot_geoms=arm_geoms(scene, robot))

    def our_limit(t):
        ours.update(HumanBodies.hand(hand_at(t), (-0.5 if t < 0.8 else 0.0, 0.0, 0.0)))
        return ours

    assert episode(our_limit) >= d_min


def _rows_by_name(limit, configuration, centre, velocity):
    limit.update(HumanBodies.of([BodyPart.sphere(centre, 0.10, velocity, name="head")]))
    k = limit.compute_rows(configuration, DT)
    return {
        name: (h, b)
        for name, h, b in zip(limit.row_names, limit.h[:k], limit.bound[:k], strict=True)
    }


@pytest.mark.parametrize("speed", [2.01, 5.0, 1e3, 1e300])
def test_a_part_faster_than_any_person_is_kept_from_as_if_coming_at_the_arm(scene, ready, speed):
    # A velocity no person has is not believed, whichever way it points: the rows
    # give no credit for leaving and count an approach at v_max at least.
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    centre = x0 + np.array([0.12, 0.0, 0.0])
    still = _rows_by_name(limit, configuration, centre, (0.0, 0.0, 0.0))
    sep = limit.separation
    v_max = sep.max_human_speed
    coming_bound = (sep.reaction_time + sep.stopping_time) * v_max + sep.human_uncertainty
    rng = np.random.default_rng(5)
    directions = np.vstack((np.eye(3), -np.eye(3), rng.normal(size=(8, 3))))
    for direction in directions:
        rows = _rows_by_name(
            limit, configuration, centre, speed * direction / np.linalg.norm(direction)
        )
        assert rows.keys() == still.keys()
        for name, (h, bound) in rows.items():
            assert np.isfinite(h)
            assert h <= still[name][0] - v_max * DT, (direction, name)
            assert bound >= coming_bound
    # Up to v_max a velocity is believed: leaving at v_max relaxes every row.
    leaving = _rows_by_name(limit, configuration, centre, (v_max, 0.0, 0.0))
    assert all(leaving[name][0] > still[name][0] for name in still)
    # Faster than v_max and coming: the measured approach counts, up to 10 m/s.
    slow, fast = (_rows_by_name(limit, configuration, centre, (-s, 0.0, 0.0)) for s in (2.5, 5.0))
    assert all(fast[name][1] > slow[name][1] for name in still)


@pytest.mark.parametrize("far", [3.0, 100.0, 1e9])
def test_a_far_set_that_reaches_the_arm_is_kept_from_however_far_its_centre(scene, ready, far):
    # A track started on a phantom far off may be wrong: its set reaches the arm, and
    # the rows must say so as they do for a set of the same reach centred nearby (they
    # made none while the set was wider than 1.5 m).
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    tightest = {}
    for label, centre_at in (("near", 0.3), ("far", far)):
        centre = x0 + np.array([centre_at, 0.0, 0.0])
        limit.update(HumanBodies.hand(centre, uncertainty=centre_at - 0.05))
        k = limit.compute_rows(configuration, DT)
        assert k == limit.max_rows
        h, bound = limit.h[:k], limit.bound[:k]
        assert np.all(np.isfinite(h))
        distances = np.array([row.distance for row in limit.rows])
        assert np.all(bound <= distances.min() + MAX_UNCERTAINTY + 1.0)  # numbers in range
        tightest[label] = h.min()
    assert tightest["near"] < 0.0  # the arm must leave
    assert tightest["far"] == pytest.approx(tightest["near"], abs=2e-3)


def test_the_rows_a_tick_may_use_are_a_value_of_the_update(scene, ready):
    x0 = gripper(scene, ready)
    limit = HumanSeparationLimit(scene, max_rows=12)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    near = HumanBodies.hand(x0 + np.array([0.1, 0.0, 0.0]), uncertainty=0.3)
    counts = []
    for rows in (3, None, 20, 0):
        limit.update(near, rows=rows)
        counts.append(limit.compute_rows(configuration, DT))
        assert np.all(limit.h[counts[-1] :] == limit.h.max())  # the rest relaxed
    assert counts == [3, 12, 12, 1]


def test_the_lag_of_a_tracked_approach_ramps_in_from_rest_and_is_whole_when_coming():
    lag = 1.0
    speeds = np.linspace(-1.0, 2.0, 301)
    values = np.array([approach_lag(s, lag) for s in speeds])
    assert np.all(values[speeds <= LAG_FROM] == 0.0)  # at rest or leaving: as tracked
    assert np.all(values[speeds >= LAG_TO] == lag)
    assert np.all(np.diff(values) >= 0.0)  # continuous and never shrinking with speed
    assert (
        np.max(np.abs(np.diff(values)))
        <= lag * (speeds[1] - speeds[0]) / (LAG_TO - LAG_FROM) + 1e-12
    )
    assert approach_lag(1.0, 0.0) == 0.0


@pytest.mark.parametrize("velocity", [(-1.0, 0.0, 0.0), (-0.2, 0.0, 0.0)])
def test_an_approaching_part_is_kept_from_as_if_faster_than_tracked(scene, ready, velocity):
    # The tracked speed of a hand speeding up lags it: an approaching part's bound
    # counts a_h,max * velocity_lag more speed (ramped in); a still or leaving part's
    # does not.
    x0 = gripper(scene, ready)
    configuration = _configuration(scene, ready, np.array([0.0, 0.0, -100.0]))
    centre = x0 + np.array([0.3, 0.0, 0.0])
    lagging = HumanSeparationLimit(
        scene, separation=ProtectiveSeparation(velocity_lag=0.05), human_acceleration=10.0
    )
    exact = HumanSeparationLimit(scene, human_acceleration=10.0)
    assert exact.separation.velocity_lag == 0.0  # off by default
    for v, grows in ((velocity, True), ((0.0, 0.0, 0.0), False), ((1.0, 0.0, 0.0), False)):
        with_lag = _rows_by_name(lagging, configuration, centre, v)
        without = _rows_by_name(exact, configuration, centre, v)
        assert with_lag.keys() == without.keys() and with_lag
        for name, (h, bound) in with_lag.items():
            if grows:
                # At least the reaction and stopping times' worth of the lag speed.
                approach = -float(np.dot(v, (1.0, 0.0, 0.0)))
                extra = approach_lag(approach, 10.0 * 0.05) * (
                    lagging.separation.reaction_time + lagging.separation.stopping_time
                )
                assert bound >= without[name][1] + extra * 0.5, name
                assert h < without[name][0], name
            else:
                assert bound == without[name][1] and h == without[name][0], name
