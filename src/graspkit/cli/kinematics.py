"""``graspkit roll`` and ``graspkit hand``: contact and hand kinematics."""

from __future__ import annotations

import argparse
import json

from graspkit.cli.common import blame, check_plot, numbers, plot, warn_not_computable
from graspkit.errors import InputError, SpecError


def roll(args: argparse.Namespace) -> int:
    """``graspkit roll SPEC``: integrate a roll spec, report it, write or plot it.

    Parameters
    ----------
    args : argparse.Namespace
        ``spec``, ``out``, ``plot``, ``json``.

    Returns
    -------
    int
        0, or 1 when the contact residuals are not computable.

    """
    from graspkit.io.format import is_computable
    from graspkit.io.roll_spec import build_motion, load_roll_spec
    from graspkit.io.tables import check_output
    from graspkit.io.trajectory import trajectory_json, trajectory_summary, write_trajectory
    from graspkit.kinematics.rolling import integrate_piecewise

    if args.out:
        check_output(args.out)
    check_plot(args.plot)
    spec = load_roll_spec(args.spec)
    finger, obj, st0, segments = build_motion(spec)
    try:
        trajectory = integrate_piecewise(finger, obj, st0, segments, samples=spec.samples)
    except InputError as exc:
        raise SpecError(f"{spec.source}: inputs: {exc}") from exc
    if args.out:
        write_trajectory(trajectory, args.out, spec.name)
    if args.plot:
        plot(args.plot, "rolling", trajectory)
    if args.json:
        print(json.dumps(trajectory_json(trajectory, spec.name), allow_nan=False))
    else:
        print(trajectory_summary(trajectory, spec.name))
    residuals = trajectory.residuals()
    bad = sum(not is_computable(value) for value in residuals.values())
    return warn_not_computable(bad, len(residuals), "contact residuals")


def hand(args: argparse.Namespace) -> int:
    """``graspkit hand MODEL``: a hand posture's J_h, manipulability, forces, torques.

    With ``--list`` the shipped models; with ``--list-joints`` the hand's structure (palm,
    base joints, fingers, tips, joints, limits, couplings).

    Parameters
    ----------
    args : argparse.Namespace
        ``model``, ``list``, ``list_joints``, ``palm``, ``theta``, ``contact``, ``mu``,
        ``gamma``, ``wrench``, ``object``, ``plot``, ``json``.

    Returns
    -------
    int
        0.

    Raises
    ------
    InputError
        For a model that is neither a shipped name nor a loadable file, joint values outside
        the model's limits (naming the joint), a wrench that is not six numbers, an invalid
        object spec (naming the file and the field), or ``--list-joints`` with options of a
        posture.

    """
    import numpy as np

    from graspkit.io.report import hand_report, hand_structure_json, hand_structure_text
    from graspkit.kinematics import hand as hands
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.contact import contact_model

    if args.list:
        print("\n".join(hands.models.names()))
        return 0
    if not args.model:
        raise InputError("model: give a shipped model name (see --list) or a model file")
    if args.list_joints:
        given = [f"--{o}" for o in ("theta", "wrench", "object", "plot") if getattr(args, o)]
        if given:
            raise InputError(f"--list-joints lists the model only; drop {', '.join(given)}")
    check_plot(args.plot)
    loaded = _load_hand(hands, args.model, args.palm)
    if args.list_joints:
        if args.json:
            print(json.dumps(hand_structure_json(args.model, loaded), indent=2, allow_nan=False))
        else:
            print(hand_structure_text(args.model, loaded))
        return 0
    if args.theta is None:
        theta = loaded.neutral_theta()
    else:
        theta = loaded.check_joint_limits(np.array(numbers(args.theta, "--theta")), "--theta")
    wrench = None if args.wrench is None else numbers(args.wrench, "--wrench", 6)
    source = None
    if args.object:
        from graspkit.io.hand_spec import load_hand_object

        spec = load_hand_object(args.object)
        spec.check_fingers(len(loaded.fingers))
        source = spec.source
        with blame(source):
            grasp = HandGrasp(loaded, theta, spec.contacts, spec.pose, spec.contact_model())
        wrench = spec.external_wrench if wrench is None else wrench
    else:
        model = contact_model(args.contact, args.mu, args.gamma, where="--contact")
        grasp = HandGrasp.at_fingertips(loaded, theta, model)
    with blame(source if args.wrench is None else None):
        held = None if wrench is None else grasp.hold(wrench)
    report = hand_report(args.model, grasp, held)
    if args.plot:
        plot(args.plot, "hand", grasp)
    print(json.dumps(report, indent=2, allow_nan=False) if args.json else report["text"])
    return 0


def _load_hand(hands, model: str, palm: str | None):
    """A shipped model by name, else the file ``model`` (with ``palm`` when given)."""
    if model in hands.models.names():
        if palm is not None:
            raise InputError(f"--palm: {model!r} is a shipped model; --palm is for model files")
        return hands.models.load(model)
    if palm is None:
        return hands.load(model)
    return hands.load(model, palm=palm)
