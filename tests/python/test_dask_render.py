"""python3 -m himalaya.dask_render (issue 21) on a local cluster of 2 workers on lavapipe: a job
list is sharded over both workers; each image equals the one hm_render --jobs makes of the same
job (byte for byte); a worker that dies on a job is replaced and the job retried and rendered; a
job that kills every worker it meets fails after the bounded attempts; a missing scene fails
alone; a malformed line is an error naming the file and line; the exit status is 1.
Run by ctest with PYTHONPATH=<build>/python and HM_RENDER set."""

import json
import os
import subprocess
import sys
import tempfile
import unittest


class DaskRenderTest(unittest.TestCase):
    def test_local_cluster_of_two(self):
        with tempfile.TemporaryDirectory() as tmp:
            jobs = os.path.join(tmp, "jobs.jsonl")
            good = []
            for k, extra in enumerate([{}, {"debug_mode": "normals"}, {"exposure": 2}, {"camera": 0, "tonemap": "hill"},
                                       {"debug_mode": "base-color"}, {"exposure": 0.5}]):
                good.append(dict({"id": "g%d" % k, "size": [40, 24], "quality": "low", "output": os.path.join(tmp, "g%d.png" % k)}, **extra))
            lines = [json.dumps(j) for j in good]
            lines.append(json.dumps({"id": "crash-once", "size": [40, 24], "quality": "low", "output": os.path.join(tmp, "c1.png")}))
            lines.append(json.dumps({"id": "crash-always", "size": [40, 24], "output": os.path.join(tmp, "c2.png")}))
            lines.append(json.dumps({"id": "missing", "scene": os.path.join(tmp, "missing.glb"), "output": os.path.join(tmp, "m.png")}))
            lines.append('{"id": "broken", ')
            with open(jobs, "w") as f:
                f.write("\n".join(lines) + "\n")
            markers = os.path.join(tmp, "markers")
            os.mkdir(markers)
            env = dict(os.environ)
            # crash-once dies on its first attempt; crash-always on every attempt (2 = 1 + --retries).
            env["HM_DASK_TEST_CRASH"] = "crash-once:1:%s,crash-always:99:%s" % (markers, markers)
            proc = subprocess.run([sys.executable, "-m", "himalaya.dask_render", jobs, "--workers", "2", "--retries", "1"],
                                  env=env, capture_output=True, text=True, timeout=120)
            self.assertEqual(proc.returncode, 1, proc.stderr)
            with open(os.path.join(tmp, "jobs.manifest.jsonl")) as f:
                recs = [json.loads(line) for line in f]
            self.assertEqual([r["id"] for r in recs], [j["id"] for j in good] + ["crash-once", "crash-always", "missing", "job-10"])
            by = {r["id"]: r for r in recs}
            for j in good:
                self.assertEqual(by[j["id"]]["status"], "ok", by[j["id"]])
                self.assertTrue(os.path.isfile(j["output"]))
            # Sharded: both worker processes rendered jobs.
            self.assertGreaterEqual(len({r["worker_pid"] for r in recs if r["status"] == "ok"}), 2)
            # The worker that died was replaced and the job it held rendered on the next attempt.
            self.assertEqual(by["crash-once"]["status"], "ok", by["crash-once"])
            self.assertEqual(by["crash-once"]["attempts"], 2)
            self.assertEqual(sorted(os.listdir(markers)), ["crash-always.0", "crash-always.1", "crash-once.0"])
            self.assertIn("2 worker(s) alive after the batch", proc.stderr)
            # A job that kills every worker it meets fails after 1 + --retries attempts, no more.
            self.assertEqual(by["crash-always"]["status"], "failed")
            self.assertEqual(by["crash-always"]["attempts"], 2)
            self.assertIn("KilledWorker", by["crash-always"]["error"])
            self.assertFalse(os.path.exists(os.path.join(tmp, "c2.png")))
            self.assertEqual(by["missing"]["status"], "failed")
            self.assertIn("missing.glb: file not found", by["missing"]["error"])
            self.assertEqual(by["job-10"]["status"], "invalid")
            self.assertTrue(by["job-10"]["error"].startswith(jobs + ":10: not valid JSON"), by["job-10"]["error"])

            # The same jobs through hm_render --jobs: the same bytes.
            ref_jobs = os.path.join(tmp, "ref.jsonl")
            with open(ref_jobs, "w") as f:
                for j in good:
                    f.write(json.dumps(dict(j, output=j["output"] + ".ref.png")) + "\n")
            subprocess.run([os.environ["HM_RENDER"], "--jobs", ref_jobs], check=True, capture_output=True)
            for j in good:
                with open(j["output"], "rb") as a, open(j["output"] + ".ref.png", "rb") as b:
                    self.assertEqual(a.read(), b.read(), j["id"])


if __name__ == "__main__":
    unittest.main()
