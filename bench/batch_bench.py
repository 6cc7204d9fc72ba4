#!/usr/bin/env python3
"""Batch benchmark (issue 21; a benchmark, not a test): the cost of an image rendered by
`hm_render --jobs` (one process, device and scene warm) against one `hm_render` process per
image, at 256x256 and 512x512 on lavapipe (vulkan) and llvmpipe (gl), and the throughput of
`python3 -m himalaya.dask_render` with 1 and 2 local workers on lavapipe.

    python3 bench/batch_bench.py BUILD_DIR OUT_DIR [--images N] [--dask-jobs N]
    python3 bench/batch_bench.py BUILD_DIR OUT_DIR --overlap [--images 16] [--repeats 3] [--devices lavapipe,llvmpipe,swiftshader]

Writes OUT_DIR/results.json and OUT_DIR/results.md. Figures per configuration:
  process/image   wall time of one hm_render process (median of N)
  batch/image     wall time of the whole hm_render --jobs run / N (device start included)
  warm job        median manifest total_ms of jobs 2..N (load, upload, frame, readback, PNG, write)
  frame           median manifest render_ms of jobs 2..N (the renderer's frame, waited for)
The issue's criterion: warm job within 1.5x of frame.

--overlap (issue 29): images per second of one `hm_render --jobs` run of N jobs (default 16) at
256x256 and 512x512, with the default overlap (job N's wait, readback, PNG encoding and write
while job N+1 renders) and with --no-overlap, each configuration run --repeats times, the two
modes alternating so load changes on a shared machine hit both. images/s = N / the batch's job
phase (its "jobs ... ms" summary: device creation excluded); also per whole process. Writes
OUT_DIR/overlap.json and OUT_DIR/overlap.md.
"""

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

LAVAPIPE = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json"


def run(args, env):
    t = time.perf_counter()
    subprocess.run(args, check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def bench_device(render, backend, size, n, tmp, env):
    """Per-process and batch figures for one device and size."""
    w = "%dx%d" % (size, size)
    base = [render, "--backend", backend, "--quality", "high"]
    # Exposures differ per image so no two jobs are the same work item (same scene: it stays warm).
    per_process = [run(base + ["--size", w, "--exposure", str(1 + k / 10), "-o", os.path.join(tmp, "p%d.png" % k)], env) for k in range(n)]
    jobs = os.path.join(tmp, "jobs-%s-%d.jsonl" % (backend, size))
    with open(jobs, "w") as f:
        for k in range(n):
            f.write(json.dumps({"id": "j%d" % k, "size": [size, size], "exposure": 1 + k / 10, "output": os.path.join(tmp, "b%d.png" % k)}) + "\n")
    manifest = jobs + ".manifest"
    batch_s = run(base + ["--jobs", jobs, "--manifest", manifest], env)
    with open(manifest) as f:
        recs = [json.loads(line) for line in f]
    assert all(r["status"] == "ok" for r in recs), recs
    warm = recs[1:]
    return {
        "device": backend,
        "size": size,
        "images": n,
        "process_per_image_ms": 1e3 * statistics.median(per_process),
        "batch_per_image_ms": 1e3 * batch_s / n,
        "batch_wall_ms": 1e3 * batch_s,
        "first_job_ms": recs[0]["ms"]["total"],
        "warm_job_ms": statistics.median(r["ms"]["total"] for r in warm),
        "frame_ms": statistics.median(r["ms"]["render"] for r in warm),
        "warm_parts_ms": {k: statistics.median(r["ms"][k] for r in warm) for k in ("load", "upload", "render", "readback", "write")},
    }


def bench_dask(build, workers, n, size, tmp, env):
    jobs = os.path.join(tmp, "dask-%d.jsonl" % workers)
    with open(jobs, "w") as f:
        for k in range(n):
            f.write(json.dumps({"id": "d%d" % k, "size": [size, size], "exposure": 1 + k / 10, "output": os.path.join(tmp, "d%d-%d.png" % (workers, k))}) + "\n")
    e = dict(env, PYTHONPATH=os.path.join(build, "python"))
    t = time.perf_counter()
    p = subprocess.run(["/usr/bin/python3", "-m", "himalaya.dask_render", jobs, "--workers", str(workers)], env=e, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    line = [l for l in p.stderr.splitlines() if "jobs succeeded in" in l][-1]
    run_s = float(line.split(" succeeded in ")[1].split(" s")[0])
    return {"workers": workers, "jobs": n, "size": size, "run_s": run_s, "jobs_per_s": n / run_s, "wall_with_cluster_start_s": wall}


DEVICES = {
    "lavapipe": (["--backend", "vulkan"], {"VK_ICD_FILENAMES": LAVAPIPE}),
    "llvmpipe": (["--backend", "gl", "--gl-context", "egl"], {}),
    "swiftshader": (["--backend", "vulkan"], {"VK_ICD_FILENAMES": "/usr/lib/chromium/vk_swiftshader_icd.json"}),
}


def overlap_run(render, device, size, n, overlap, tmp, env, k, quality):
    args, extra = DEVICES[device]
    jobs = os.path.join(tmp, "ov-%s-%d-%d-%d.jsonl" % (device, size, overlap, k))
    d = os.path.join(tmp, "ov-%s-%d-%d-%d" % (device, size, overlap, k))
    with open(jobs, "w") as f:
        for j in range(n):
            f.write(json.dumps({"id": "j%d" % j, "size": [size, size], "exposure": 1 + j / 10, "output": os.path.join(d, "j%d.png" % j)}) + "\n")
    manifest = jobs + ".manifest"
    cmd = [render] + args + ["--quality", quality, "--jobs", jobs, "--manifest", manifest] + ([] if overlap else ["--no-overlap"])
    t = time.perf_counter()
    p = subprocess.run(cmd, env=dict(env, **extra), capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (" ".join(cmd), p.returncode, p.stderr[-2000:]))
    line = [l for l in p.stderr.splitlines() if l.startswith("batch: ")][-1]
    jobs_ms = float(re.search(r", jobs ([0-9.]+) ms", line).group(1))
    with open(manifest) as f:
        recs = [json.loads(l) for l in f]
    assert len(recs) == n and all(r["status"] == "ok" for r in recs), recs
    sums = {k: sum(r["ms"][k] for r in recs[1:]) / (n - 1) for k in ("render", "readback", "write", "total")}
    return {"jobs_ms": jobs_ms, "wall_ms": 1e3 * wall, "warm_parts_ms": sums,
            "checksums": [r["outputs"][0]["fnv1a64"] for r in recs]}


def overlap_main(a, render, env):
    results = {"machine": "%s, %d cores, load average before %s" % (platform.platform(), os.cpu_count(), os.getloadavg()),
               "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "images": a.images, "repeats": a.repeats, "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        for device in a.devices.split(","):
            for size in (256, 512):
                runs = {True: [], False: []}
                for k in range(a.repeats):
                    for overlap in ((True, False) if k % 2 == 0 else (False, True)):
                        runs[overlap].append(overlap_run(render, device, size, a.images, overlap, tmp, env, k, a.quality))
                same = all(r["checksums"] == runs[True][0]["checksums"] for r in runs[True] + runs[False])
                case = {"device": device, "size": size, "same_images": same}
                for overlap, name in ((True, "overlap"), (False, "sequential")):
                    rs = runs[overlap]
                    case[name] = {
                        "images_per_s": statistics.median(a.images / (r["jobs_ms"] / 1e3) for r in rs),
                        "images_per_s_process": statistics.median(a.images / (r["wall_ms"] / 1e3) for r in rs),
                        "jobs_ms": [round(r["jobs_ms"], 1) for r in rs],
                        "warm_parts_ms": {k: statistics.median(r["warm_parts_ms"][k] for r in rs) for k in ("render", "readback", "write", "total")},
                    }
                print(json.dumps(case), file=sys.stderr)
                results["cases"].append(case)
    results["load_average_after"] = os.getloadavg()
    with open(os.path.join(a.out, "overlap.json"), "w") as f:
        json.dump(results, f, indent=2)
    md = ["# Batch overlap benchmark (bench/batch_bench.py --overlap)", "", "Machine: " + results["machine"],
          "Date: " + results["date"], "Load average after: %s" % (results["load_average_after"],), "",
          "Demo scene, --quality %s, %d jobs a run (exposures differ), median of %d runs a mode, modes alternating." % (a.quality, a.images, a.repeats),
          "images/s over the batch's job phase (device creation excluded); 'process' over the whole hm_render run.",
          "Per-job parts: medians over runs of the mean of jobs 2..N (manifest ms).", "",
          "| device | size | overlap images/s | sequential images/s | ratio | process ratio | render / readback / write ms (overlap) | (sequential) | same images |",
          "| --- | ---: | ---: | ---: | ---: | ---: | --- | --- | --- |"]
    for c in results["cases"]:
        o, q = c["overlap"], c["sequential"]
        parts = lambda x: "%.1f / %.1f / %.1f" % (x["warm_parts_ms"]["render"], x["warm_parts_ms"]["readback"], x["warm_parts_ms"]["write"])
        md.append("| %s | %d | %.2f | %.2f | %.2f | %.2f | %s | %s | %s |" % (
            c["device"], c["size"], o["images_per_s"], q["images_per_s"], o["images_per_s"] / q["images_per_s"],
            o["images_per_s_process"] / q["images_per_s_process"], parts(o), parts(q), "yes" if c["same_images"] else "NO"))
    md.append("")
    with open(os.path.join(a.out, "overlap.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("out")
    p.add_argument("--images", type=int, default=None, help="images a configuration (default 6; --overlap: 16)")
    p.add_argument("--dask-jobs", type=int, default=16)
    p.add_argument("--overlap", action="store_true", help="the overlap benchmark (issue 29) instead")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--quality", default="high", help="--overlap: the jobs' quality preset (default high)")
    p.add_argument("--devices", default="lavapipe,llvmpipe,swiftshader")
    a = p.parse_args()
    render = os.path.join(a.build, "apps", "hm_render")
    env = dict(os.environ, VK_ICD_FILENAMES=LAVAPIPE)
    os.makedirs(a.out, exist_ok=True)
    if a.overlap:
        a.images = a.images or 16
        overlap_main(a, render, env)
        return
    a.images = a.images or 6
    results = {"machine": "%s, %d cores, load average before %s" % (platform.platform(), os.cpu_count(), os.getloadavg()),
               "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "batch": [], "dask": []}
    with tempfile.TemporaryDirectory() as tmp:
        for backend in ("vulkan", "gl"):
            for size in (256, 512):
                r = bench_device(render, backend, size, a.images, tmp, env)
                print(json.dumps(r), file=sys.stderr)
                results["batch"].append(r)
        for workers in (1, 2):
            r = bench_dask(a.build, workers, a.dask_jobs, 256, tmp, env)
            print(json.dumps(r), file=sys.stderr)
            results["dask"].append(r)
    results["load_average_after"] = os.getloadavg()
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(results, f, indent=2)
    name = {"vulkan": "lavapipe (vulkan)", "gl": "llvmpipe (gl, OSMesa)"}
    md = ["# Batch benchmark (bench/batch_bench.py)", "", "Machine: " + results["machine"], "Date: " + results["date"], "",
          "Demo scene, --quality high, %d images per configuration." % a.images, "",
          "| device | size | process/image ms | batch/image ms | first job ms | warm job ms | frame ms | warm job / frame | process / warm job |",
          "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in results["batch"]:
        md.append("| %s | %d | %.0f | %.0f | %.0f | %.1f | %.1f | %.2f | %.1f |" % (
            name[r["device"]], r["size"], r["process_per_image_ms"], r["batch_per_image_ms"], r["first_job_ms"], r["warm_job_ms"],
            r["frame_ms"], r["warm_job_ms"] / r["frame_ms"], r["process_per_image_ms"] / r["warm_job_ms"]))
    md += ["", "| Dask workers | jobs (256x256) | run s | jobs/s | wall with cluster start s |", "| ---: | ---: | ---: | ---: | ---: |"]
    for r in results["dask"]:
        md.append("| %d | %d | %.2f | %.2f | %.1f |" % (r["workers"], r["jobs"], r["run_s"], r["jobs_per_s"], r["wall_with_cluster_start_s"]))
    md.append("")
    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
