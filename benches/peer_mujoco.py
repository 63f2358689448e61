#!/usr/bin/env python3
"""Peer comparison: the same single-pendulum problem in MuJoCo and in acroboter's
reference plant, side by side, on this machine, in one run.

The problem: the paper's rectangle planned with the `single` model (k = 4,
four 2 s sides, 1 kHz): the pivot (the CU winch exit) moves along the planned
CU path and the winch pays the cable out and in along the planned length; the
SU is a 2.8 kg point mass. Both simulate 11 s (the move and 3 s after) at a
1 ms step and are scored on the same thing: the SU's distance from the
planned SU path.

MuJoCo has no prescribed-motion joint, so the pivot (two slide joints) and the
winch (a slide joint along the cable) are driven by stiff position actuators
(kp = 1e6, critically damped) fed with the plan; the pendulum hangs from the
pivot on a ball joint. acroboter's plant takes the plan's trajectories exactly.

Usage: python3 benches/peer_mujoco.py [--acroboter target/release/acroboter]
Needs: pip install mujoco numpy
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

try:
    import mujoco
    import numpy as np
except ImportError:
    sys.exit("this comparison needs MuJoCo: pip install mujoco numpy")

MODEL = """
<mujoco model="acroboter single pendulum">
  <option timestep="{dt}" gravity="0 0 -9.81" integrator="RK4"/>
  <worldbody>
    <body name="pivot" pos="0 0 0">
      <joint name="px" type="slide" axis="1 0 0"/>
      <joint name="py" type="slide" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="20" diaginertia="0.1 0.1 0.1"/>
      <body name="cable" pos="0 0 0">
        <joint name="swing" type="ball"/>
        <inertial pos="0 0 0" mass="1e-6" diaginertia="1e-9 1e-9 1e-9"/>
        <body name="su" pos="0 0 0">
          <joint name="winch" type="slide" axis="0 0 -1"/>
          <inertial pos="0 0 0" mass="{m_su}" diaginertia="1e-6 1e-6 1e-6"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="ax" joint="px" kp="{kp}" kv="{kv_pivot}" ctrlrange="-10 10"/>
    <position name="ay" joint="py" kp="{kp}" kv="{kv_pivot}" ctrlrange="-10 10"/>
    <position name="al" joint="winch" kp="{kp}" kv="{kv_su}" ctrlrange="0 10"/>
  </actuator>
</mujoco>
"""


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{out.stderr}")
    return out.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--acroboter", default="target/release/acroboter")
    ap.add_argument("--step", type=float, default=0.001)
    args = ap.parse_args()
    exe = args.acroboter
    if not os.path.exists(exe):
        sys.exit(f"{exe} not found: build it with `cargo build --release`")
    move = "assets/moves/paper_rectangle.ron"
    tmp = tempfile.mkdtemp()
    plan_csv = os.path.join(tmp, "plan.csv")
    sim_json = os.path.join(tmp, "sim.json")
    rate = 1.0 / args.step
    run([exe, "plan", "--path", move, "--model", "single", "--smoothness", "4", "--rate", str(rate),
         "--out", plan_csv, "-q", "--allow-infeasible"])
    run([exe, "simulate", "--path", move, "--plant", "single", "--smoothness", "4", "--step", str(args.step),
         "--summary", sim_json, "-q"])
    ours = json.load(open(sim_json))

    rows = list(csv.DictReader(open(plan_csv)))
    t = np.array([float(r["t"]) for r in rows])
    cu = np.array([[float(r["cu_x"]), float(r["cu_y"])] for r in rows])
    su = np.array([[float(r["su_x"]), float(r["su_y"]), float(r["su_z"])] for r in rows])
    length = np.array([float(r["mc_length"]) for r in rows])
    m_su = 2.8
    kp = 1e6
    model = mujoco.MjModel.from_xml_string(MODEL.format(
        dt=args.step, m_su=m_su, kp=kp, kv_pivot=2 * (kp * 20) ** 0.5, kv_su=2 * (kp * m_su) ** 0.5))
    data = mujoco.MjData(model)
    data.qpos[model.jnt_qposadr[model.joint("winch").id]] = length[0]
    mujoco.mj_forward(model, data)
    total = 11.0
    steps = int(round(total / args.step))
    idx = np.minimum(np.arange(steps), len(t) - 1)
    control = np.stack([cu[idx, 0], cu[idx, 1], length[idx]], axis=1)
    su_id = model.body("su").id
    try:
        # Native batch stepping (no Python in the loop): the fair figure.
        from mujoco import rollout
        spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        state0 = np.empty(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, state0, spec)
        start = time.perf_counter()
        states, _ = rollout.rollout(model, data, state0, control)
        wall = time.perf_counter() - start
        how = "rollout"
        # positions of the SU from the rolled-out joint positions
        qpos_adr = 1 + np.arange(model.nq)  # FULLPHYSICS: time, qpos, qvel, act, …
        errs = []
        for i in range(steps):
            data.qpos[:] = states[0, i, qpos_adr]
            mujoco.mj_kinematics(model, data)
            errs.append(float(np.linalg.norm(data.xpos[su_id] - su[min(i + 1, len(t) - 1)])))
    except (ImportError, AttributeError, TypeError) as e:
        print(f"(mujoco.rollout unavailable: {e}; stepping from Python)")
        errs = []
        start = time.perf_counter()
        for i in range(steps):
            data.ctrl[:] = control[i]
            mujoco.mj_step(model, data)
            errs.append(float(np.linalg.norm(data.xpos[su_id] - su[min(i + 1, len(t) - 1)])))
        wall = time.perf_counter() - start
        how = "mj_step from Python"
    errs = np.array(errs)

    print("single pendulum, moving pivot and winch, the paper's rectangle, 11 s at a "
          f"{args.step * 1e3:g} ms step, one core of this machine")
    print(f"{'':22}{'real-time factor':>18}{'max error':>14}{'RMS error':>14}")
    print(f"{'acroboter (RK4, f64)':22}{ours['real_time_factor']:>17.0f}×{ours['max_err_m']:>12.2e} m"
          f"{ours['rms_err_m']:>12.2e} m")
    print(f"{'MuJoCo ' + mujoco.__version__ + ' (RK4)':22}{total / wall:>17.0f}×{errs.max():>12.2e} m"
          f"{np.sqrt((errs ** 2).mean()):>12.2e} m   ({how})")
    print(f"ratio of real-time factors (acroboter / MuJoCo): {ours['real_time_factor'] / (total / wall):.2f}")


if __name__ == "__main__":
    main()
