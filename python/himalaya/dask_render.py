"""Fan a job list out over Dask's distributed scheduler (issue 21).

    python3 -m himalaya.dask_render jobs.jsonl [--scheduler tcp://HOST:8786] [--workers N] [--gpu]

Each worker process holds one warm himalaya.Renderer (created on its first job, kept for every
later one); each job (one line of jobs.jsonl, hm_render --jobs's format) is one task. A worker
renders into a private temporary directory and returns the record and the bytes of its outputs;
the client writes them to the paths the job names (each file atomically) and writes the
manifest, so workers on other machines need no shared file system. A job that fails is tried
again up to --retries times; a worker that dies is replaced (by its nanny) and its job counts one
attempt. Without --scheduler a local cluster of --workers processes is started. --gpu makes each
task ask for the worker resource GPU=1 (workers started with --resources GPU=1, one a GPU);
without it a worker renders on whatever device its --backend opens (one CPU device). The worker's
environment can pick its device: HM_BACKEND, HM_GL_CONTEXT and HM_ADAPTER override the client's.
docs/batch.md has the multi-machine set-up.
"""

import argparse
import json
import os
import sys
import tempfile
import threading
import time

_lock = threading.Lock()
_renderers = {}


def _device(device):
    """The client's device options with the worker's environment over them."""
    d = dict(device)
    for key, env in (("backend", "HM_BACKEND"), ("gl_context", "HM_GL_CONTEXT"), ("adapter", "HM_ADAPTER")):
        if os.environ.get(env):
            d[key] = os.environ[env]
    return d


def _renderer(device):
    import himalaya

    key = json.dumps(device, sort_keys=True)
    with _lock:
        if key not in _renderers:
            _renderers[key] = himalaya.Renderer(**device)
        return _renderers[key]


def _test_crash(job_id):
    """Test hook (tests/python/test_dask_render.py): HM_DASK_TEST_CRASH="ID:N:DIR[,...]" makes the
    worker process die on job ID's first N attempts (counted by marker files in DIR)."""
    for spec in filter(None, os.environ.get("HM_DASK_TEST_CRASH", "").split(",")):
        crash_id, times, marker_dir = spec.split(":", 2)
        if crash_id != job_id:
            continue
        done = len([f for f in os.listdir(marker_dir) if f.startswith(job_id + ".")])
        if done < int(times):
            open(os.path.join(marker_dir, "%s.%d" % (job_id, done)), "w").close()
            os._exit(17)


def render_job(job, where, device):
    """The task: renders one job on this worker's warm renderer; returns (record, {path: bytes})."""
    import himalaya

    _test_crash(job.get("id", ""))
    d = _device(device)
    r = _renderer(d)
    with tempfile.TemporaryDirectory(prefix="hm-dask-") as tmp:
        # The outputs go to a private directory first; the client writes them where the job says.
        local = dict(job)
        wanted = {}
        for key in ("output", "exr"):
            if key in job:
                local[key] = os.path.join(tmp, "%s.%s" % (key, "png" if key == "output" else "exr"))
                wanted[local[key]] = job[key]
        try:
            rec = r.run_job(local, where)
        except himalaya.UsageError as e:
            return {"id": job.get("id", where), "where": where, "status": "invalid", "error": str(e), "outputs": []}, {}
        files = {}
        for out in rec.get("outputs", []):
            with open(out["path"], "rb") as f:
                files[wanted[out["path"]]] = f.read()
            out["path"] = wanted[out["path"]]
        rec["worker_device"] = r.device["name"]
        rec["worker_pid"] = os.getpid()
        return rec, files


def _write_atomic(path, data):
    parent = os.path.dirname(path) or "."
    os.makedirs(parent, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", dir=parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def read_jobs(path):
    """(job dict, "FILE:LINE") for each line, or a record of status "invalid" for a line that
    is not one JSON object."""
    jobs = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            where = "%s:%d" % (path, n)
            try:
                job = json.loads(line)
                if not isinstance(job, dict):
                    raise ValueError("expected one JSON object on the line, got %s" % type(job).__name__)
            except ValueError as e:
                jobs.append(({"id": "job-%d" % n, "where": where, "status": "invalid",
                              "error": "%s: not valid JSON: %s" % (where, e), "outputs": []}, where))
                continue
            job.setdefault("id", "job-%d" % n)
            job.setdefault("output", "out/%s.png" % job["id"])
            jobs.append((job, where))
    return jobs


def run(jobs_file, client, device, manifest, retries=1, gpu=False, log=sys.stderr):
    """Renders every job of `jobs_file` through `client`; writes the outputs and the manifest.
    Returns the records in file order."""
    from distributed import as_completed

    # By reference to the importable module (under -m this file is __main__, which workers lack).
    from himalaya.dask_render import render_job as task

    entries = read_jobs(jobs_file)
    records = [None] * len(entries)
    resources = {"GPU": 1} if gpu else None
    attempts = {}
    futures = {}

    def submit(i):
        job, where = entries[i]
        attempts[i] = attempts.get(i, 0) + 1
        f = client.submit(task, job, where, device, key="hm-%s-%d-%d" % (job["id"], i, attempts[i]),
                          resources=resources, pure=False)
        futures[f.key] = i
        return f

    # No more jobs in flight than the cluster has threads (one a worker process here), so each
    # worker holds at most the job it renders and a dying worker takes only that one down.
    def slots():
        return max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))

    waiting = []
    for i, (job, where) in enumerate(entries):
        if job.get("status") == "invalid":
            records[i] = job
            print("[%s] invalid: %s" % (job["id"], job["error"]), file=log)
        else:
            waiting.append(i)
    waiting.reverse()
    done = sum(r is not None for r in records)
    start = time.time()
    queue = as_completed([submit(waiting.pop()) for _ in range(min(slots(), len(waiting)))])
    for f in queue:
        i = futures.pop(f.key)
        job, where = entries[i]
        try:
            rec, files = f.result()
        except Exception as e:  # the worker died (KilledWorker) or the task raised
            rec, files = {"id": job["id"], "where": where, "status": "failed", "outputs": [],
                          "error": "%s: %s" % (type(e).__name__, e)}, {}
        if rec["status"] == "failed" and attempts[i] <= retries:
            print("[%s] attempt %d failed (%s); retrying" % (job["id"], attempts[i], rec["error"]), file=log)
            waiting.append(i)
        else:
            for path, data in files.items():
                _write_atomic(path, data)
            rec["attempts"] = attempts[i]
            records[i] = rec
            done += 1
            print("[%d/%d] %s: %s%s" % (done, len(entries), job["id"], rec["status"],
                                        (": " + rec["error"]) if rec.get("error") else " -> " + ", ".join(files)), file=log)
        while waiting and len(futures) < slots():
            queue.add(submit(waiting.pop()))
    elapsed = time.time() - start
    text = "".join(json.dumps(r) + "\n" for r in records)
    _write_atomic(manifest, text.encode())
    ok = sum(r["status"] == "ok" for r in records)
    print("dask_render: %d of %d jobs succeeded in %.2f s (%.2f jobs/s); manifest %s"
          % (ok, len(records), elapsed, ok / elapsed if elapsed > 0 else 0.0, manifest), file=log)
    return records


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m himalaya.dask_render", description=__doc__.split("\n\n")[0])
    p.add_argument("jobs", help="job list, one JSON object a line (hm_render --jobs's format)")
    p.add_argument("--scheduler", help="address of a running scheduler (tcp://HOST:8786); default: a local cluster")
    p.add_argument("--workers", type=int, default=2, help="local cluster's worker processes (default 2)")
    p.add_argument("--gpu", action="store_true", help="tasks ask for the worker resource GPU=1 (local workers get GPU=1 each)")
    p.add_argument("--backend", default="vulkan", help="vulkan or gl (a worker's HM_BACKEND overrides)")
    p.add_argument("--gl-context", help="osmesa or egl")
    p.add_argument("--adapter", help="device-name filter")
    p.add_argument("--retries", type=int, default=1, help="further attempts of a failed job (default 1)")
    p.add_argument("--manifest", help="default: the job file's name + .manifest.jsonl")
    a = p.parse_args(argv)
    if a.workers < 1 or a.retries < 0:
        p.error("--workers must be at least 1 and --retries at least 0")
    if not os.path.isfile(a.jobs):
        print("dask_render: error: %s: cannot read the job list" % a.jobs, file=sys.stderr)
        return 1
    manifest = a.manifest or os.path.splitext(a.jobs)[0] + ".manifest.jsonl"
    device = {"backend": a.backend, "gl_context": a.gl_context, "adapter": a.adapter}

    import dask
    from distributed import Client, LocalCluster

    if a.scheduler:
        client = Client(a.scheduler)
        cluster = None
    else:
        # A worker that dies while rendering a job fails that attempt at once (KilledWorker):
        # the retries are ours, counted in the manifest.
        dask.config.set({"distributed.scheduler.allowed-failures": 0})
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               resources={"GPU": 1} if a.gpu else None)
        client = Client(cluster)
    try:
        records = run(a.jobs, client, device, manifest, a.retries, a.gpu)
        if cluster is not None:
            # A worker that died was replaced by its nanny: wait for it, so the cluster is
            # closed whole (and the count below says so).
            try:
                client.wait_for_workers(a.workers, timeout=180)
            except Exception as e:  # distributed's TimeoutError: report, the results are written
                print("dask_render: warning: %s" % e, file=sys.stderr)
            print("dask_render: %d worker(s) alive after the batch" % len(client.scheduler_info()["workers"]), file=sys.stderr)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return 0 if all(r["status"] == "ok" for r in records) else 1


if __name__ == "__main__":
    sys.exit(main())
