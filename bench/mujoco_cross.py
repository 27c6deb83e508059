#!/usr/bin/env python3
"""The second physics engine as a standing check: CoSMO Lab's robots and gaits in MuJoCo.

Run on demand (not in CI):  bash bench/mujoco.sh [ARGS]   (a venv with PyPI's mujoco, a release build, this)
                     or:    python3 bench/mujoco_cross.py [--cosmo target/release/cosmo] [ARGS]

Every MuJoCo model is `cosmo export ROBOT --mjcf` (the same bodies of merged docked halves, boxes,
masses, hinges and contact exclusions as the simulator, its servo gains and torque limit, friction,
gravity and step; hinge armature 0.01). The control law is CoSMO Lab's: the CPG target
u_i(t) = A_i·sin(2π·ω_i·t + φ_i) + B_i at t = (k+1)·dt, clamped to ±π/2, the servo setpoint moving
toward it at most 2π/3 rad/s. It is open loop, so each run's control sequence is precomputed.

Two parts:
  timing  the robot's default travelling wave (--robot, default cross), 15 s, in both engines, each
          at its own converged step (CoSMO Lab's default, MuJoCo 1/400 s), timed in alternating
          rounds (MuJoCo in C through mujoco.rollout); the ratio per round and its median.
  gaits   every shipped gait (robots/gaits/*.json, every primitive) and every robot's default
          travelling wave, 15 s in MuJoCo and in CoSMO Lab (`cosmo simulate --json`): the progress
          in each (units of 0.105 m along the primitive), their ratio, and the share of the shipped
          gaits that keep at least half their progress in MuJoCo. --refined adds CoSMO Lab at a
          finer setting (dt = 1/240 s, 20 solver iterations, 4 PGS passes).
"""

import argparse
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import time

import mujoco
import numpy as np

MAX_SPEED = 2.0 * math.pi / 3.0
HINGE_RANGE = math.pi / 2.0
REFINED = ["--dt", "0.0041666666666666667", "--solver-iterations", "20", "--pgs-iterations", "4"]
# The direction each primitive's progress is measured along (horizontal centre of mass).
DIRECTION = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "left": (0.0, 1.0), "right": (0.0, -1.0)}


class Cosmo:
    """The cosmo binary, with the physics flags of every call."""

    def __init__(self, binary, dt):
        self.binary = binary
        self.physics = [] if dt is None else ["--dt", repr(dt)]

    def text(self, *args):
        return subprocess.check_output([self.binary, *args], text=True)

    def json(self, *args):
        return json.loads(self.text(*args, "--json"))

    def model(self, robot, armature):
        model = mujoco.MjModel.from_xml_string(self.text("export", robot, "--mjcf", *self.physics))
        hinges = [model.actuator_trnid[i, 0] for i in range(model.nu)]
        model.dof_armature[model.jnt_dofadr[hinges]] = armature
        return model


def actuated_modules(model):
    """The module of each actuator (named hingeM), in actuator order."""
    return [int(model.actuator(i).name.removeprefix("hinge")) for i in range(model.nu)]


def setpoints(gait, dt, steps, module_order):
    """The servo setpoints of CoSMO Lab's servo: the CPG target (E2.1) at t = (k+1)·dt, clamped to
    the hinge range, approached at most 2π/3 rad/s."""
    g = np.array(gait, dtype=float).reshape(-1, 4)
    s = np.zeros(len(g))
    out = np.zeros((steps, len(module_order)))
    for k in range(steps):
        t = (k + 1) * dt
        u = g[:, 0] * np.sin(2 * math.pi * g[:, 1] * t + g[:, 2]) + g[:, 3]
        u = np.clip(u, -HINGE_RANGE, HINGE_RANGE)
        s = s + np.clip(u - s, -MAX_SPEED * dt, MAX_SPEED * dt)
        out[k] = s[module_order]
    return out


def com_xy(model, data):
    m = model.body_mass[1:]
    c = data.xipos[1:]
    return (m[:, None] * c).sum(0)[:2] / m.sum()


def play(model, data, ctrl, unit_m):
    """One run from the start: horizontal displacement of the centre of mass (units), deepest
    penetration (m), servo tracking error (rad rms), and whether MuJoCo flagged instability."""
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    start = com_xy(model, data)
    qadr = model.jnt_qposadr[model.actuator_trnid[:, 0]]
    pen = 0.0
    sq = 0.0
    for k in range(len(ctrl)):
        data.ctrl[:] = ctrl[k]
        mujoco.mj_step(model, data)
        if data.ncon:
            pen = max(pen, -float(data.contact.dist[: data.ncon].min()))
        sq += float(((data.qpos[qadr] - ctrl[k]) ** 2).sum())
    rms = math.sqrt(sq / max(1, len(ctrl) * len(qadr)))
    unstable = bool(data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number) or not np.isfinite(data.qpos).all()
    return (com_xy(model, data) - start) / unit_m, pen, rms, unstable


_MODULE_SIZE = {}


def module_size(cosmo, robot):
    """One unit, in metres (the scene's module edge)."""
    if robot not in _MODULE_SIZE:
        _MODULE_SIZE[robot] = json.loads(cosmo.text("scene", robot))["module_size_m"]
    return _MODULE_SIZE[robot]


def timing(cosmo, args, out):
    """Both engines on the robot's default wave, each at its own converged step: CoSMO Lab at its
    default physics (or --dt), MuJoCo at --mujoco-dt (default 1/400 s, where MuJoCo converges on
    our robots: docs/physics.md), in --rounds alternating rounds of --repeats evaluations each, so
    the ratio holds while the machine's speed drifts."""
    robot = args.robot or "cross"
    mj_dt = args.mujoco_dt or args.dt or 1.0 / 400.0
    model = Cosmo(cosmo.binary, mj_dt).model(robot, args.armature)
    data = mujoco.MjData(model)
    report = cosmo.json("simulate", robot, "--seconds", "0", "--dt", repr(mj_dt))
    # The control runs on CoSMO Lab's clock: its step, not the model's (written with 12 digits).
    # It matters: the cross's wave goes 0.843 units with dt = 1/60 s, 0.793 with 0.0166666666667.
    dt = report["dt_s"]
    steps = round(args.seconds / dt)
    ctrl = setpoints(report["gait"], dt, steps, actuated_modules(model))
    from mujoco import rollout

    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    mujoco.mj_resetData(model, data)
    state0 = np.zeros((1, mujoco.mj_stateSize(model, spec)))
    mujoco.mj_getState(model, data, state0[0], spec)
    rollout.rollout(model, data, state0, ctrl[None, :, :])  # warm-up
    out(f"{robot}: {model.nbody - 1} bodies, {model.nu} hinges, {args.seconds:g} s evaluations; "
        f"{args.rounds} alternating rounds of {args.repeats} evaluations per engine")
    rounds = []
    ours = None
    for r in range(args.rounds):
        ours = cosmo.json("bench", robot, "--repeats", str(args.repeats), *cosmo.physics)
        rtimes = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            rollout.rollout(model, data, state0, ctrl[None, :, :])
            rtimes.append(time.perf_counter() - t0)
        mj_ms = statistics.median(rtimes) * 1e3
        rounds.append((ours["median_ms_per_evaluation"], mj_ms))
        out(f"  round {r + 1}: CoSMO Lab {rounds[-1][0]:.1f} ms, MuJoCo {mj_ms:.1f} ms: {rounds[-1][0] / mj_ms:.2f}x")
    disp, pen, rms, unstable = play(model, data, ctrl, module_size(cosmo, robot))
    ratios = sorted(a / b for a, b in rounds)
    out(f"  CoSMO Lab (rapier, dt = {ours['dt_s']:.5f} s, {ours['solver_iterations']} iterations): "
        f"median {statistics.median(a for a, _ in rounds):.1f} ms per evaluation, "
        f"max hinge separation {ours['max_hinge_separation_mm']:.3f} mm, progress {ours['progress_units']:+.3f} units")
    out(f"  MuJoCo {mujoco.__version__} (dt = {dt:.5f} s, in C through rollout): "
        f"median {statistics.median(b for _, b in rounds):.1f} ms per evaluation, max penetration "
        f"{pen * 1e3:.2f} mm, servo tracking error {rms:.3f} rad rms, progress {disp[0]:+.3f} units"
        f"{' (UNSTABLE)' if unstable else ''}")
    out(f"  ratio CoSMO Lab / MuJoCo, each at its step: median {statistics.median(ratios):.2f}x "
        f"(rounds {ratios[0]:.2f}-{ratios[-1]:.2f}x)")
    return {
        "robot": robot,
        "cosmo": ours,
        "mujoco": {
            "version": mujoco.__version__,
            "dt_s": dt,
            "max_penetration_mm": pen * 1e3,
            "rms_tracking_error_rad": rms,
            "progress_units": float(disp[0]),
            "unstable": unstable,
        },
        "rounds_ms": rounds,
        "ratio_median": statistics.median(ratios),
        "ratio_min": ratios[0],
        "ratio_max": ratios[-1],
    }


def ratio(mj, ours):
    return mj / ours if abs(ours) > 1e-9 else float("nan")


def gaits(cosmo, args, root, out):
    # Each robot's shipped gaits (every primitive of its gait file), then its default waves.
    shipped = {}
    files = args.gait_file or sorted(glob.glob(os.path.join(root, "robots", "gaits", "*.json")))
    for f in files:
        with open(f) as fh:
            g = json.load(fh)
        shipped.setdefault(g["robot"], []).extend((p, f) for p in g["primitives"])
    robots = [args.robot] if args.robot else list(shipped)
    cases = []  # (robot, primitive, gait file or None)
    for r in robots:
        cases += [(r, p, f) for p, f in shipped.get(r, [])]
        cases += [(r, p, None) for p in cosmo.json("check", r)["primitives"]]

    rows = []
    refined = " refined" if args.refined else ""
    out("")
    out(f"gaits: {args.seconds:g} s each in MuJoCo {mujoco.__version__} and CoSMO Lab, dt = "
        f"{args.dt if args.dt else 1 / 200:.5f} s; progress in units along the primitive"
        + ("; refined: CoSMO Lab at dt = 1/240 s, 20 iterations, 4 PGS passes" if args.refined else ""))
    out(f"  {'robot':<12} {'primitive':<9} {'gait':<7} {'MuJoCo':>8} {'CoSMO':>8}"
        + (f" {'refined':>8}" if refined else "") + f" {'MuJoCo/CoSMO':>12}")
    models = {}
    for robot, primitive, path in cases:
        gait_args = ["--primitive", primitive, "--seconds", repr(args.seconds)]
        if path:
            gait_args += ["--gait", path]
        ours = cosmo.json("simulate", robot, *gait_args, *cosmo.physics)
        fine = cosmo.json("simulate", robot, *gait_args, *REFINED) if args.refined else None
        if robot not in models:
            m = cosmo.model(robot, args.armature)
            models[robot] = (m, mujoco.MjData(m))
        model, data = models[robot]
        dt = ours["dt_s"]
        ctrl = setpoints(ours["gait"], dt, round(args.seconds / dt), actuated_modules(model))
        disp, pen, rms, unstable = play(model, data, ctrl, module_size(cosmo, robot))
        d = DIRECTION[primitive]
        mj = float(disp[0] * d[0] + disp[1] * d[1])
        row = {
            "robot": robot,
            "primitive": primitive,
            "gait": "shipped" if path else "wave",
            "mujoco_progress": mj,
            "cosmo_progress": ours["progress"],
            "cosmo_diverged": ours["diverged"],
            "mujoco_unstable": unstable,
            "mujoco_max_penetration_mm": pen * 1e3,
            "mujoco_rms_tracking_error_rad": rms,
            "ratio": ratio(mj, ours["progress"]),
        }
        if fine:
            row["refined_progress"] = fine["progress"]
            row["refined_diverged"] = fine["diverged"]
        rows.append(row)
        flags = (" MuJoCo unstable" if unstable else "") + (" CoSMO diverged" if ours["diverged"] else "")
        out(f"  {robot:<12} {primitive:<9} {row['gait']:<7} {mj:>+8.3f} {ours['progress']:>+8.3f}"
            + (f" {fine['progress']:>+8.3f}" if fine else "") + f" {row['ratio']:>12.2f}{flags}")

    shipped = [r for r in rows if r["gait"] == "shipped"]
    kept = [r for r in shipped if r["cosmo_progress"] > 0 and r["mujoco_progress"] >= 0.5 * r["cosmo_progress"]]
    waves = [r for r in rows if r["gait"] == "wave"]
    waves_kept = [r for r in waves if r["cosmo_progress"] > 0 and r["mujoco_progress"] >= 0.5 * r["cosmo_progress"]]
    summary = {
        "shipped_gaits": len(shipped),
        "shipped_kept_half": len(kept),
        "share_kept_half": len(kept) / len(shipped) if shipped else float("nan"),
        "waves": len(waves),
        "waves_kept_half": len(waves_kept),
    }
    if shipped:
        ratios = [r["ratio"] for r in shipped if math.isfinite(r["ratio"])]
        summary["median_ratio_shipped"] = statistics.median(ratios) if ratios else float("nan")
        out(f"  shipped gaits keeping at least half their progress in MuJoCo: {len(kept)} of {len(shipped)} "
            f"({100 * summary['share_kept_half']:.0f} %); median ratio MuJoCo/CoSMO {summary['median_ratio_shipped']:.2f}")
    if shipped and args.refined:
        fine_kept = [r for r in shipped if r["cosmo_progress"] > 0 and r["refined_progress"] >= 0.5 * r["cosmo_progress"]]
        summary["shipped_kept_half_refined"] = len(fine_kept)
        out(f"  shipped gaits keeping at least half their progress in CoSMO Lab at the refined setting: "
            f"{len(fine_kept)} of {len(shipped)}")
    if waves:
        out(f"  default travelling waves keeping at least half their progress in MuJoCo: {len(waves_kept)} of {len(waves)}")
    return {"rows": rows, "summary": summary}


def finite(v):
    """`v` with NaN and infinities as null, for strict JSON."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: finite(x) for k, x in v.items()}
    if isinstance(v, list):
        return [finite(x) for x in v]
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cosmo", default="target/release/cosmo", help="the cosmo binary")
    ap.add_argument("--robot", help="one robot only (timing: default cross; gaits: default every shipped robot)")
    ap.add_argument("--dt", type=float, help="the step of both engines, s (default: cosmo's, 1/200)")
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--repeats", type=int, default=3, help="timed evaluations per engine and round")
    ap.add_argument("--rounds", type=int, default=5, help="alternating timing rounds")
    ap.add_argument("--mujoco-dt", type=float, help="MuJoCo's step for the timing, s (default --dt, or 1/400: its converged step)")
    ap.add_argument("--armature", type=float, default=0.01, help="hinge armature, kg·m² (the export's is 0.01)")
    ap.add_argument("--timing", action=argparse.BooleanOptionalAction, default=True, help="time both engines")
    ap.add_argument("--gaits", action=argparse.BooleanOptionalAction, default=True,
                    help="play every shipped gait and default wave in both engines")
    ap.add_argument("--gait-file", action="append",
                    help="play this gait file instead of the shipped ones (repeat for more)")
    ap.add_argument("--refined", action="store_true", help="CoSMO Lab at the refined setting too (slower)")
    ap.add_argument("--json", action="store_true", help="print one JSON document instead of the text")
    args = ap.parse_args()

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cosmo = Cosmo(args.cosmo, args.dt)
    out = (lambda s: None) if args.json else print
    result = {"mujoco_version": mujoco.__version__, "seconds": args.seconds}
    if args.timing:
        result["timing"] = timing(cosmo, args, out)
    if args.gaits:
        result["gaits"] = gaits(cosmo, args, root, out)
    if args.json:
        json.dump(finite(result), sys.stdout, indent=2)
        print()


if __name__ == "__main__":
    main()
