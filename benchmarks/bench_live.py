"""Real-time rate of a live session (``drake-coop live``) held with a slider moving.

The scenario (default: Abdallah's Sec. VII-B) runs live at a target real-time rate of 1 for
``--duration`` simulated seconds while its target's x slider moves along a sine of
``--amplitude`` metres and ``--period`` seconds, set through Meshcat's own ``SetSliderValue``
every 0.1 s of simulated time (what a user's browser does). It reports the rate over the whole
run (simulated time / wall time) and per wall second (median, least), and how far the object
followed. The rate is the session's own pacing (Drake's ``set_target_realtime_rate``); a rate
below 1 means the simulation cannot keep up on this machine. Public APIs only.

Run:  python benchmarks/bench_live.py [SCENARIO] [--duration 10] [--amplitude 0.03] [--period 4]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from drake_coop import viz
from drake_coop.runner.live import POSE_PREFIX, live

#: The slider is moved this often [s of simulated time].
SLIDER_PERIOD_S = 0.1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="diagrams/abdallah_position_only.yaml")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--amplitude", type=float, default=0.03, help="[m]")
    ap.add_argument("--period", type=float, default=4.0, help="[s]")
    args = ap.parse_args(argv)
    mc = viz.start_meshcat(0)
    session = live(args.scenario, mc, realtime_rate=1.0)
    slider = f"{POSE_PREFIX}_x"
    x0 = mc.GetSliderValue(slider)
    h = session.built.handles
    samples = []  # (wall, sim)
    errors = []
    wall0 = time.perf_counter()
    while session.time < args.duration - 1e-9:
        t = session.time
        mc.SetSliderValue(slider, x0 + args.amplitude * np.sin(2 * np.pi * t / args.period))
        session.advance_to(min(args.duration, t + SLIDER_PERIOD_S))
        samples.append((time.perf_counter() - wall0, session.time))
        ctx = h.plant.GetMyContextFromRoot(session.simulator.get_context())
        x = h.plant.EvalBodyPoseInWorld(ctx, h.object_body).translation()[0]
        errors.append(abs(x - mc.GetSliderValue(slider)))
    wall = time.perf_counter() - wall0
    per_second = []
    k = 0
    for i, (w, s) in enumerate(samples):
        if w >= (len(per_second) + 1) * 1.0:
            w0, s0 = samples[k]
            per_second.append((s - s0) / (w - w0))
            k = i
    print(f"{session.scenario.name}: {session.time:.2f} s simulated in {wall:.2f} s wall")
    print(f"  real-time rate over the run: {session.time / wall:.3f}")
    if per_second:
        print(
            f"  per wall second: median {statistics.median(per_second):.3f}, "
            f"least {min(per_second):.3f} ({len(per_second)} windows)"
        )
    print(f"  |x - x_target| while the slider moves: max {1e3 * max(errors):.1f} mm")
    session.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
