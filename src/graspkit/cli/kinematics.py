"""``graspkit roll`` and ``graspkit hand``: contact and hand kinematics."""

from __future__ import annotations

import argparse
import json

from graspkit.cli.common import numbers, plot
from graspkit.errors import InputError


def roll(args: argparse.Namespace) -> int:
    """``graspkit roll SPEC``: integrate a roll spec, report it, write or plot it."""
    from graspkit.io.roll_spec import build_surface, initial_state, load_roll_spec
    from graspkit.io.trajectory import trajectory_json, trajectory_summary, write_trajectory
    from graspkit.kinematics.rolling import integrate_piecewise

    spec = load_roll_spec(args.spec)
    segments = [(segment.duration, segment.v, segment.omega) for segment in spec.inputs]
    trajectory = integrate_piecewise(
        build_surface(spec.finger),
        build_surface(spec.object),
        initial_state(spec),
        segments,
        samples=spec.samples,
    )
    if args.out:
        write_trajectory(trajectory, args.out, spec.name)
    if args.plot:
        plot(args.plot, "rolling", trajectory)
    if args.json:
        print(json.dumps(trajectory_json(trajectory, spec.name)))
    else:
        print(trajectory_summary(trajectory, spec.name))
    return 0


def hand(args: argparse.Namespace) -> int:
    """``graspkit hand MODEL``: a hand posture's J_h, manipulability, forces, torques."""
    import numpy as np

    from graspkit.io.report import hand_report
    from graspkit.kinematics import hand as hands
    from graspkit.kinematics.handgrasp import HandGrasp
    from graspkit.statics.contact import Frictionless, HardFinger, SoftFinger

    if args.list:
        print("\n".join(hands.models.names()))
        return 0
    if not args.model:
        raise InputError("model: give a shipped model name (see --list) or a model file")
    loaded = (
        hands.models.load(args.model)
        if args.model in hands.models.names()
        else hands.load(args.model)
    )
    if args.theta is None:
        theta = np.concatenate(
            [
                np.zeros(f.num_joints) if f.joint_limits is None else f.joint_limits.mean(axis=1)
                for f in loaded.fingers
            ]
        )
    else:
        theta = np.array(numbers(args.theta, "--theta"))
    model = {
        "hard": lambda: HardFinger(args.mu),
        "soft": lambda: SoftFinger(args.mu, args.gamma),
        "frictionless": Frictionless,
    }[args.contact]()
    wrench = None if args.wrench is None else numbers(args.wrench, "--wrench")
    if args.object:
        from graspkit.io.hand_spec import load_hand_object

        spec = load_hand_object(args.object)
        grasp = HandGrasp(loaded, theta, spec.contacts, spec.pose, spec.contact_model())
        wrench = spec.external_wrench if wrench is None else wrench
    else:
        grasp = HandGrasp.at_fingertips(loaded, theta, model)
    held = None if wrench is None else grasp.hold(wrench)
    report = hand_report(args.model, grasp, held)
    if args.plot:
        plot(args.plot, "hand", grasp)
    print(json.dumps(report, indent=2) if args.json else report["text"])
    return 0
