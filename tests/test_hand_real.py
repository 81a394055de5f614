"""Real hand models through ``hand.load``, checked against MuJoCo itself.

Files: the Shadow hand and Adroit (MJCF, from gymnasium-robotics), the Allegro hand (URDF, from
example-robot-data) and hand-written fixtures in ``tests/data/hands`` (a URDF without inertias,
URDF ``<mimic>``, a nonlinear joint equality with nonzero refs, a scene with a table and a free
object, a palm-arch joint shared by two fingers, a connect equality that must be refused).

For every loadable file the reference is MuJoCo's own forward kinematics of the same file:
``data.qpos`` is set from ``h.file_positions(theta)`` (base joints at qpos0, or the values given
to ``base_joints``), and the fingertip site or body pose is read after ``mj_kinematics``.
Jacobians are checked against central differences of those poses (docs/conventions.md §11:
spatial twist ``(ṗ − ω × p, ω)`` with ``ω̂ = Ṙ Rᵀ``, body twist ``(Rᵀ ṗ, (Rᵀ Ṙ)^∨)``).
"""

from __future__ import annotations

import importlib.metadata
import importlib.util
import re
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pytest

import graspkit as gk
from graspkit import hand
from graspkit.cli import main
from graspkit.errors import InputError

DATA = Path(__file__).parent / "data" / "hands"
STEP = 1e-6
"""Central-difference step (rad or m)."""
POSE_TOL = 1e-9
JACOBIAN_TOL = 1e-6

HINGE, SLIDE = int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)
BODY, JOINT, SITE = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_SITE


# --------------------------------------------------------------------------------------------
# Where the packaged models are (found through the installed packages, never a fixed path)
# --------------------------------------------------------------------------------------------


def gym_assets() -> Path | None:
    """gymnasium_robotics' asset folder, found without importing the package (it warns)."""
    spec = importlib.util.find_spec("gymnasium_robotics")
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(next(iter(spec.submodule_search_locations))) / "envs" / "assets"


def allegro_urdf() -> Path | None:
    """The right Allegro hand URDF shipped by example-robot-data (a cmeel package)."""
    try:
        files = importlib.metadata.files("example-robot-data") or []
    except importlib.metadata.PackageNotFoundError:
        return None
    for file in files:
        if str(file).endswith("allegro_hand_description/urdf/allegro_right_hand.urdf"):
            return Path(str(file.locate()))
    return None


GYM = gym_assets()
SHADOW_REACH = None if GYM is None else GYM / "hand" / "reach.xml"
SHADOW_BLOCK = None if GYM is None else GYM / "hand" / "manipulate_block_touch_sensors.xml"
ADROIT = None if GYM is None else GYM / "adroit_hand" / "adroit_relocate.xml"
ALLEGRO = allegro_urdf()

SHADOW_TIPS = tuple(f"robot0:S_{f}tip" for f in ("ff", "mf", "rf", "lf", "th"))
SHADOW_FINGER_JOINTS = tuple(
    [f"robot0:{f}J{j}" for f in ("FF", "MF", "RF") for j in (3, 2, 1, 0)]
    + [f"robot0:LFJ{j}" for j in (4, 3, 2, 1, 0)]
    + [f"robot0:THJ{j}" for j in (4, 3, 2, 1, 0)]
)
ALLEGRO_TIPS = tuple(f"link_{n}.0_tip" for n in (3, 7, 11, 15))
"""The Allegro URDF's fingertips: fixed links below each finger's last link."""
ADROIT_ARM = ("ARTx", "ARTy", "ARTz", "ARRx", "ARRy", "ARRz", "WRJ1", "WRJ0")


# --------------------------------------------------------------------------------------------
# The files and what loading each must give
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """A file, the load arguments, and the expected palm, tips, base and coupled joints."""

    path: Path | None
    palm: str
    tips: tuple[str, ...]
    num_joints: int
    base: frozenset[str] = frozenset()
    dependent: frozenset[str] = frozenset()
    options: dict = field(default_factory=dict)


CASES = {
    "shadow_reach": Case(
        SHADOW_REACH,
        "robot0:palm",
        SHADOW_TIPS,
        22,
        base=frozenset({"robot0:WRJ1", "robot0:WRJ0"}),
    ),
    "shadow_block_touch_scene": Case(
        SHADOW_BLOCK,
        "robot0:palm",
        SHADOW_TIPS,
        22,
        base=frozenset({"robot0:WRJ1", "robot0:WRJ0"}),
    ),
    "shadow_wrist_bent": Case(
        SHADOW_REACH,
        "robot0:palm",
        SHADOW_TIPS,
        22,
        base=frozenset({"robot0:WRJ1", "robot0:WRJ0"}),
        options={"base_joints": {"robot0:WRJ1": 0.1, "robot0:WRJ0": -0.3}},
    ),
    "shadow_from_forearm": Case(  # the wrist joints become joints shared by all five fingers
        SHADOW_REACH,
        "robot0:forearm",
        SHADOW_TIPS,
        24,
        options={"palm": "robot0:forearm"},
    ),
    "adroit_relocate": Case(
        ADROIT, "palm", tuple(s[7:] for s in SHADOW_TIPS), 22, base=frozenset(ADROIT_ARM)
    ),
    "adroit_arm_moved": Case(
        ADROIT,
        "palm",
        tuple(s[7:] for s in SHADOW_TIPS),
        22,
        base=frozenset(ADROIT_ARM),
        options={"base_joints": {"ARTz": 0.1, "ARRx": 0.2, "WRJ1": -0.3}},
    ),
    "allegro_urdf": Case(ALLEGRO, "palm_link", ALLEGRO_TIPS, 16),
    "urdf_without_inertias": Case(
        DATA / "two_finger_no_inertial.urdf", "palm", ("f1_tip", "f2_tip"), 5
    ),
    "urdf_mimic": Case(
        DATA / "mimic_wrist.urdf",
        "palm",
        ("a_tip", "b2", "c3"),
        6,
        base=frozenset({"wrist"}),
        dependent=frozenset({"a_dip", "c_dip"}),
    ),
    "urdf_mimic_wrist_turned": Case(
        DATA / "mimic_wrist.urdf",
        "palm",
        ("a_tip", "b2", "c3"),
        6,
        base=frozenset({"wrist"}),
        dependent=frozenset({"a_dip", "c_dip"}),
        options={"base_joints": {"wrist": 0.3}},
    ),
    "mjcf_equality": Case(
        DATA / "coupled.xml",
        "palm",
        ("index_tip", "middle_tip", "thumb_tip"),
        7,
        dependent=frozenset({"index_dip"}),
    ),
    "mjcf_chained_couplings": Case(
        DATA / "chained.xml",
        "palm",
        ("a_tip", "b_tip", "c_tip"),
        3,
        base=frozenset({"wrist"}),
        dependent=frozenset({"a2", "a3", "b1", "b3", "c1"}),
    ),
    "mjcf_chained_couplings_wrist_bent": Case(
        DATA / "chained.xml",
        "palm",
        ("a_tip", "b_tip", "c_tip"),
        3,
        base=frozenset({"wrist"}),
        dependent=frozenset({"a2", "a3", "b1", "b3", "c1"}),
        options={"base_joints": {"wrist": 0.5}},
    ),
    "mjcf_scene": Case(
        DATA / "scene.xml", "palm", ("left_dist", "right_dist"), 5, base=frozenset({"palm_free"})
    ),
    "mjcf_palm_arch": Case(DATA / "arch.xml", "palm", ("index_tip", "ring_tip", "little_tip"), 6),
}


# --------------------------------------------------------------------------------------------
# MuJoCo reference
# --------------------------------------------------------------------------------------------


def reference_model(path: Path) -> mujoco.MjModel:
    """MuJoCo's compile of the file, static bodies kept; bounded inertias where MuJoCo refuses.

    Static bodies are not fused (``fusestatic`` off), so a URDF's fixed links stay bodies with
    their frames. Inertias change no frame, so the kinematics are those of the file either way.
    """
    spec = mujoco.MjSpec.from_file(str(path))
    spec.compiler.fusestatic = False
    try:
        return spec.compile()
    except ValueError:
        spec = mujoco.MjSpec.from_file(str(path))  # a fresh spec: a failed compile edits it
        spec.compiler.fusestatic = False
        spec.compiler.balanceinertia = True
        spec.compiler.boundmass = 1e-6
        spec.compiler.boundinertia = 1e-9
        return spec.compile()


def body_id(model: mujoco.MjModel, name: str) -> int:
    return 0 if name == "world" else mujoco.mj_name2id(model, BODY, name)


def joint_id(model: mujoco.MjModel, name: str) -> int:
    index = mujoco.mj_name2id(model, JOINT, name)
    assert index >= 0, f"no joint {name!r} in the file"
    return index


def ancestors(model: mujoco.MjModel, body: int) -> list[int]:
    """Strict ancestors of ``body``, nearest first, ending with the world (0)."""
    out = []
    while body != 0:
        body = int(model.body_parentid[body])
        out.append(body)
    return out


def joint_name(model: mujoco.MjModel, joint: int) -> str:
    return mujoco.mj_id2name(model, JOINT, joint)


def joints_below(model: mujoco.MjModel, palm: int) -> list[str]:
    """Hinge and slide joints on bodies strictly below ``palm``, in file order."""
    return [
        joint_name(model, j)
        for j in range(model.njnt)
        if model.jnt_type[j] in (HINGE, SLIDE) and palm in ancestors(model, model.jnt_bodyid[j])
    ]


def joints_at_or_above(model: mujoco.MjModel, palm: int) -> set[str]:
    bodies = {palm, *ancestors(model, palm)} if palm else {0}
    return {joint_name(model, j) for j in range(model.njnt) if model.jnt_bodyid[j] in bodies}


def joint_equalities(model: mujoco.MjModel) -> dict[str, tuple[str | None, np.ndarray]]:
    """Active joint equalities: joint1 -> (joint2 or None, polycoef c0..c4)."""
    out = {}
    for e in range(model.neq):
        if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT and model.eq_active0[e]:
            second = int(model.eq_obj2id[e])
            out[joint_name(model, model.eq_obj1id[e])] = (
                joint_name(model, second) if second >= 0 else None,
                model.eq_data[e, :5].copy(),
            )
    return out


def polynomial(model: mujoco.MjModel, dependent: str, q: np.ndarray) -> float:
    """``a = a_ref + c0 + c1 (b − b_ref) + …`` at qpos ``q``, refs at qpos0 (MuJoCo's rule)."""
    source, coef = joint_equalities(model)[dependent]
    a_ref = model.qpos0[model.jnt_qposadr[joint_id(model, dependent)]]
    if source is None:
        return float(a_ref + coef[0])
    b = model.jnt_qposadr[joint_id(model, source)]
    dx = q[b] - model.qpos0[b]
    return float(a_ref + sum(c * dx**i for i, c in enumerate(coef)))


@dataclass
class Loaded:
    """A case, the hand loaded from it, and MuJoCo's own model of the same file."""

    name: str
    case: Case
    hand: hand.Hand
    model: mujoco.MjModel
    data: mujoco.MjData

    @property
    def base_values(self) -> dict[str, float]:
        return dict(self.case.options.get("base_joints", {}))

    def qpos(self, theta: np.ndarray) -> np.ndarray:
        """Full qpos: qpos0, then the base joints given, then ``file_positions(theta)``."""
        q = self.model.qpos0.copy()
        for name, value in self.base_values.items():
            q[self.model.jnt_qposadr[joint_id(self.model, name)]] = value
        for name, value in self.hand.file_positions(theta).items():
            q[self.model.jnt_qposadr[joint_id(self.model, name)]] = float(value)
        return q

    def forward(self, q: np.ndarray) -> None:
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)

    def frame(self, name: str) -> np.ndarray:
        """World pose of site ``name`` (else body ``name``) after :meth:`forward`."""
        g = np.eye(4)
        site = mujoco.mj_name2id(self.model, SITE, name)
        if site >= 0:
            g[:3, :3] = self.data.site_xmat[site].reshape(3, 3)
            g[:3, 3] = self.data.site_xpos[site]
        else:
            body = body_id(self.model, name)
            assert body >= 0, f"tip {name!r} is neither a site nor a body of the file"
            g[:3, :3] = self.data.xmat[body].reshape(3, 3)
            g[:3, 3] = self.data.xpos[body]
        return g

    def tips(self, theta: np.ndarray) -> np.ndarray:
        """MuJoCo's fingertip poses ``(k, 4, 4)`` at independent coordinates ``theta``."""
        self.forward(self.qpos(theta))
        return np.stack([self.frame(f.tip) for f in self.hand.fingers])

    def limits(self) -> np.ndarray:
        """MuJoCo's ranges of ``hand.joint_names`` (±inf when unlimited), read here."""
        out = np.tile([-np.inf, np.inf], (self.hand.num_joints, 1))
        for i, name in enumerate(self.hand.joint_names):
            j = joint_id(self.model, name)
            if self.model.jnt_limited[j]:
                out[i] = self.model.jnt_range[j]
        return out

    def sample(self, shape: tuple[int, ...], seed: int) -> np.ndarray:
        """Independent coordinates inside the file's limits (uniform(−1, 1) where unlimited)."""
        limits = self.limits()
        lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -1.0)
        hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], 1.0)
        u = np.random.default_rng(seed).uniform(0.05, 0.95, (*shape, lo.size))
        return lo + u * (hi - lo)

    def jacobians(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spatial and body Jacobians ``(k, 6, N)`` by central differences of MuJoCo's poses."""
        g = self.tips(theta)
        R, p = g[:, :3, :3], g[:, :3, 3]
        k, n = len(self.hand.fingers), self.hand.num_joints
        spatial, body = np.zeros((k, 6, n)), np.zeros((k, 6, n))
        for j in range(n):
            up, down = theta.copy(), theta.copy()
            up[j] += STEP
            down[j] -= STEP
            dg = (self.tips(up) - self.tips(down)) / (2 * STEP)
            dR, dp = dg[:, :3, :3], dg[:, :3, 3]
            w = vee(dR @ np.swapaxes(R, 1, 2))
            spatial[:, :3, j] = dp - np.cross(w, p)
            spatial[:, 3:, j] = w
            body[:, :3, j] = np.einsum("kji,kj->ki", R, dp)
            body[:, 3:, j] = vee(np.swapaxes(R, 1, 2) @ dR)
        return spatial, body


def vee(w_hat: np.ndarray) -> np.ndarray:
    """The vector of the skew part of ``(..., 3, 3)``."""
    skew = 0.5 * (w_hat - np.swapaxes(w_hat, -1, -2))
    return np.stack([skew[..., 2, 1], skew[..., 0, 2], skew[..., 1, 0]], axis=-1)


def inverse_adjoint(g: np.ndarray) -> np.ndarray:
    """``Ad_{g⁻¹} = [[Rᵀ, −Rᵀ p̂], [0, Rᵀ]]`` (docs/conventions.md §2)."""
    R, p = g[:3, :3], g[:3, 3]
    p_hat = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    out = np.zeros((6, 6))
    out[:3, :3] = R.T
    out[:3, 3:] = -R.T @ p_hat
    out[3:, 3:] = R.T
    return out


def case_params(names):
    return [
        pytest.param(
            name,
            id=name,
            marks=pytest.mark.skipif(CASES[name].path is None, reason="model package missing"),
        )
        for name in names
    ]


_LOADED: dict[str, Loaded] = {}


def load_case(name: str) -> Loaded:
    """Load each case once per test process (the hand and MuJoCo's model of the file)."""
    if name not in _LOADED:
        case = CASES[name]
        model = reference_model(case.path)
        _LOADED[name] = Loaded(
            name, case, hand.load(case.path, **case.options), model, mujoco.MjData(model)
        )
    return _LOADED[name]


@pytest.fixture(scope="module", params=case_params(CASES))
def loaded(request: pytest.FixtureRequest) -> Loaded:
    return load_case(request.param)


# --------------------------------------------------------------------------------------------
# Every file: palm, tips, joints, limits, couplings, poses, Jacobians, batches
# --------------------------------------------------------------------------------------------


def test_reference_expectations_agree_with_mujoco(loaded: Loaded) -> None:
    """Guards the expectations written above (not the loader): MuJoCo's view of the file."""
    model, case = loaded.model, loaded.case
    palm = body_id(model, case.palm)
    assert palm >= 0
    assert joints_at_or_above(model, palm) == set(case.base)
    assert set(joint_equalities(model)) & set(joints_below(model, palm)) == set(case.dependent)
    assert len(joints_below(model, palm)) - len(case.dependent) == case.num_joints


def test_palm_tips_and_fingers_are_found(loaded: Loaded) -> None:
    h, case, model = loaded.hand, loaded.case, loaded.model
    assert h.palm == case.palm
    tips = [f.tip for f in h.fingers]
    assert len(tips) == len(set(tips)) == len(case.tips)
    assert set(tips) == set(case.tips)
    for finger in h.fingers:  # the finger is named after the tip's body
        site = mujoco.mj_name2id(model, SITE, finger.tip)
        body = model.site_bodyid[site] if site >= 0 else body_id(model, finger.tip)
        assert finger.name == mujoco.mj_id2name(model, BODY, body)


def test_independent_joints_are_the_uncoupled_joints_below_the_palm(loaded: Loaded) -> None:
    h, case, model = loaded.hand, loaded.case, loaded.model
    names = list(h.joint_names)
    assert h.num_joints == len(names) == case.num_joints
    assert len(set(names)) == len(names), "a joint listed twice"
    below = joints_below(model, body_id(model, case.palm))
    assert set(names) == set(below) - set(case.dependent)
    assert not set(names) & (set(case.base) | set(case.dependent))


def test_joint_names_follow_the_file_order(loaded: Loaded) -> None:
    ids = [joint_id(loaded.model, name) for name in loaded.hand.joint_names]
    assert ids == sorted(ids)


def test_joint_limits_are_the_files_and_unlimited_joints_stay_unbounded(loaded: Loaded) -> None:
    limits = np.asarray(loaded.hand.joint_limits)
    assert limits.shape == (loaded.hand.num_joints, 2)
    np.testing.assert_array_equal(limits, loaded.limits())


def test_file_positions_give_every_joint_below_the_palm(loaded: Loaded) -> None:
    h, model, case = loaded.hand, loaded.model, loaded.case
    theta = loaded.sample((), seed=1)
    positions = h.file_positions(theta)
    assert set(positions) == set(joints_below(model, body_id(model, case.palm)))
    for name, value in zip(h.joint_names, theta, strict=True):
        assert float(positions[name]) == pytest.approx(value, abs=1e-15)
    q = loaded.qpos(theta)
    for name in case.dependent:
        assert float(positions[name]) == pytest.approx(polynomial(model, name, q), abs=1e-12)
    if case.dependent:  # and MuJoCo agrees that its equality constraints hold there
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_fwdPosition(model, data)
        rows = data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert np.count_nonzero(rows) >= len(case.dependent)
        np.testing.assert_allclose(data.efc_pos[: data.nefc][rows], 0.0, atol=1e-12)


def test_base_is_the_palm_pose_with_base_joints_held(loaded: Loaded) -> None:
    model = loaded.model
    q = model.qpos0.copy()
    for name, value in loaded.base_values.items():
        q[model.jnt_qposadr[joint_id(model, name)]] = value
    loaded.forward(q)
    expected = np.eye(4) if loaded.case.palm == "world" else loaded.frame(loaded.case.palm)
    np.testing.assert_allclose(loaded.hand.base, expected, atol=POSE_TOL)


def test_fingertip_poses_match_mujoco(loaded: Loaded) -> None:
    h = loaded.hand
    k = len(h.fingers)
    for theta in loaded.sample((3,), seed=2):
        poses = np.asarray(h.fingertip_poses(theta))
        assert poses.shape == (k, 4, 4)
        np.testing.assert_allclose(poses, loaded.tips(theta), atol=POSE_TOL, rtol=0)


def test_jacobians_match_mujoco_finite_differences(loaded: Loaded) -> None:
    h = loaded.hand
    k, n = len(h.fingers), h.num_joints
    for theta in loaded.sample((2,), seed=3):
        spatial = np.asarray(h.spatial_jacobians(theta))
        body = np.asarray(h.body_jacobians(theta))
        assert spatial.shape == body.shape == (k, 6, n)
        want_spatial, want_body = loaded.jacobians(theta)
        np.testing.assert_allclose(spatial, want_spatial, atol=JACOBIAN_TOL, rtol=0)
        np.testing.assert_allclose(body, want_body, atol=JACOBIAN_TOL, rtol=0)
        poses = np.asarray(h.fingertip_poses(theta))
        for i in range(k):  # J^b = Ad_{g⁻¹} J^s, exactly
            np.testing.assert_allclose(
                body[i], inverse_adjoint(poses[i]) @ spatial[i], atol=1e-12, rtol=0
            )


def test_batched_theta_gives_the_stacked_results(loaded: Loaded) -> None:
    h = loaded.hand
    k, n = len(h.fingers), h.num_joints
    thetas = loaded.sample((3, 2), seed=4)
    poses = np.asarray(h.fingertip_poses(thetas))
    spatial = np.asarray(h.spatial_jacobians(thetas))
    body = np.asarray(h.body_jacobians(thetas))
    positions = h.file_positions(thetas)
    assert poses.shape == (3, 2, k, 4, 4)
    assert spatial.shape == body.shape == (3, 2, k, 6, n)
    for index in np.ndindex(3, 2):
        theta = thetas[index]
        np.testing.assert_allclose(poses[index], h.fingertip_poses(theta), atol=1e-14, rtol=0)
        np.testing.assert_allclose(spatial[index], h.spatial_jacobians(theta), atol=1e-14, rtol=0)
        np.testing.assert_allclose(body[index], h.body_jacobians(theta), atol=1e-14, rtol=0)
        single = h.file_positions(theta)
        assert set(positions) == set(single)
        for name, value in single.items():
            assert np.shape(positions[name]) == (3, 2)
            assert np.asarray(positions[name])[index] == pytest.approx(float(value), abs=1e-14)


# --------------------------------------------------------------------------------------------
# Particular files
# --------------------------------------------------------------------------------------------


def test_couplings_follow_the_files_polynomials() -> None:
    """Written out by hand from the fixtures, without MuJoCo's eq_data."""
    mimic = load_case("urdf_mimic").hand
    theta = load_case("urdf_mimic").sample((), seed=5)
    values = dict(zip(mimic.joint_names, theta, strict=True))
    positions = mimic.file_positions(theta)
    assert float(positions["a_dip"]) == pytest.approx(0.1 + 0.7 * values["a_flex"], abs=1e-14)
    assert float(positions["c_dip"]) == pytest.approx(-0.5 * values["c_flex"], abs=1e-14)

    coupled = load_case("mjcf_equality")
    theta = coupled.sample((), seed=6)
    values = dict(zip(coupled.hand.joint_names, theta, strict=True))
    positions = coupled.hand.file_positions(theta)
    dx = values["index_flex"] - 0.3  # ref of index_flex
    assert float(positions["index_dip"]) == pytest.approx(
        -0.2 + 0.1 + 0.8 * dx + 0.3 * dx**2, abs=1e-14
    )


@pytest.mark.parametrize("wrist", [None, 0.5])
def test_chained_cross_finger_fixed_and_base_couplings(wrist: float | None) -> None:
    """chained.xml by hand: a2(a1), a3(a2(a1)), b1(a1), b3 fixed, c1(wrist) fixed."""
    name = "mjcf_chained_couplings" + ("" if wrist is None else "_wrist_bent")
    loaded = load_case(name)
    h = loaded.hand
    assert list(h.joint_names) == ["a1", "b2", "c2"]
    theta = loaded.sample((), seed=12)
    positions = {k: float(v) for k, v in h.file_positions(theta).items()}
    u = theta[0] - 0.1
    a2 = 0.05 + 0.9 * u - 0.2 * u**2
    expected = {
        "a1": theta[0],
        "a2": a2,
        "a3": -0.1 + 0.5 * a2 + 0.1 * a2**3,
        "b1": 0.3 + 0.02 - 0.6 * u,
        "b2": theta[1],
        "b3": 0.05 + 0.25,
        "c1": -0.2 + 0.1 + 0.5 * ((0.2 if wrist is None else wrist) - 0.2),
        "c2": theta[2],
    }
    assert positions == pytest.approx(expected, abs=1e-14)


def test_inactive_equality_is_ignored_and_an_unranged_joint_is_unlimited() -> None:
    h = load_case("mjcf_equality").hand
    assert "middle_roll" in h.joint_names
    row = h.joint_limits[list(h.joint_names).index("middle_roll")]
    assert row[0] == -np.inf
    assert row[1] == np.inf


def test_continuous_urdf_joint_is_unlimited() -> None:
    h = load_case("urdf_without_inertias").hand
    row = h.joint_limits[list(h.joint_names).index("f2_spin")]
    np.testing.assert_array_equal(row, [-np.inf, np.inf])


@pytest.mark.parametrize(
    "name", case_params(["allegro_urdf", "urdf_without_inertias", "urdf_mimic_wrist_turned"])
)
def test_urdf_fixed_tip_links_are_tips_at_pinocchios_poses(name: str) -> None:
    """A URDF's fixed ``*_tip`` links are the default tips, where pinocchio puts those frames.

    Pinocchio reads the URDF on its own (fixed links become frames), so this checks the tip
    poses against a second parser; both fix the root link at the world origin.
    """
    loaded_case = load_case(name)
    h, case = loaded_case.hand, loaded_case.case
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(case.path))
    data = model.createData()
    frames = [model.frames[model.getFrameId(f.tip)] for f in h.fingers]
    behind = [model.frames[frame.parentFrame].type for frame in frames]  # the link's joint
    assert pin.FIXED_JOINT in behind, "every case here has a fixed tip link"
    for seed in (2, 3):
        theta = loaded_case.sample((), seed=seed)
        q = pin.neutral(model)
        positions = {**loaded_case.base_values, **h.file_positions(theta)}
        for joint, value in positions.items():
            index, angle = model.joints[model.getJointId(joint)], float(value)
            if index.nq == 2:  # a continuous joint: pinocchio's q is (cos, sin)
                q[index.idx_q : index.idx_q + 2] = np.cos(angle), np.sin(angle)
            else:
                q[index.idx_q] = angle
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        tips = h.fingertip_poses(theta)
        for finger, tip in zip(h.fingers, tips, strict=True):
            expected = data.oMf[model.getFrameId(finger.tip)].homogeneous
            np.testing.assert_allclose(tip, expected, atol=POSE_TOL, err_msg=finger.tip)


@pytest.mark.parametrize("name", case_params(["allegro_urdf"]))
def test_urdf_fixed_tip_links_can_be_named(name: str) -> None:
    path = CASES[name].path
    h = hand.load(path, tips=["link_3.0_tip", "link_15.0_tip"])
    assert [f.tip for f in h.fingers] == ["link_3.0_tip", "link_15.0_tip"]
    assert h.palm == "palm_link"
    default = load_case(name).hand
    poses = default.fingertip_poses(np.zeros(default.num_joints))
    by_tip = {f.tip: g for f, g in zip(default.fingers, poses, strict=True)}
    expected = [by_tip[f.tip] for f in h.fingers]
    np.testing.assert_allclose(h.fingertip_poses(np.zeros(h.num_joints)), expected, atol=POSE_TOL)


def test_touch_sensor_sites_are_not_fingertips() -> None:
    for name in ("shadow_reach", "shadow_block_touch_scene", "adroit_relocate", "mjcf_equality"):
        if CASES[name].path is None:
            continue
        tips = [f.tip for f in load_case(name).hand.fingers]
        assert not [t for t in tips if "Tch_" in t or ":T_" in t or "touch" in t]


def test_objects_and_tables_beside_the_hand_are_ignored() -> None:
    for name, others in {
        "adroit_relocate": ("OBJTx", "OBJTy", "OBJTz", "OBJRx", "OBJRy", "OBJRz"),
        "shadow_block_touch_scene": ("object:joint", "target:joint"),
        "mjcf_scene": ("object_free",),
    }.items():
        if CASES[name].path is None:
            continue
        h = load_case(name).hand
        assert not set(others) & (set(h.joint_names) | set(h.file_positions(h.neutral_theta())))
        assert not {"table", "table_leg", "object", "Object", "target"} & {
            f.name for f in h.fingers
        }


@pytest.mark.parametrize(
    ("name", "shared", "fingers"),
    [
        pytest.param("mjcf_palm_arch", ("arch",), ("ring_tip", "little_tip"), id="palm_arch"),
        pytest.param(
            "shadow_from_forearm",
            ("robot0:WRJ1", "robot0:WRJ0"),
            SHADOW_TIPS,
            id="shadow_wrist",
            marks=pytest.mark.skipif(SHADOW_REACH is None, reason="gymnasium-robotics missing"),
        ),
    ],
)
def test_a_joint_shared_by_fingers_is_one_coordinate_in_each_jacobian(
    name: str, shared: tuple[str, ...], fingers: tuple[str, ...]
) -> None:
    loaded = load_case(name)
    h = loaded.hand
    names = list(h.joint_names)
    theta = loaded.sample((), seed=7)
    spatial = np.asarray(h.spatial_jacobians(theta))
    for joint in shared:
        assert names.count(joint) == 1
        column = names.index(joint)
        for i, finger in enumerate(h.fingers):
            norm = np.linalg.norm(spatial[i, :, column])
            if finger.tip in fingers:
                assert norm > 1e-3, f"{joint} does not move {finger.tip}"
            else:
                assert norm == 0.0, f"{joint} moves {finger.tip}"


def test_explicit_tips_choose_the_fingers() -> None:
    if SHADOW_REACH is None:
        pytest.skip("gymnasium-robotics missing")
    tips = ["robot0:S_fftip", "robot0:S_thtip"]
    h = hand.load(SHADOW_REACH, tips=tips)
    assert [f.tip for f in h.fingers] == tips
    assert h.palm == "robot0:palm"
    wanted = {n for n in SHADOW_FINGER_JOINTS if n.startswith(("robot0:FF", "robot0:TH"))}
    assert wanted <= set(h.joint_names)
    reference = Loaded("explicit", CASES["shadow_reach"], h, *_model_and_data(SHADOW_REACH))
    theta = reference.sample((), seed=8)
    np.testing.assert_allclose(h.fingertip_poses(theta), reference.tips(theta), atol=POSE_TOL)


def test_explicit_palm_equal_to_the_default_changes_nothing() -> None:
    default = load_case("mjcf_equality")
    h = hand.load(DATA / "coupled.xml", palm="palm")
    assert h.palm == "palm"
    assert list(h.joint_names) == list(default.hand.joint_names)
    theta = default.sample((), seed=9)
    np.testing.assert_allclose(h.fingertip_poses(theta), default.hand.fingertip_poses(theta))


def _model_and_data(path: Path) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = reference_model(path)
    return model, mujoco.MjData(model)


def test_equality_away_from_the_hand_is_allowed(tmp_path: Path) -> None:
    text = (DATA / "scene.xml").read_text()
    path = tmp_path / "scene_with_weld.xml"
    path.write_text(
        text.replace(
            "</mujoco>",
            '  <equality><weld name="hold_object" body1="object"/></equality>\n</mujoco>',
        )
    )
    h = hand.load(path)
    assert h.palm == "palm"
    assert {f.tip for f in h.fingers} == {"left_dist", "right_dist"}


WORLD_PALM_WITH_OBJECT = """<mujoco><worldbody>
  <body name="f0" pos="0.03 0 0"><joint name="j0" axis="0 1 0" range="-1 1"/>
    <geom size="0.01"/><site name="f0_tip" pos="0 0 0.05"/></body>
  <body name="f1" pos="-0.03 0 0"><joint name="j1" axis="0 1 0" range="-1 1"/>
    <geom size="0.01"/><site name="f1_tip" pos="0 0 0.05"/></body>
  <body name="object" pos="0 0 0.1"><freejoint/><geom size="0.02"/></body>
</worldbody>
<equality>EQUALITY</equality></mujoco>"""


@pytest.mark.parametrize(
    ("equality", "refused"),
    [
        ('<weld name="hold_object" body1="object"/>', False),
        ('<connect name="pin" body1="object" anchor="0 0 0"/>', False),
        ('<weld name="glue" body1="f0" body2="object"/>', True),
    ],
)
def test_a_loop_is_refused_only_through_a_finger_link(tmp_path, equality, refused) -> None:
    path = tmp_path / "world_palm.xml"
    path.write_text(WORLD_PALM_WITH_OBJECT.replace("EQUALITY", equality))
    if refused:
        with pytest.raises(gk.InputError, match="'glue' closes a kinematic loop"):
            hand.load(path)
        return
    h = hand.load(path)
    assert h.palm == "world" and [f.tip for f in h.fingers] == ["f0_tip", "f1_tip"]


@pytest.mark.parametrize(
    ("tips", "message"),
    [(["f0_tip", "f0_tip"], "'f0_tip' named twice"), ([], "at least one site or body")],
)
def test_repeated_or_empty_tips_are_refused(tmp_path, tips, message) -> None:
    path = tmp_path / "world_palm.xml"
    path.write_text(WORLD_PALM_WITH_OBJECT.replace("EQUALITY", ""))
    with pytest.raises(gk.InputError, match=message):
        hand.load(path, tips=tips)


# --------------------------------------------------------------------------------------------
# Grasps and the command line on real hands
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", case_params(["shadow_reach", "allegro_urdf"]))
def test_hand_grasp_at_the_fingertips_of_a_real_hand(name: str) -> None:
    loaded = load_case(name)
    h = loaded.hand
    k = len(h.fingers)
    theta = loaded.sample((), seed=10)
    hg = gk.HandGrasp.at_fingertips(h, theta, gk.HardFinger(0.5))
    assert hg.J_h.shape == (3 * k, h.num_joints)
    assert 1 <= hg.jacobian_rank <= min(3 * k, h.num_joints)
    assert np.isfinite(gk.quality.singularity_distance(hg))


@pytest.mark.parametrize("name", case_params(["shadow_reach", "allegro_urdf", "urdf_mimic"]))
def test_cli_hand_on_a_model_file(name: str, capsys: pytest.CaptureFixture) -> None:
    loaded = load_case(name)
    theta = loaded.sample((), seed=11)
    path = str(loaded.case.path)
    angles = ",".join(repr(float(t)) for t in theta)  # "=": the first angle may be negative
    assert main(["hand", path, f"--theta={angles}"]) == 0
    assert "rank" in capsys.readouterr().out


@pytest.mark.parametrize(
    "name", case_params(["shadow_reach", "allegro_urdf", "urdf_mimic", "mjcf_equality"])
)
def test_cli_lists_the_palm_tips_joints_and_couplings(
    name: str, capsys: pytest.CaptureFixture
) -> None:
    loaded = load_case(name)
    assert main(["hand", str(loaded.case.path), "--list-joints"]) == 0
    out = capsys.readouterr().out
    h = loaded.hand
    assert h.palm in out
    for finger in h.fingers:
        assert finger.tip in out
    for joint in h.joint_names:
        assert joint in out
    if loaded.case.dependent:
        assert "coupled" in out


# --------------------------------------------------------------------------------------------
# Refusals
# --------------------------------------------------------------------------------------------


def test_connect_equality_closes_a_loop_that_the_loader_solves() -> None:
    # Two fingers whose tips a connect equality joins: one loop of three hinges, two effective
    # constraints in the plane: one coordinate. From the connected link up, a_dip is solved
    # first; a_flex moves the connected point as a_dip does where finger a is straight (at
    # qpos0), so b_flex is the second; at every a_flex MuJoCo's own kinematics puts the
    # connect's two points together.
    looped = hand.load(DATA / "connect.xml")
    assert looped.joint_names == ["a_flex"]
    assert looped.joints.loops[0].dependent == ("a_dip", "b_flex")
    model = mujoco.MjModel.from_xml_path(str(DATA / "connect.xml"))
    data = mujoco.MjData(model)
    eq = model.equality("loop")
    for value in (0.0, 0.1, 0.3):
        for name, angle in looped.file_positions(np.array([value])).items():
            data.qpos[model.joint(name).qposadr[0]] = angle
        mujoco.mj_kinematics(model, data)
        ends = [
            data.xmat[int(b)].reshape(3, 3) @ eq.data[k : k + 3] + data.xpos[int(b)]
            for b, k in ((eq.obj1id[0], 0), (eq.obj2id[0], 3))
        ]
        np.testing.assert_allclose(ends[0], ends[1], atol=1e-9)


def test_weld_equality_on_the_hand_is_refused_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "weld.xml"
    path.write_text(
        (DATA / "connect.xml")
        .read_text()
        .replace(
            '<connect name="loop" body1="a_dist" body2="b_prox" anchor="0 0 0.03"/>',
            '<weld name="glue" body1="a_dist" body2="b_prox"/>',
        )
    )
    with pytest.raises(InputError, match="glue") as caught:
        hand.load(path)
    assert "\n" not in str(caught.value)
    assert main(["hand", str(path)]) == 2


def test_ball_joint_below_the_palm_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "ball.xml"
    text = (DATA / "arch.xml").read_text()
    ball = text.replace(
        '<joint name="ring_dip" axis="0 1 0" range="0 1.3"/>',
        '<joint name="ring_ball" type="ball"/>',
    )
    assert ball != text
    path.write_text(ball)
    with pytest.raises(InputError, match="ring_ball"):
        hand.load(path)


def test_unknown_tip_is_refused_naming_it() -> None:
    with pytest.raises(InputError, match="nope"):
        hand.load(DATA / "arch.xml", tips=["index_tip", "nope"])


def test_unknown_palm_is_refused() -> None:
    with pytest.raises(InputError, match="nope"):
        hand.load(DATA / "arch.xml", palm="nope")


@pytest.mark.skipif(SHADOW_REACH is None, reason="gymnasium-robotics missing")
@pytest.mark.parametrize("joint", ["robot0:FFJ3", "FFJ3"], ids=["finger_joint", "no_such_joint"])
def test_base_joints_must_be_base_joints(joint: str) -> None:
    with pytest.raises(InputError, match=re.escape(joint)):
        hand.load(SHADOW_REACH, base_joints={joint: 0.1})


@pytest.mark.parametrize("name", ["coupled.xml", "arch.xml", "chained.xml"])
def test_inverse_kinematics_reaches_through_shared_and_coupled_joints(name: str) -> None:
    """Fingers linked by a shared or coupled joint are solved together, within the limits."""
    h = hand.load(DATA / name)
    lower, upper = h.joint_limits.T
    theta = 0.8 * np.random.default_rng(1).uniform(np.maximum(lower, -1), np.minimum(upper, 1))
    targets = h.fingertip_poses(theta)[:, :3, 3]
    result = h.inverse_kinematics(targets)
    assert result.success
    np.testing.assert_allclose(h.fingertip_poses(result.theta)[:, :3, 3], targets, atol=1e-8)
    assert np.all((result.theta >= lower) & (result.theta <= upper))


@pytest.mark.parametrize("name", case_params(["shadow_reach", "allegro_urdf"]))
def test_cli_hand_with_an_object_spec_on_a_real_hand(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    """The contact frames of at_fingertips, written as an object spec, give the same report."""
    import yaml

    from graspkit.cli import main

    loaded = load_case(name)
    h = loaded.hand
    theta = h.neutral_theta()
    hg = gk.HandGrasp.at_fingertips(h, theta, gk.HardFinger(0.6))
    spec = {
        "pose": hg.object_pose.tolist(),
        "contacts": [c.tolist() for c in hg.contacts],
        "model": "hard",
        "mu": 0.6,
        "external_wrench": [0, 0, -1.0, 0, 0, 0],
    }
    path = tmp_path / "object.yaml"
    path.write_text(yaml.safe_dump(spec))
    status = main(["hand", str(loaded.case.path), "--object", str(path)])
    out = capsys.readouterr().out
    assert status == 0, out
    rows, cols = hg.J_h.shape
    assert f"J_h {rows} x {cols}, rank {hg.jacobian_rank}" in out
    assert f"{gk.quality.singularity_distance(hg):.6g}" in out
    assert "manipulable: yes" in out and "joint torques" in out
