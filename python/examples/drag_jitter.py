#!/usr/bin/env python3
"""The paper's drag scene with the two contact responses, and their jitter traces (PNG).

    PYTHONPATH=build/python /usr/bin/python3 python/examples/drag_jitter.py [-o drag_jitter.png]
        [--scene data/scenes/drag-plane.json] [--frames 200]

Runs the scene once with response "velocity" (the eq. 4 correction added to the velocity: the
paper's "previous method") and once with "split" (the velocity split, eq. 5), changing only
effects.colliders[0].response in the scene dict, and plots per frame step the RMS motion of the
contact vertices along the contact normal (the jitter, Fig. 7) and the traced vertex's phi
(Fig. 5), from Simulation.jitter (what jitter.csv holds).
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sdfcloth  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
RESPONSES = ("velocity", "split")


def run(scene_path, response, frames):
    d = json.loads(pathlib.Path(scene_path).read_text())
    for c in d["effects"]["colliders"]:
        c["response"] = response
    scene = sdfcloth.Scene.from_dict(d, base_dir=pathlib.Path(scene_path).parent, name=f"{scene_path} ({response})")
    if frames:
        scene.frames = frames
    sim = sdfcloth.Simulation(scene)
    sim.run()
    if sim.jitter is None:
        raise SystemExit(f"{scene_path}: the scene has no metrics.jitter block")
    return sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-o", "--output", default="drag_jitter.png")
    ap.add_argument("--scene", default=str(ROOT / "data" / "scenes" / "drag-plane.json"))
    ap.add_argument("--frames", type=int, default=0, help="0: the scene's")
    args = ap.parse_args()

    fig, ax = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, constrained_layout=True)
    for response, colour in zip(RESPONSES, ("tab:red", "tab:blue")):
        sim = run(args.scene, response, args.frames)
        j = sim.jitter
        s = j["summary"]
        print(f"drag_jitter: {response:8s} {s['describe']}")
        t = j["time_s"]
        ax[0].plot(t, j["rms_normal_motion_m"] * 1e3, color=colour, lw=1,
                   label=f"{response}: window RMS {s['rms_normal_motion_m'] * 1e3:.3g} mm")
        ax[1].plot(t, j["trace_phi_m"] * 1e3, color=colour, lw=1, label=response)
    start = s["start_s"]
    for a in ax:
        a.axvline(start, color="0.6", ls="--", lw=0.8)
        a.legend(loc="upper right")
        a.grid(alpha=0.3)
    ax[0].set_ylabel("normal motion RMS per step (mm)")
    ax[0].set_title(f"{pathlib.Path(args.scene).name}: contact vertices' motion along the normal "
                    f"(dashed: window start {start:g} s)")
    ax[1].set_ylabel("traced vertex phi (mm)")
    ax[1].set_xlabel("time (s)")
    fig.savefig(args.output, dpi=110)
    print(f"drag_jitter: wrote {args.output}")


if __name__ == "__main__":
    main()
