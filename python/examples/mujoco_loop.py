"""Close the loop in MuJoCo: MuJoCo integrates the exported arm, a vjoint controller computes the
torques from Python at every 1 ms step.

For each scenario (default: wrist, combined, ur5e_wrist, panda_elbow) and each of its
controllers, the arm starts at the scenario's start configuration and follows its path; the
script prints the table `vjoint simulate` prints, for MuJoCo's runs and for vjoint's own plant
on the same runs, and the largest difference between the two joint trajectories.

Why they differ at all: vjoint's plant integrates with classical RK4, MuJoCo with semi-implicit
Euler (the default `integrator="Euler"` of the exported model, 1 ms both); neither has contact
(the exported geometry has contype = conaffinity = 0) or joint damping, friction or limits'
stiffness beyond what the spec says (the exported joints have none; MuJoCo's limit constraint
acts only past a spec's position limit, which no scenario reaches). The dynamics are the same:
tests/test_mujoco.py checks MuJoCo's M, bias forces and site Jacobian against vjoint's to 1e-9.

    python python/examples/mujoco_loop.py [--scenario wrist] [--controller virtual-osc]
        [--duration SECONDS] [--frames docs/img/mujoco_wrist_pass.png]
"""

import argparse
import os
import struct
import sys
import zlib

import numpy as np

import vjoint

SCENARIOS = ["wrist", "combined", "ur5e_wrist", "panda_elbow"]


def run_in_mujoco(scenario, controller_name, duration=None, frames_at=(), renderer=None):
    """One closed-loop run in MuJoCo; returns (summary, q trajectory, frames)."""
    import mujoco

    spec = scenario.spec
    robot = vjoint.Robot(spec)  # the compiled kernels where the arm is shipped
    model = mujoco.MjModel.from_xml_string(spec.export_mjcf())
    assert abs(model.opt.timestep - scenario.dt) < 1e-15
    data = mujoco.MjData(model)
    data.qpos[:] = scenario.q0
    mujoco.mj_forward(model, data)
    controller = scenario.controller(robot, controller_name)
    steps = int(round((duration or scenario.duration) / scenario.dt))
    n = spec.n_real
    q, qd, tau = np.zeros((steps, n)), np.zeros((steps, n)), np.zeros((steps, n))
    saturated, fault = np.zeros(steps, bool), np.zeros(steps, bool)
    frames, wanted = [], sorted(int(round(t / scenario.dt)) for t in frames_at)
    done = steps
    for k in range(steps):
        pose, velocity, acceleration = scenario.target(k * scenario.dt)
        q[k], qd[k] = data.qpos, data.qvel
        if not (np.all(np.isfinite(q[k])) and np.abs(qd[k]).max() < 1e3):
            done = k + 1
            break
        tau[k] = controller.step(data.qpos, data.qvel, pose, velocity, acceleration)
        saturated[k] = controller.saturated.any()
        fault[k] = controller.fault is not None
        if renderer is not None and wanted and k == wanted[0]:
            wanted.pop(0)
            renderer.update_scene(data, camera=renderer.vjoint_camera, scene_option=renderer.vjoint_options)
            frames.append(renderer.render().copy())
        data.ctrl[:] = tau[k]
        mujoco.mj_step(model, data)
    sl = slice(0, done)
    summary = scenario.summarize(controller_name, q[sl], qd[sl], tau[sl], saturated[sl], fault[sl])
    return summary, q[sl], frames


def compare(names, controllers=None, duration=None):
    """MuJoCo's runs and vjoint's own, the table of each and the largest joint difference."""
    mujoco_rows, vjoint_rows, notes = [], [], []
    for name in names:
        scenario = vjoint.Scenario(name)
        chosen = controllers or scenario.controllers
        own = scenario.run(controllers=chosen, plant="ideal", plant_model="reference")
        for run in own:
            c = run["controller"]
            summary, q, _ = run_in_mujoco(scenario, c, duration)
            mujoco_rows.append(summary)
            steps = min(len(q), len(run["q"]))
            if duration:  # vjoint's run is the whole scenario; compare the same window
                own_summary = scenario.summarize(
                    c, run["q"][:steps], run["qd"][:steps], run["tau"][:steps],
                    run["saturated"][:steps], run["fault"][:steps], plant="",
                )
            else:
                own_summary = run["summary"]
            vjoint_rows.append(own_summary)
            dq = np.abs(q[:steps] - run["q"][:steps]).max()
            de = np.abs(np.array(summary["max_error_mm"]) - np.array(own_summary["max_error_mm"])).max()
            notes.append((name, c, dq, de))
    return mujoco_rows, vjoint_rows, notes


def write_png(path, image):
    """An RGB uint8 image (H, W, 3) as PNG (zlib only, no imaging library needed)."""
    h, w, _ = image.shape
    raw = b"".join(b"\x00" + image[r].tobytes() for r in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def render_pass(scenario_name, controller_name, path, count=6, size=(360, 320)):
    """Frames of the arm passing the singularity, rendered offscreen (MUJOCO_GL=osmesa or egl),
    side by side in one PNG strip. The frames are spread over the second around the instant
    the real Jacobian is nearest to singular in vjoint's own run."""
    import mujoco

    scenario = vjoint.Scenario(scenario_name)
    own = scenario.run(controllers=[controller_name], plant="ideal", plant_model="reference")[0]
    t_singular = own["t"][int(np.argmin(own["sigma_min"]))]
    times = np.clip(t_singular + np.linspace(-0.5, 0.5, count), 0, scenario.duration - scenario.dt)
    # For the picture only: a light sky behind the arm and a brighter headlight.
    xml = scenario.spec.export_mjcf().replace(
        "  <worldbody>",
        '  <asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2="0.75 0.8 0.88"'
        ' width="64" height="64"/></asset>\n  <worldbody>',
        1,
    )
    model = mujoco.MjModel.from_xml_string(xml)
    model.vis.headlight.ambient[:] = 0.45
    model.vis.headlight.diffuse[:] = 0.7
    renderer = mujoco.Renderer(model, height=size[1], width=size[0])
    camera = mujoco.MjvCamera()
    camera.lookat[:] = own["actual"].mean(axis=0) * 0.6
    camera.distance, camera.azimuth, camera.elevation = 1.5, 150.0, -15.0
    renderer.vjoint_camera = camera
    # Draw the control frame's axes: the wrist's orientation is what the pass is about.
    renderer.vjoint_options = mujoco.MjvOption()
    renderer.vjoint_options.frame = mujoco.mjtFrame.mjFRAME_SITE
    model.vis.scale.framelength, model.vis.scale.framewidth = 0.5, 0.06
    _, _, frames = run_in_mujoco(scenario, controller_name, frames_at=times, renderer=renderer)
    renderer.close()
    gap = np.full((size[1], 4, 3), 255, np.uint8)
    strip = np.concatenate(sum(([f, gap] for f in frames), [])[:-1], axis=1)
    write_png(path, strip)
    return times, t_singular


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", action="append", help="scenario (repeatable; default the four)")
    parser.add_argument("--controller", action="append", help="controller (repeatable; default the scenario's)")
    parser.add_argument("--duration", type=float, help="simulate only this long (s)")
    parser.add_argument("--frames", help="write a strip of frames of the wrist pass to this PNG")
    args = parser.parse_args(argv)
    if args.frames:
        times, ts = render_pass("wrist", "virtual-osc", args.frames)
        print(f"wrote {args.frames}: frames at t = {', '.join(f'{t:.2f}' for t in times)} s "
              f"(sigma_min smallest at {ts:.2f} s)")
        return 0
    mujoco_rows, vjoint_rows, notes = compare(args.scenario or SCENARIOS, args.controller, args.duration)
    print("MuJoCo plant (semi-implicit Euler, 1 ms), torques from vjoint controllers in Python:")
    print(vjoint.table(mujoco_rows))
    print("vjoint's own plant (RK4, 1 ms), same scenarios and controllers:")
    print(vjoint.table(vjoint_rows))
    print("difference MuJoCo - vjoint: largest |q| difference over the run (rad), and of the max |e| (mm)")
    for name, c, dq, de in notes:
        print(f"  {name:<12} {c:<13} {dq:9.2e} rad {de:9.3f} mm")
    print("They differ by the integrator only (semi-implicit Euler vs RK4 at 1 ms): no contact, no")
    print("joint damping or friction in either; M, b, g and J agree to 1e-9 (tests/test_mujoco.py).")
    print("Where a controller drives the real arm through the singularity (plain-osc, and the rate")
    print("controllers at their switching), its torques swing hard and the integrators' small")
    print("differences grow into different joint paths; the virtual-joint controllers stay smooth,")
    print("and MuJoCo's runs of them match vjoint's to a fraction of a micrometre of error.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
