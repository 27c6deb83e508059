#!/usr/bin/env python3
"""Benchmark against the peer: the same 9-module cross in MuJoCo and in CoSMO Lab.

Run on demand (not in CI):  bash bench/mujoco.sh   (makes a venv with PyPI's mujoco and runs this)
                     or:    python3 bench/mujoco_cross.py [--cosmo target/release/cosmo]

The MuJoCo model is built from `cosmo scene cross` (the same bodies of merged docked halves, the
same boxes and masses, the same hinges and contact exclusions), with the same step, the same
control law (the default travelling-wave CPG, its setpoint limited to 2π/3 rad/s, a PD servo of
40 N·m/rad and 1 N·m·s/rad within ±5 N·m), friction 1, and the same duration (15 s). Both engines
are timed in this one run; the ratio is printed.
"""

import argparse
import json
import math
import statistics
import subprocess
import sys
import time

import mujoco
import numpy as np

SERVO_KP = 40.0
SERVO_KV = 1.0
TORQUE = 5.0
MAX_SPEED = 2.0 * math.pi / 3.0
HINGE_RANGE = math.pi / 2.0


def fmt(v):
    return " ".join(f"{x:.9g}" for x in v)


def mjcf(scene, dt, armature):
    bodies = scene["bodies"]
    hinges = [h for h in scene["hinges"] if h["body_a"] != h["body_b"]]
    # Kinematic tree from body 0: each hinge joins a parent body to a child body.
    children = {i: [] for i in range(len(bodies))}
    seen = {0}
    frontier = [0]
    while frontier:
        b = frontier.pop()
        for h in hinges:
            if b in (h["body_a"], h["body_b"]):
                other = h["body_b"] if h["body_a"] == b else h["body_a"]
                if other not in seen:
                    seen.add(other)
                    children[b].append((other, h))
                    frontier.append(other)
    if len(seen) != len(bodies):
        sys.exit("the robot's hinges do not form a tree; this script handles trees only")

    def geoms(b):
        out = []
        for bx in bodies[b]["boxes"]:
            x, y, z, w = bx["rotation"]
            out.append(
                f'<geom type="box" pos="{fmt(bx["centre"])}" quat="{fmt([w, x, y, z])}" '
                f'size="{fmt(bx["half_extents"])}" mass="{bx["mass_kg"]:.9g}"/>'
            )
        return "\n".join(out)

    def body_xml(b, parent_origin, hinge):
        o = bodies[b]["origin"]
        pos = [o[i] - parent_origin[i] for i in range(3)]
        joint = '<freejoint name="root"/>'
        if hinge is not None:
            anchor = [hinge["anchor"][i] - o[i] for i in range(3)]
            # The joint angle is the hinge angle (B about the axis relative to A): flip the axis
            # when the child holds half A.
            sign = 1.0 if b == hinge["body_b"] else -1.0
            axis = [sign * a for a in hinge["axis"]]
            joint = (
                f'<joint name="h{hinge["module"]}" type="hinge" pos="{fmt(anchor)}" '
                f'axis="{fmt(axis)}" range="{-HINGE_RANGE:.9g} {HINGE_RANGE:.9g}" '
                f'limited="true" armature="{armature}"/>'
            )
        inner = "\n".join(body_xml(c, o, h) for c, h in children[b])
        return f'<body name="b{b}" pos="{fmt(pos)}">\n{joint}\n{geoms(b)}\n{inner}\n</body>'

    actuators = "\n".join(
        f'<position joint="h{h["module"]}" kp="{SERVO_KP}" kv="{SERVO_KV}" '
        f'forcelimited="true" forcerange="-{TORQUE} {TORQUE}" '
        f'ctrlrange="{-HINGE_RANGE:.9g} {HINGE_RANGE:.9g}"/>'
        for h in sorted(hinges, key=lambda h: h["module"])
    )
    excludes = "\n".join(
        f'<exclude body1="b{a}" body2="b{b}"/>' for a, b in scene["excluded_pairs"]
    )
    return f"""<mujoco model="{scene['robot']}">
<compiler angle="radian"/>
<option timestep="{dt:.12g}" gravity="0 0 -9.81"/>
<default><geom friction="1 0.005 0.0001"/></default>
<worldbody>
<geom name="ground" type="plane" size="50 50 0.1"/>
{body_xml(0, [0.0, 0.0, 0.0], None)}
</worldbody>
<actuator>
{actuators}
</actuator>
<contact>
{excludes}
</contact>
</mujoco>"""


def setpoints(gait, modules, dt, steps, module_order):
    """The servo setpoints of CoSMO Lab's servo: the CPG target (E2.1) at t = (k+1)·dt, clamped to
    the hinge range, approached at most 2π/3 rad/s."""
    s = np.zeros(modules)
    out = np.zeros((steps, len(module_order)))
    g = np.array(gait).reshape(modules, 4)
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cosmo", default="target/release/cosmo", help="the cosmo binary")
    ap.add_argument("--robot", default="cross")
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--seconds", type=float, default=15.0)
    ap.add_argument("--armature", type=float, default=0.01, help="hinge armature, kg·m²")
    args = ap.parse_args()

    scene = json.loads(subprocess.check_output([args.cosmo, "scene", args.robot]))
    ours = json.loads(
        subprocess.check_output([args.cosmo, "bench", args.robot, "--repeats", str(args.repeats), "--json"])
    )
    report = json.loads(
        subprocess.check_output([args.cosmo, "simulate", args.robot, "--seconds", "0", "--json"])
    )
    gait = report["gait"]
    modules = len(scene["hinges"])
    module_order = [h["module"] for h in sorted(scene["hinges"], key=lambda h: h["module"]) if h["body_a"] != h["body_b"]]

    print(f"{args.robot}: {len(scene['bodies'])} bodies, {len(module_order)} hinges, {args.seconds:g} s evaluations, "
          f"median of {args.repeats}")
    print(f"  CoSMO Lab (rapier, dt = {ours['dt_s']:.5f} s, {ours['solver_iterations']} iterations): "
          f"median {ours['median_ms_per_evaluation']:.2f} ms per evaluation (fastest {ours['min_ms_per_evaluation']:.2f}), max hinge separation "
          f"{ours['max_hinge_separation_mm']:.3f} mm, servo tracking error {ours['rms_tracking_error_rad']:.3f} rad rms, "
          f"progress {ours['progress_units']:+.3f} units")

    results = {}
    for dt in sorted({ours["dt_s"], 1.0 / 60.0}, reverse=True):
        model = mujoco.MjModel.from_xml_string(mjcf(scene, dt, args.armature))
        data = mujoco.MjData(model)
        steps = round(args.seconds / dt)
        ctrl = setpoints(gait, modules, dt, steps, module_order)
        # Timed loop: the control sequence is precomputed (it depends on time only), so this is
        # MuJoCo's stepping, with the Python loop's overhead of setting ctrl.
        times = []
        for _ in range(args.repeats + 1):
            mujoco.mj_resetData(model, data)
            t0 = time.perf_counter()
            for k in range(steps):
                data.ctrl[:] = ctrl[k]
                mujoco.mj_step(model, data)
            times.append(time.perf_counter() - t0)
        loop_ms = statistics.median(times[1:]) * 1e3
        loop_min_ms = min(times[1:]) * 1e3
        # The same in C: mujoco.rollout steps through the control sequence without Python.
        from mujoco import rollout

        mujoco.mj_resetData(model, data)
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state0 = np.zeros((1, mujoco.mj_stateSize(model, spec)))
        mujoco.mj_getState(model, data, state0[0], spec)
        rtimes = []
        for _ in range(args.repeats + 1):
            t0 = time.perf_counter()
            rollout.rollout(model, data, state0, ctrl[None, :, :])
            rtimes.append(time.perf_counter() - t0)
        rollout_ms = statistics.median(rtimes[1:]) * 1e3
        rollout_min_ms = min(rtimes[1:]) * 1e3
        # Progress and penetration of one run.
        mujoco.mj_resetData(model, data)
        mujoco.mj_forward(model, data)
        start = com_xy(model, data)
        pen = 0.0
        qadr = [model.jnt_qposadr[model.joint(f"h{m}").id] for m in module_order]
        sq = 0.0
        for k in range(steps):
            data.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, data)
            if data.ncon:
                pen = max(pen, -float(data.contact.dist[: data.ncon].min()))
            sq += float(((data.qpos[qadr] - ctrl[k]) ** 2).sum())
        rms = math.sqrt(sq / (steps * len(module_order)))
        progress = (com_xy(model, data) - start)[0] / scene["module_size_m"]
        results[dt] = (min(rollout_ms, loop_ms), min(rollout_min_ms, loop_min_ms))
        print(f"  MuJoCo {mujoco.__version__} (dt = {dt:.5f} s): median {rollout_ms:.2f} ms per evaluation in C (rollout), "
              f"{loop_ms:.2f} ms with a Python loop (fastest runs {rollout_min_ms:.2f} / {loop_min_ms:.2f}); max penetration {pen * 1e3:.2f} mm, servo tracking error "
              f"{rms:.3f} rad rms, progress {progress:+.3f} units")

    # MuJoCo's figure is the faster of its two loops; both medians and fastest runs are compared,
    # since wall time on a shared machine varies between runs.
    ours_med, ours_min = ours["median_ms_per_evaluation"], ours["min_ms_per_evaluation"]
    for dt, (med, fastest) in sorted(results.items(), reverse=True):
        print(f"  ratio CoSMO Lab (dt = {ours['dt_s']:.5f} s) / MuJoCo (dt = {dt:.5f} s): median {ours_med / med:.2f}x "
              f"({ours_med:.2f} / {med:.2f} ms), fastest runs {ours_min / fastest:.2f}x ({ours_min:.2f} / {fastest:.2f} ms)")


if __name__ == "__main__":
    main()
