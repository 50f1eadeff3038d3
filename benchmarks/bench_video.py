"""Benchmark of the video: the cost of one frame, rendering and encoding, and of a recorded run.

Cases (medians over ``--frames`` frames, after 3 warm-up frames):

* ``render``: ``FrameRenderer.render`` of the ``soft`` scene with the caption (scene update,
  OpenGL drawing, reading the pixels back), with and without shadows, at each ``--sizes``;
* ``encode``: appending one rendered frame to the H.264 writer (imageio-ffmpeg, one thread);
* ``run``: ``hexocp.sim.closed_loop.run`` of ``--duration`` s of WT on ``soft`` with a video,
  against the same run without: the metrics' ``video_wall_s`` per frame, and whether the
  metrics agree bit for bit;
* ``physics``: the real-time factor (of CPU time) of the simulation standing on ``soft`` with the visual
  geometry and without (``SimConfig(visual_geometry=False)``), median of ``--repeat`` interleaved
  2 s runs, in alternating order.

The OpenGL back-end (EGL or OSMesa: MuJoCo's software renderer, llvmpipe, without a GPU) is printed.

    .venv/bin/python benchmarks/bench_video.py [--frames 20] [--sizes 1280x720 640x360] [--duration 4]
        [--cases render run physics] [--repeat 9] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from hexocp.sim import Simulation
from hexocp.sim.closed_loop import RunSpec, run
from hexocp.sim.video import CameraSpec, FrameRenderer, VideoSpec, _open_writer, camera_at, gl_backend, overlays

WALL_KEYS = ("real_time_factor", "wall_time_s")


def frame_costs(sizes, frames: int) -> dict:
    from hexocp.sim._mujoco import require_mujoco

    mujoco = require_mujoco()

    sim = Simulation(terrain="soft")
    for _ in range(500):  # half a second of standing: the feet settle on the foam
        sim.step(sim.J_initial)
    out = {}
    for width, height in sizes:
        for shadows in (True, False):
            renderer = FrameRenderer(sim.model, width, height)
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = shadows
            cam = camera_at(CameraSpec(), sim.data.xpos[sim.hexapod.body_id])
            texts = overlays(sim, "WT on soft, seed 0")
            times = []
            for k in range(frames + 3):
                start = time.perf_counter()
                image = renderer.render(sim.data, cam, texts=texts)
                if k >= 3:
                    times.append(time.perf_counter() - start)
            out[f"render {width}x{height} shadows={'on' if shadows else 'off'} [ms]"] = 1e3 * statistics.median(times)
            renderer.close()
        with tempfile.TemporaryDirectory() as tmp:
            writer = _open_writer(VideoSpec(str(Path(tmp) / "bench.mp4"), width=width, height=height))
            times = []
            for _ in range(frames):
                start = time.perf_counter()
                writer.append_data(image)
                times.append(time.perf_counter() - start)
            start = time.perf_counter()
            writer.close()
            out[f"encode {width}x{height} [ms]"] = 1e3 * statistics.median(times)
            out[f"encode {width}x{height} close [ms]"] = 1e3 * (time.perf_counter() - start)
    return out


def run_cost(duration: float) -> dict:
    spec = RunSpec("WT", "soft", duration=duration, seed=0)
    plain = run(spec)
    with tempfile.TemporaryDirectory() as tmp:
        filmed = run(spec, video=VideoSpec(str(Path(tmp) / "run.mp4")))
        size = os.path.getsize(Path(tmp) / "run.mp4")
    m = filmed.metrics
    same = {k: v for k, v in plain.metrics.items() if k not in WALL_KEYS} == {
        k: v for k, v in m.items() if k not in WALL_KEYS and not k.startswith("video")
    }
    return {
        "run frames": m["video_frames"],
        "run video_wall_s": m["video_wall_s"],
        "run ms per frame": 1e3 * m["video_wall_s"] / m["video_frames"],
        "run loop wall_time_s (video left out)": m["wall_time_s"],
        "run loop wall_time_s without video": plain.metrics["wall_time_s"],
        "run file size [kB]": size / 1e3,
        "run metrics identical": same,
    }


def physics_cost(repeat: int, seconds: float = 2.0) -> dict:
    from hexocp.sim import SimConfig

    sims = {
        "with": Simulation(terrain="soft"),
        "without": Simulation(terrain="soft", config=SimConfig(visual_geometry=False)),
    }
    rtf = {k: [] for k in sims}
    for i in range(repeat):
        for key in list(sims) if i % 2 == 0 else list(sims)[::-1]:  # alternate the order
            sim = sims[key]
            sim.reset()
            J = sim.J_initial
            start = time.process_time()  # CPU time: less sensitive than wall time to a shared machine's load
            for _ in range(int(round(seconds / sim.dt))):
                sim.step(J)
                sim.sensors()
            rtf[key].append(seconds / (time.process_time() - start))
    return {f"physics real-time factor (CPU time), {k} visual geometry": statistics.median(v) for k, v in rtf.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--frames", type=int, default=20)
    parser.add_argument("--sizes", nargs="+", default=["1280x720", "640x360"])
    parser.add_argument("--duration", type=float, default=4.0)
    parser.add_argument(
        "--cases", nargs="+", choices=("render", "run", "physics"), default=["render", "run", "physics"]
    )
    parser.add_argument("--repeat", type=int, default=9, help="runs of each physics case")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes]
    results = {"backend": gl_backend()}
    if "render" in args.cases:
        results.update(frame_costs(sizes, args.frames))
    if "run" in args.cases:
        results.update(run_cost(args.duration))
    if "physics" in args.cases:
        results.update(physics_cost(args.repeat))
    results["load average"] = os.getloadavg()
    width = max(len(k) for k in results)
    for k, v in results.items():
        print(f"{k:<{width}}  {v:.3g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
