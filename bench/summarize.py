#!/usr/bin/env python3
"""CSV from hm_bench -> Markdown tables, scaling CSV and a gnuplot PNG.

usage: summarize.py RESULTS.csv OUT_PREFIX [--title TEXT] [--device-file device.txt]
writes OUT_PREFIX.md, OUT_PREFIX-scaling.csv and (if gnuplot is installed) OUT_PREFIX-scaling.png
"""
import csv, os, subprocess, sys
from collections import OrderedDict, defaultdict

def f(x): return float(x)

def main():
    args = sys.argv[1:]
    title, device_file = "hm_bench results", None
    if "--title" in args:
        i = args.index("--title"); title = args[i + 1]; del args[i:i + 2]
    if "--device-file" in args:
        i = args.index("--device-file"); device_file = args[i + 1]; del args[i:i + 2]
    src, prefix = args
    rows = list(csv.DictReader(open(src)))
    out = [f"# {title}", ""]
    if device_file and os.path.exists(device_file):
        out += ["```", open(device_file).read().strip(), "```", ""]
    devs = OrderedDict()
    for r in rows: devs[(r["backend"], r["impl"], r["device"])] = 1
    out += ["API device strings:", ""] + [f"- {b} ({i}): {d}" for b, i, d in devs] + [""]

    # ---- scenes ----
    scene = [r for r in rows if r["section"] == "scene"]
    cases = OrderedDict()
    for r in scene: cases.setdefault((r["scene"], r["width"], r["height"], r["backend"]), []).append(r)
    passes = []
    for r in scene:
        if r["pass"] != "total" and r["pass"] not in passes: passes.append(r["pass"])
    if cases:
        src_kinds = sorted(set(r["timer_source"] for r in scene))
        out += ["## Scenes: per-pass GPU time (median ms; total with p10-p90), CPU record+submit, frame, peak memory", "",
                f"GPU timer source: {', '.join(src_kinds)}. CPU = Renderer::render from its start until submit() returned "
                "(graph build, uniform upload, recording, submission), before the wait. Frame = the whole render() call "
                "including the wait for the GPU (submit + wait_idle per frame: no CPU/GPU overlap). Peak memory: Vulkan = "
                "sum of vkAllocateMemory sizes; GL = estimate from buffer and texture storage sizes.", ""]
        hdr = ["scene", "size", "backend"] + passes + ["GPU total (p10-p90)", "CPU median (p10-p90)", "frame median", "peak MiB"]
        out += ["| " + " | ".join(hdr) + " |", "|" + "---|" * len(hdr)]
        for (sc, w, h, be), rs in cases.items():
            byp = {r["pass"]: r for r in rs}
            t = byp.get("total")
            cells = [sc, f"{w}x{h}", be] + [f"{f(byp[p]['gpu_median_ms']):.3f}" if p in byp else "-" for p in passes]
            cells += [f"{f(t['gpu_median_ms']):.3f} ({f(t['gpu_p10_ms']):.3f}-{f(t['gpu_p90_ms']):.3f})",
                      f"{f(t['cpu_median_ms']):.3f} ({f(t['cpu_p10_ms']):.3f}-{f(t['cpu_p90_ms']):.3f})",
                      f"{f(t['frame_median_ms']):.3f}", f"{f(t['peak_mem_mib']):.1f}"]
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
        # Vulkan / GL ratio
        out += ["## Vulkan / GL ratio (medians; < 1 means Vulkan is faster)", "",
                "| scene | size | GPU total vk/gl | CPU vk/gl | frame vk/gl |", "|---|---|---|---|---|"]
        for (sc, w, h, be), rs in cases.items():
            if be != "vulkan": continue
            other = cases.get((sc, w, h, "gl"))
            if not other: continue
            a = {r["pass"]: r for r in rs}["total"]; b = {r["pass"]: r for r in other}["total"]
            ratio = lambda k: f"{f(a[k]) / f(b[k]):.2f}" if f(b[k]) > 0 else "-"
            out.append(f"| {sc} | {w}x{h} | {ratio('gpu_median_ms')} | {ratio('cpu_median_ms')} | {ratio('frame_median_ms')} |")
        out.append("")

    # ---- grid: RHI overhead ----
    grid = [r for r in rows if r["section"] == "grid"]
    if grid:
        out += ["## RHI overhead: the grid through the RHI vs raw Vulkan / raw GL (same draws)", "",
                "CPU = record + submit per frame (RHI: begin_commands .. submit returned; raw Vulkan: vkResetCommandBuffer .. "
                "vkQueueSubmit returned; raw GL: first call .. glFlush returned). GPU = timer around the pass.", "",
                "| backend | case | draws | triangles | CPU rhi | CPU raw | CPU rhi/raw | GPU rhi | GPU raw | GPU rhi/raw |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        g = {}
        for r in grid: g[(r["backend"], r["scene"], r["instances"], r["tris_per_instance"], r["impl"])] = r
        seen = OrderedDict()
        for r in grid: seen[(r["backend"], r["scene"], r["instances"], r["tris_per_instance"])] = 1
        for k in seen:
            a, b = g.get(k + ("rhi",)), g.get(k + ("raw",))
            if not a or not b: continue
            rc = f(a["cpu_median_ms"]) / f(b["cpu_median_ms"]) if f(b["cpu_median_ms"]) > 0 else float("nan")
            rg = f(a["gpu_median_ms"]) / f(b["gpu_median_ms"]) if f(b["gpu_median_ms"]) > 0 else float("nan")
            out.append(f"| {k[0]} | {k[1]} | {a['draws']} | {a['triangles']} | {f(a['cpu_median_ms']):.3f} | {f(b['cpu_median_ms']):.3f} | "
                       f"**{rc:.2f}** | {f(a['gpu_median_ms']):.3f} | {f(b['gpu_median_ms']):.3f} | **{rg:.2f}** |")
        out.append("")

    # ---- scaling ----
    sc = [r for r in rows if r["section"] == "scaling" and r["pass"] == "total"]
    if sc:
        path = prefix + "-scaling.csv"
        with open(path, "w") as fo:
            fo.write("backend,instances,tris_per_instance,triangles,gpu_total_median_ms,gpu_p10_ms,gpu_p90_ms,cpu_median_ms,frame_median_ms,peak_mem_mib\n")
            for r in sc:
                fo.write(",".join([r["backend"], r["instances"], r["tris_per_instance"], r["triangles"], r["gpu_median_ms"],
                                   r["gpu_p10_ms"], r["gpu_p90_ms"], r["cpu_median_ms"], r["frame_median_ms"], r["peak_mem_mib"]]) + "\n")
        w, h = sc[0]["width"], sc[0]["height"]
        out += [f"## Scaling: stress scene at {w}x{h} (GPU total of all passes, median ms)", "",
                f"Data: `{os.path.basename(path)}`; plot: `{os.path.basename(prefix)}-scaling.png`.", "",
                "| backend | instances | tris/instance | triangles | GPU total | CPU | frame | peak MiB |", "|---|---|---|---|---|---|---|---|"]
        for r in sc:
            out.append(f"| {r['backend']} | {r['instances']} | {r['tris_per_instance']} | {r['triangles']} | {f(r['gpu_median_ms']):.3f} | "
                       f"{f(r['cpu_median_ms']):.3f} | {f(r['frame_median_ms']):.3f} | {f(r['peak_mem_mib']):.1f} |")
        out.append("")
        plot(prefix, sc, title)
    open(prefix + ".md", "w").write("\n".join(out) + "\n")
    print("\n".join(out))

def plot(prefix, sc, title):
    # Two series families: vary instances (tris/instance = the most common value), vary tris/instance.
    tcount = defaultdict(int); icount = defaultdict(int)
    for r in sc: tcount[r["tris_per_instance"]] += 1; icount[r["instances"]] += 1
    t0 = max(tcount, key=tcount.get); i0 = max(icount, key=icount.get)
    dat = prefix + "-plot.dat"
    blocks = []
    with open(dat, "w") as fo:
        for vary in ("instances", "tris"):
            for be in ("vulkan", "gl"):
                pts = [r for r in sc if r["backend"] == be and (r["tris_per_instance"] == t0 if vary == "instances" else r["instances"] == i0)]
                pts.sort(key=lambda r: int(r["triangles"]))
                fo.write(f"# {vary} {be}\n")
                for r in pts: fo.write(f"{r['triangles']} {r['gpu_median_ms']} {r['frame_median_ms']} {r['instances']} {r['tris_per_instance']}\n")
                fo.write("\n\n")
                blocks.append((vary, be))
    if subprocess.call(["sh", "-c", "command -v gnuplot >/dev/null"]) != 0:
        print("gnuplot not found: no PNG", file=sys.stderr); return
    png = prefix + "-scaling.png"
    lines = []
    for idx, (vary, be) in enumerate(blocks):
        label = f"{be}: instances vary ({t0} tris each)" if vary == "instances" else f"{be}: tris/instance vary ({i0} instances)"
        dt = 1 if vary == "instances" else 2
        lines.append(f"'{dat}' index {idx} using 1:2 with linespoints dt {dt} lw 2 pt 7 title '{label}'")
    script = f"""set terminal pngcairo size 1100,700 font ',11' noenhanced
set output '{png}'
set title '{title}: GPU time of a frame (all passes) vs triangles per frame'
set logscale xy
set xlabel 'triangles in the scene (each drawn by every shadow cascade, the prepass and the forward pass)'
set ylabel 'GPU ms per frame (median)'
set grid
set key top left
plot {", ".join(lines)}
"""
    r = subprocess.run(["gnuplot"], input=script.encode(), capture_output=True)
    if r.returncode != 0:
        script = script.replace("pngcairo size 1100,700 font ',11'", "png size 1100,700")
        r = subprocess.run(["gnuplot"], input=script.encode(), capture_output=True)
    if r.returncode != 0: print(r.stderr.decode(), file=sys.stderr)
    os.remove(dat) if r.returncode == 0 else None

if __name__ == "__main__":
    main()
