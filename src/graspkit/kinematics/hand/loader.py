"""Hands from URDF or MJCF files, through MuJoCo's own parser and compiler (``mujoco.MjSpec``).

What a real model file holds and how it becomes a :class:`Hand` (docs/conventions.md §11):

- **Frames**: the file is compiled without fusing static bodies (MuJoCo's ``fusestatic``,
  on by default for URDF, is turned off; :func:`model_spec`), so every link stays a body: a
  URDF's fixed ``*_tip`` link (how Allegro, LEAP and most URDF hands mark fingertips) and its
  fixed root link keep their names and poses.
- **Tips**: by default the sites whose names contain ``tip`` (one per body; sites that a sensor
  reads, such as touch pads, are skipped), else every leaf body that ends a chain holding at
  least one hinge or slide joint (for a URDF, the leaf link the file defines, fixed tip links
  included) and that no connect equality holds (a linkage's coupler ends no finger). ``tips=``
  names sites or bodies instead.
- **Palm**: by default the deepest body that is an ancestor of every tip (a URDF's root link;
  ``"world"`` when the fingers hang from the world itself); for a single finger, the last body
  above its first hinge or slide joint.
- **Base joints**: the joints of the palm and of the bodies above it (a floating hand's free
  joint, wrist or arm joints) are not finger joints. They are held at their reference values
  (``qpos0``, or ``base_joints=``) and give the palm's pose ``h.base``.
- **Fingers**: one per tip, the hinge and slide joints from the palm down to the tip's body; a
  joint on the way to several tips is shared. Bodies not below the palm (tables, objects,
  trackers) are ignored. Twists and fingertip frames are read at joint values 0.
- **Couplings**: MuJoCo joint equalities (``<equality><joint>``, also what MuJoCo makes of a
  URDF ``<mimic>``) make a joint a polynomial of another
  (:class:`~graspkit.kinematics.hand.joints.Coupling`).
- **Closed linkages**: a connect equality between two links below the palm (a four-bar finger,
  a parallel gripper's linkage) closes a loop: the joints on the two paths from the palm to
  its two points (those on only one of them) must keep the points together
  (:class:`~graspkit.kinematics.hand.joints.LoopClosure`). As many of them as the constraint's
  rank (at ``qpos0``) become dependent: joints that no actuator drives and no joint equality
  couples, those no finger's chain holds first (a four-bar's coupler), then chain joints from
  the connected link up; the others stay the hand's coordinates (the driven crank). Weld
  equalities on a finger link, and
  tendon equalities (a coupling through a tendon's length), are refused; equalities elsewhere
  (holding an object or the palm) are ignored.
- **Mass and inertia** never matter for kinematics: the compiler balances inertias and bounds
  masses, so kinematics-only URDFs (no ``<inertial>``) load. Mesh paths are MuJoCo's, relative
  to the file.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from graspkit.errors import InputError
from graspkit.geometry.spatial import inverse_transform, pose
from graspkit.kinematics._mujoco_warnings import caught_warnings
from graspkit.kinematics.hand.finger import Finger
from graspkit.kinematics.hand.hand import Hand
from graspkit.kinematics.hand.joints import Coupling, LoopClosure
from graspkit.tolerances import LOOP_QPOS0_ATOL, LOOP_RANK_ATOL
from graspkit.validation import check_finite_array

FREE, BALL, SLIDE, HINGE = 0, 1, 2, 3
"""MuJoCo's joint types (``mujoco.mjtJoint``)."""

CONNECT, WELD, JOINT, TENDON = 0, 1, 2, 3
"""MuJoCo's equality types (``mujoco.mjtEq``)."""

BOUND_MASS = 1e-6
"""Least body mass (kg) the compiler gives links without inertia; kinematics never reads it."""

BOUND_INERTIA = 1e-10
"""Least principal inertia (kg m²) the compiler gives links without inertia."""


def load(
    path: str | Path,
    palm: str | None = None,
    tips: list[str] | None = None,
    base_joints: dict[str, float] | None = None,
) -> Hand:
    """Load a hand from a ``.urdf`` or ``.xml`` (MJCF, scene files included).

    Parameters
    ----------
    path : str or Path
        The model file.
    palm : str, optional
        The palm body; by default the deepest common ancestor of the tips (module docstring).
    tips : list of str, optional
        Site or body names, one per finger; by default found as the module docstring says.
    base_joints : dict of str to float, optional
        Values of joints above the palm (default: their ``qpos0``).

    Returns
    -------
    Hand
        One finger per tip; its independent joints are the hand's coordinates.

    Raises
    ------
    InputError
        If the file cannot be read or compiled, a name given does not exist or is not where it
        must be, no finger is found, a ball or free joint lies below the palm, or a connect,
        weld or tendon equality touches the hand. The message names the file and the culprit.

    """
    import mujoco

    if not isinstance(path, str | os.PathLike):
        raise InputError(f"path must be a model file's path (str or Path), got {path!r}")
    if palm is not None and not isinstance(palm, str):
        raise InputError(f"palm must be a body name (str), got {palm!r}")
    if tips is not None and (isinstance(tips, str) or not all(isinstance(t, str) for t in tips)):
        raise InputError(f"tips must be a list of site or body names, got {tips!r}")
    if base_joints is not None and not isinstance(base_joints, Mapping):
        raise InputError(
            f"base_joints must be a mapping of joint name to value, got {base_joints!r}"
        )
    file = Path(path)
    if not file.is_file():
        raise InputError(f"{file}: no such model file")
    if file.suffix.lower() == ".urdf":
        _check_urdf_mimics(file)
    try:
        with caught_warnings(mujoco) as said:
            model = model_spec(file).compile()
    except ValueError as exc:
        raise InputError(f"{file}: cannot load model: {str(exc).splitlines()[0]}") from exc
    for message in dict.fromkeys(said):  # each once, in order
        warnings.warn(f"{file}: MuJoCo: {message}", UserWarning, stacklevel=2)
    return _Reader(mujoco, model, file).hand(palm, tips, base_joints)


def _check_urdf_mimics(file: Path) -> None:
    """Refuse a URDF ``<mimic joint="...">`` naming a joint the file does not define.

    MuJoCo's URDF reader drops such a coupling silently, and the hand would move the joint
    freely ("Couplings: none").
    """
    import xml.etree.ElementTree as ElementTree

    try:
        root = ElementTree.parse(file).getroot()
    except ElementTree.ParseError:
        return  # MuJoCo's compiler names the parse error
    joints = {joint.get("name") for joint in root.iter("joint")}
    for joint in root.iter("joint"):
        for mimic in joint.iter("mimic"):
            target = mimic.get("joint")
            if target not in joints:
                raise InputError(
                    f"{file}: joint {joint.get('name')!r} mimics joint {target!r}, which the "
                    "file does not define"
                )


def model_spec(path: str | Path) -> Any:
    """The file's :class:`mujoco.MjSpec` with the compiler options every graspkit model uses.

    Static bodies are not fused (fixed links stay bodies, so their names and frames survive)
    and inertias are balanced and bounded (:data:`BOUND_MASS`, :data:`BOUND_INERTIA`), so
    kinematics-only files compile (module docstring). :func:`load` and the scenes built on a
    loaded hand compile this same spec, so a hand's tip and palm names are bodies of both.

    Parameters
    ----------
    path : str or Path
        A ``.urdf`` or MJCF ``.xml`` file.

    Returns
    -------
    mujoco.MjSpec
        Not compiled.

    Raises
    ------
    ValueError
        MuJoCo's, if the file cannot be parsed.

    """
    import mujoco

    spec = mujoco.MjSpec.from_file(str(path))
    spec.compiler.fusestatic = False
    spec.compiler.balanceinertia = True
    spec.compiler.boundmass = BOUND_MASS
    spec.compiler.boundinertia = BOUND_INERTIA
    return spec


class _Reader:
    """Reads one compiled MuJoCo model into a :class:`Hand`."""

    def __init__(self, mujoco, model, file: Path) -> None:
        self.mj, self.model, self.file = mujoco, model, file
        self.parent = np.asarray(model.body_parentid)

    def name(self, kind: str, index: int) -> str:
        """The name of a body, site, joint or equality, or ``"<kind> <index>"`` if it has none."""
        objects = {
            "body": self.mj.mjtObj.mjOBJ_BODY,
            "site": self.mj.mjtObj.mjOBJ_SITE,
            "joint": self.mj.mjtObj.mjOBJ_JOINT,
            "equality": self.mj.mjtObj.mjOBJ_EQUALITY,
        }[kind]
        return self.mj.mj_id2name(self.model, objects, index) or f"{kind} {index}"

    def lookup(self, kind, name: str) -> int:
        objects = {"body": self.mj.mjtObj.mjOBJ_BODY, "site": self.mj.mjtObj.mjOBJ_SITE}
        return self.mj.mj_name2id(self.model, objects[kind], name)

    def ancestors(self, body: int) -> list[int]:
        """``body``, its parent, …, the world (0)."""
        chain = [body]
        while chain[-1] != 0:
            chain.append(int(self.parent[chain[-1]]))
        return chain

    def joints_of(self, body: int) -> range:
        start = int(self.model.body_jntadr[body])
        return range(start, start + int(self.model.body_jntnum[body])) if start >= 0 else range(0)

    def moving(self, body: int, below: int) -> bool:
        """Whether a hinge or slide joint lies on the path from ``below`` (exclusive) to body."""
        for link in self.ancestors(body):
            if link == below:
                return False
            if any(self.model.jnt_type[j] in (HINGE, SLIDE) for j in self.joints_of(link)):
                return True
        return False

    # -- tips and palm -----------------------------------------------------------------------

    def sensor_sites(self) -> set[int]:
        site = self.mj.mjtObj.mjOBJ_SITE
        return {
            int(self.model.sensor_objid[s])
            for s in range(self.model.nsensor)
            if self.model.sensor_objtype[s] == site
        }

    def default_tips(self, palm: int | None) -> list[tuple[str, int, bool]]:
        """``(name, body, is_site)`` of the default tips, below ``palm`` when it is given."""
        within = (
            (lambda b: palm in self.ancestors(b)[1:]) if palm is not None else (lambda b: True)
        )
        skipped, found, bodies = self.sensor_sites(), [], set()
        for site in range(self.model.nsite):
            name, body = self.name("site", site), int(self.model.site_bodyid[site])
            if "tip" in name and site not in skipped and body not in bodies and within(body):
                found.append((name, body, True))
                bodies.add(body)
        if found:
            return found
        children = set(self.parent[1:].tolist())
        linkage = {  # a linkage's link that a connect equality holds ends no finger
            self.equality_body(eq, int(index))
            for eq in range(self.model.neq)
            if self.model.eq_active0[eq] and int(self.model.eq_type[eq]) == CONNECT
            for index in (self.model.eq_obj1id[eq], self.model.eq_obj2id[eq])
        }
        return [
            (self.name("body", body), body, False)
            for body in range(1, self.model.nbody)
            if body not in children
            and body not in linkage
            and within(body)
            and self.moving(body, palm or 0)
        ]

    def named_tips(self, names: list[str]) -> list[tuple[str, int, bool]]:
        if not names:
            raise InputError(f"{self.file}: tips: give at least one site or body name")
        repeated = sorted({n for n in names if list(names).count(n) > 1})
        if repeated:
            raise InputError(f"{self.file}: tips: {', '.join(map(repr, repeated))} named twice")
        out = []
        for name in names:
            site = self.lookup("site", name)
            if site >= 0:
                out.append((name, int(self.model.site_bodyid[site]), True))
                continue
            body = self.lookup("body", name)
            if body < 0:
                raise InputError(f"{self.file}: tips: no site or body named {name!r}")
            out.append((name, body, False))
        return out

    def common_palm(self, tip_bodies: list[int]) -> int:
        """The deepest common ancestor of the tips (module docstring)."""
        paths = [self.ancestors(b)[::-1] for b in tip_bodies]  # world first
        palm = 0
        for level in zip(*paths, strict=False):
            if len(set(level)) != 1:
                break
            palm = level[0]
        if palm in tip_bodies:  # one finger: the palm is the last body above its first joint
            for body in paths[0]:
                if any(self.model.jnt_type[j] in (HINGE, SLIDE) for j in self.joints_of(body)):
                    break
                palm = body
        return palm

    # -- the hand ----------------------------------------------------------------------------

    def hand(
        self, palm_name: str | None, tip_names: list[str] | None, base_values: dict | None
    ) -> Hand:
        palm = None
        if palm_name is not None:
            palm = 0 if palm_name == "world" else self.lookup("body", palm_name)
            if palm < 0:
                raise InputError(f"{self.file}: palm: no body named {palm_name!r}")
        tips = self.default_tips(palm) if tip_names is None else self.named_tips(tip_names)
        if not tips:
            raise InputError(
                f"{self.file}: no fingertip found (no site named '*tip*', no leaf body below "
                "a hinge or slide joint); name them with tips=[...]"
            )
        if palm is None:
            palm = self.common_palm([body for _, body, _ in tips])
        for name, body, _ in tips:
            if palm not in self.ancestors(body)[1:]:
                raise InputError(
                    f"{self.file}: tip {name!r} is not below the palm {self.name('body', palm)!r}"
                )
        base_joints = self.base_joints(palm, base_values)
        qpos = self.model.qpos0.copy()
        for joint, value in base_joints.items():
            qpos[self.model.jnt_qposadr[joint]] = value
        chains = [self.chain(palm, body, name) for name, body, _ in tips]
        connects = self.connects(palm)
        sides = [[self.chain(palm, body, label) for body, _ in ends] for label, ends in connects]
        moved = {j for chain in chains for j in chain} | {
            j for pair in sides for chain in pair for j in chain
        }
        for joint in moved:
            qpos[self.model.jnt_qposadr[joint]] = 0.0  # twists and tips are read at 0
        data = self.mj.MjData(self.model)
        data.qpos[:] = qpos
        self.mj.mj_kinematics(self.model, data)
        palm_pose = pose(data.xmat[palm].reshape(3, 3), data.xpos[palm])
        to_palm = inverse_transform(palm_pose)
        fingers = [
            self.finger(data, to_palm, chain, tip) for chain, tip in zip(chains, tips, strict=True)
        ]
        finger_joints = {self.name("joint", j) for chain in chains for j in chain}
        loops = [
            self.loop(data, to_palm, label, ends, pair, finger_joints)
            for (label, ends), pair in zip(connects, sides, strict=True)
        ]
        finger_joints |= {name for loop in loops for name in loop.joints}
        return Hand(
            fingers,
            base=palm_pose,
            couplings=self.couplings(
                palm, [body for _, body, _ in tips], finger_joints, base_joints
            ),
            palm=self.name("body", palm) if palm else "world",
            base_joints={self.name("joint", j): float(v) for j, v in base_joints.items()},
            source=self.file,
            loops=loops,
        )

    def base_joints(self, palm: int, values: dict | None) -> dict[int, float]:
        """The joints of the palm and above, at ``qpos0`` or at the given values."""
        joints = [j for body in self.ancestors(palm) for j in self.joints_of(body)]
        named = {self.name("joint", j): j for j in joints}
        out = {}
        for joint in joints:
            if self.model.jnt_type[joint] in (FREE, BALL):
                continue  # held at qpos0: a free or ball joint takes no single value
            out[joint] = float(self.model.qpos0[self.model.jnt_qposadr[joint]])
        for name, value in (values or {}).items():
            if name not in named or named[name] not in out:
                raise InputError(
                    f"{self.file}: base_joints: {name!r} is not a hinge or slide joint above the "
                    f"palm (those are: {', '.join(self.name('joint', j) for j in out) or 'none'})"
                )
            try:
                number = check_finite_array(value, f"base_joints[{name!r}]")
            except InputError as exc:
                raise InputError(f"{self.file}: {exc}") from exc
            if number.ndim:
                raise InputError(f"{self.file}: base_joints[{name!r}] must be one number")
            number = float(number)
            out[named[name]] = number
        return out

    def chain(self, palm: int, tip_body: int, tip: str) -> list[int]:
        """The joints from the palm (exclusive) down to ``tip_body``, palm first."""
        links = self.ancestors(tip_body)
        links = links[: links.index(palm)][::-1]
        joints = [j for link in links for j in self.joints_of(link)]
        for joint in joints:
            kind = int(self.model.jnt_type[joint])
            if kind not in (HINGE, SLIDE):
                what = {FREE: "a free joint", BALL: "a ball joint"}[kind]
                raise InputError(
                    f"{self.file}: joint {self.name('joint', joint)!r} below the palm (finger "
                    f"{tip!r}) is {what}; fingers need hinge and slide joints"
                )
        if not joints:
            raise InputError(f"{self.file}: tip {tip!r} has no joint between it and the palm")
        return joints

    def finger(self, data, to_palm, chain: list[int], tip: tuple[str, int, bool]) -> Finger:
        twists, limits = self.twists(data, to_palm, chain)
        name, body, is_site = tip
        if is_site:
            site = self.lookup("site", name)
            frame = pose(data.site_xmat[site].reshape(3, 3), data.site_xpos[site])
        else:
            frame = pose(data.xmat[body].reshape(3, 3), data.xpos[body])
        return Finger(
            twists,
            to_palm @ frame,
            joint_limits=limits,
            name=self.name("body", body),
            joint_names=[self.name("joint", j) for j in chain],
            tip=name,
        )

    def twists(self, data, to_palm, chain: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """The chain's joint twists in palm coordinates (read at 0) and their ranges."""
        twists, limits = [], []
        for joint in chain:
            axis = to_palm[:3, :3] @ data.xaxis[joint]
            if self.model.jnt_type[joint] == HINGE:
                anchor = to_palm[:3, :3] @ data.xanchor[joint] + to_palm[:3, 3]
                twists.append(np.r_[-np.cross(axis, anchor), axis])
            else:
                twists.append(np.r_[axis, 0.0, 0.0, 0.0])
            low, high = (float(v) for v in self.model.jnt_range[joint])
            if low > high:  # MuJoCo leaves such a joint unlimited without a word
                raise InputError(
                    f"{self.file}: joint {self.name('joint', joint)!r} has the inverted range "
                    f"{low:g} to {high:g} (lower above upper); write it as '{high:g} {low:g}'"
                )
            bounded = bool(self.model.jnt_limited[joint])
            limits.append([low, high] if bounded else [-np.inf, np.inf])
        return np.array(twists).reshape(-1, 6), np.array(limits, dtype=float).reshape(-1, 2)

    # -- closed linkages ---------------------------------------------------------------------

    def connects(self, palm: int) -> list[tuple[str, list]]:
        """The active connect equalities between two bodies below the palm.

        Each as ``(name, [(body1, point1), (body2, point2)])``, the points in their bodies'
        frames (MuJoCo's ``eq_data``: the anchor on body 1, and where it sits on body 2 at
        ``qpos0``; a site's own position for a connect between sites).
        """
        below = {b for b in range(1, self.model.nbody) if palm in self.ancestors(b)[1:]}
        out = []
        for eq in range(self.model.neq):
            if not self.model.eq_active0[eq] or int(self.model.eq_type[eq]) != CONNECT:
                continue
            ends = []
            for k, index in enumerate((self.model.eq_obj1id[eq], self.model.eq_obj2id[eq])):
                body = self.equality_body(eq, int(index))
                if int(self.model.eq_objtype[eq]) == self.mj.mjtObj.mjOBJ_SITE:
                    point = np.array(self.model.site_pos[int(index)], dtype=float)
                else:
                    point = np.array(self.model.eq_data[eq][3 * k : 3 * k + 3], dtype=float)
                ends.append((body, point))
            if all(body in below for body, _ in ends):
                out.append((self.name("equality", eq), ends))
        return out

    def actuated(self) -> set[int]:
        """The joints an actuator drives, directly or through a fixed tendon."""
        out = set()
        for actuator in range(self.model.nu):
            kind, target = (
                int(self.model.actuator_trntype[actuator]),
                int(self.model.actuator_trnid[actuator, 0]),
            )
            if kind == self.mj.mjtTrn.mjTRN_JOINT:
                out.add(target)
            elif kind == self.mj.mjtTrn.mjTRN_TENDON:
                start, count = self.model.tendon_adr[target], self.model.tendon_num[target]
                for wrap in range(start, start + count):
                    if self.model.wrap_type[wrap] == self.mj.mjtWrap.mjWRAP_JOINT:
                        out.add(int(self.model.wrap_objid[wrap]))
        return out

    def coupled(self) -> set[int]:
        """The joints a joint equality makes follow another (its first joint)."""
        return {
            int(self.model.eq_obj1id[eq])
            for eq in range(self.model.neq)
            if self.model.eq_active0[eq] and int(self.model.eq_type[eq]) == JOINT
        }

    def loop(
        self, data, to_palm, label: str, ends: list, pair: list, finger_joints: set[str]
    ) -> LoopClosure:
        """The loop a connect equality closes (module docstring)."""
        sides = []
        for (body, point), chain in zip(ends, pair, strict=True):
            twists, limits = self.twists(data, to_palm, chain)
            world = data.xmat[body].reshape(3, 3) @ point + data.xpos[body]
            frame = to_palm @ pose(np.eye(3), world)
            names = [self.name("joint", j) for j in chain]
            sides.append(Finger(twists, frame, joint_limits=limits, joint_names=names))
        shared = set(pair[0]) & set(pair[1])
        actuated, on_chains = self.actuated() | self.coupled(), finger_joints
        candidates = []
        for chain in pair:  # off the fingers' chains first, then from the connected link up
            candidates += [j for j in reversed(chain) if j not in shared and j not in actuated]
        candidates.sort(key=lambda j: self.name("joint", j) in on_chains)
        loop = LoopClosure(label, (sides[0], sides[1]), (), ())
        joints = loop.joints
        index = {name: k for k, name in enumerate(joints)}
        qpos0 = np.array(
            [[self.model.qpos0[self.model.jnt_qposadr[self.joint_id(n)]] for n in joints]]
        )
        gap, slope = loop._gap(qpos0, index)
        if np.linalg.norm(gap) > LOOP_QPOS0_ATOL:
            raise InputError(
                f"{self.file}: connect equality {label!r} is not closed at qpos0 (its points are "
                f"{np.linalg.norm(gap):.3g} m apart); graspkit solves the loop from there"
            )
        rank = np.linalg.matrix_rank(slope[0], tol=LOOP_RANK_ATOL)
        chosen: list[int] = []
        for joint in candidates:
            trial = [*chosen, joint]
            columns = [index[self.name("joint", j)] for j in trial]
            if np.linalg.matrix_rank(slope[0][:, columns], tol=LOOP_RANK_ATOL) == len(trial):
                chosen = trial
            if len(chosen) == rank:
                break
        if len(chosen) < rank:
            raise InputError(
                f"{self.file}: connect equality {label!r}: the loop's joints that no actuator "
                "drives and no joint equality couples cannot close it (graspkit solves for "
                "those only)"
            )
        ranges = {
            self.name("joint", j): tuple(float(v) for v in limit)
            for chain, side in zip(pair, sides, strict=True)
            for j, limit in zip(chain, side.joint_limits, strict=True)
        }
        return LoopClosure(
            label,
            (sides[0], sides[1]),
            tuple(self.name("joint", j) for j in chosen),
            tuple(float(qpos0[0, index[self.name("joint", j)]]) for j in chosen),
            ranges,
        )

    def joint_id(self, name: str) -> int:
        return self.mj.mj_name2id(self.model, self.mj.mjtObj.mjOBJ_JOINT, name)

    def couplings(
        self, palm: int, tip_bodies: list[int], finger_joints: set[str], base_joints: dict
    ) -> list[Coupling]:
        """The joint equalities among finger joints; loops through a finger link refused."""
        chains = {
            b for tip in tip_bodies for b in self.ancestors(tip)[: self.ancestors(tip).index(palm)]
        }
        links = {b for b in range(self.model.nbody) if chains & set(self.ancestors(b))}
        out = []
        for eq in range(self.model.neq):
            if not self.model.eq_active0[eq]:
                continue
            kind = int(self.model.eq_type[eq])
            first, second = int(self.model.eq_obj1id[eq]), int(self.model.eq_obj2id[eq])
            label = self.name("equality", eq)
            if kind == WELD:
                bodies = {self.equality_body(eq, first), self.equality_body(eq, second)}
                if bodies & links:  # a finger link: the loop runs through the fingers
                    raise InputError(
                        f"{self.file}: weld equality {label!r} closes a kinematic loop through "
                        "the hand; graspkit solves connect loops only (remove the weld or load "
                        "the open chain)"
                    )
            elif kind == TENDON:
                raise InputError(
                    f"{self.file}: tendon equality {label!r} couples joints through a tendon, "
                    "which graspkit does not model; only joint equalities are read"
                )
            elif kind == JOINT:
                coupling = self.joint_coupling(eq, first, second, finger_joints, base_joints)
                if coupling is not None:
                    out.append(coupling)
        return out

    def equality_body(self, eq: int, index: int) -> int:
        site = self.mj.mjtObj.mjOBJ_SITE
        if index < 0:
            return 0  # the world
        if int(self.model.eq_objtype[eq]) == site:
            return int(self.model.site_bodyid[index])
        return index

    def joint_coupling(
        self, eq: int, first: int, second: int, finger_joints: set, base_joints: dict
    ) -> Coupling | None:
        name = self.name("joint", first)
        if name not in finger_joints:
            if second >= 0 and self.name("joint", second) in finger_joints:
                raise InputError(
                    f"{self.file}: joint equality {self.name('equality', eq)!r} makes "
                    f"{name!r}, which is not a finger joint, follow the finger joint "
                    f"{self.name('joint', second)!r}"
                )
            return None
        coefficients = tuple(float(c) for c in self.model.eq_data[eq][:5])
        reference = float(self.model.qpos0[self.model.jnt_qposadr[first]])
        if second < 0:
            return Coupling(name, None, coefficients, reference)
        source_reference = float(self.model.qpos0[self.model.jnt_qposadr[second]])
        source = self.name("joint", second)
        if source not in finger_joints:  # follows a base joint, held fixed: a constant
            value = Coupling(name, source, coefficients, reference, source_reference).value(
                base_joints.get(second, source_reference)
            )
            return Coupling(name, None, (float(value) - reference,), reference)
        return Coupling(name, source, coefficients, reference, source_reference)
