// hm_compare's driver of the Khronos glTF Sample Viewer: renders a list of jobs in one headless
// Chromium (WebGL2 on SwiftShader), so that each environment is prefiltered once and reused for
// every model after it. Usage: node sample_viewer.mjs JOBS.json
//
// JOBS.json: {"width", "height", "chromium", "timeout_s", "load_timeout_s", "environment_timeout_s",
//   "jobs": [{"id", "model", "environment" (an .hdr path or null), "ibl", "tonemap",
//             "environment_rotation", "camera": {"camera_to_world": [16], "yfov", "znear", "zfar"},
//             "renders": [{"output", "clear": [r, g, b]}]}]}
// One JSON line per job on stdout: {"id", "status": "ok"|"error", "error"?, "seconds"}.
// The page, the engine and the files are served from 127.0.0.1 only; every other request the
// browser makes is refused and named on stderr. The browser is always shut down: on success, on
// a failed job, on a hang (timeout_s for the whole run, load_timeout_s per model,
// environment_timeout_s per environment) and on a signal.
// Exit status: 0 every job rendered, 1 a job failed, 3 the browser failed or the run timed out,
// 2 bad arguments.
import { spawn } from "node:child_process";
import fs from "node:fs";
import http from "node:http";
import net from "node:net";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { encode as encodePng } from "fast-png";
import puppeteer from "puppeteer-core";

const here = path.dirname(fileURLToPath(import.meta.url));
const log = (msg) => process.stderr.write(`[sample-viewer] ${msg}\n`);

class Timeout extends Error {}
function within(promise, seconds, what) {
    let timer;
    const limit = new Promise((_, reject) => {
        timer = setTimeout(() => reject(new Timeout(`${what}: no answer within ${seconds} s`)), seconds * 1000);
    });
    return Promise.race([promise, limit]).finally(() => clearTimeout(timer));
}

const mime = {
    ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript", ".wasm": "application/wasm",
    ".gltf": "model/gltf+json", ".glb": "model/gltf-binary", ".bin": "application/octet-stream",
    ".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".webp": "image/webp",
    ".ktx2": "image/ktx2", ".hdr": "image/vnd.radiance",
};

// The engine asks for its sheen albedo table (E(NdotV, sheenRoughness) in red) at
// assets/images/lut_sheen_E.png, which its npm package does not ship. It gets Himalaya's table
// (renderer/foundations/src/sheen_albedo_table.h, 16 x 16, made by scripts/gen_sheen_albedo.py). The engine
// (1.1.0) fetches it but never uploads it (its texture is marked initialized like the generated LUTs), so
// it samples as 0 and the viewer's base under a sheen is never scaled: a defect the report names.
function sheenLut() {
    const table = "renderer/foundations/src/sheen_albedo_table.h";
    const text = fs.readFileSync(path.join(here, "../..", table), "utf8");
    const values = [...text.slice(text.indexOf("{")).matchAll(/([0-9.]+)f/g)].map((m) => Number(m[1]));
    if (values.length !== 256) throw new Error(`${table}: expected 256 values, found ${values.length}`);
    const data = new Uint8Array(256 * 4);
    values.forEach((e, k) => { data.set([Math.round(255 * Math.min(e, 1)), 0, 0, 255], 4 * k); });
    return Buffer.from(encodePng({ width: 16, height: 16, data, channels: 4, depth: 8 }));
}

// Serves /page.html, /engine/... (the npm package's dist/) and /files/N/... (the folder of the
// N-th model or environment); nothing else, and nothing outside those folders. A named pipe is
// streamed like a file (so a source that never ends is a load that hangs, as the test makes one).
function serve(roots) {
    const engine = path.join(here, "node_modules/@khronosgroup/gltf-viewer/dist");
    const server = http.createServer((req, res) => {
        const url = new URL(req.url, "http://127.0.0.1");
        const parts = decodeURIComponent(url.pathname).split("/").filter(Boolean);
        let base = null, rest = [];
        if (parts[0] === "page.html" && parts.length === 1) { base = here; rest = ["page.html"]; }
        else if (url.pathname === "/assets/images/lut_sheen_E.png") {
            // An error here is the request's (named on stderr, the engine sees a 500), never the server's.
            try { res.writeHead(200, { "Content-Type": "image/png" }).end(sheenLut()); }
            catch (e) { log(`error: the sheen table: ${e.message}`); res.writeHead(500).end(); }
            return;
        }
        else if (parts[0] === "engine") { base = engine; rest = parts.slice(1); }
        else if (parts[0] === "files" && roots[Number(parts[1])] !== undefined) { base = roots[Number(parts[1])]; rest = parts.slice(2); }
        const file = base && path.resolve(base, ...rest);
        if (!file || !file.startsWith(path.resolve(base) + path.sep) || !fs.existsSync(file) || !(fs.statSync(file).isFile() || fs.statSync(file).isFIFO())) {
            if (url.pathname !== "/favicon.ico") log(`not served (404): ${url.pathname}`);
            res.writeHead(404).end();
            return;
        }
        res.writeHead(200, { "Content-Type": mime[path.extname(file).toLowerCase()] || "application/octet-stream" });
        if (fs.statSync(file).isFIFO()) {
            // Read without blocking a thread of the pool (which would keep the process from exiting).
            const pipe = new net.Socket({ fd: fs.openSync(file, fs.constants.O_RDONLY | fs.constants.O_NONBLOCK), readable: true });
            pipe.pipe(res);
            res.on("close", () => pipe.destroy());
        } else {
            fs.createReadStream(file).pipe(res);
        }
    });
    return new Promise((resolve) => server.listen(0, "127.0.0.1", () => resolve(server)));
}

async function main() {
    if (process.argv.length !== 3) {
        process.stderr.write("usage: node sample_viewer.mjs JOBS.json\n");
        return 2;
    }
    const spec = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
    const jobs = spec.jobs || [];
    // Each model's and environment's folder is one served root; the page names files under it.
    const roots = [];
    const urlOf = (file) => {
        const dir = path.dirname(path.resolve(file));
        let i = roots.indexOf(dir);
        if (i < 0) { roots.push(dir); i = roots.length - 1; }
        return `/files/${i}/${encodeURIComponent(path.basename(file))}`;
    };
    for (const j of jobs) {
        j.model_url = urlOf(j.model);
        if (j.environment) j.environment_url = urlOf(j.environment);
    }
    const server = await serve(roots);
    const origin = `http://127.0.0.1:${server.address().port}`;

    let browser = null, chrome = null;
    let status = 0;
    const shutdown = async () => {
        // The driver ends only once the browser process has ended: Browser.close and SIGKILL
        // both return before the process is gone.
        const running = chrome && chrome.exitCode === null && chrome.signalCode === null;
        const exited = running ? new Promise((resolve) => chrome.once("exit", resolve)) : null;
        if (browser) {
            const b = browser;
            browser = null;
            await within(b.close(), 10, "closing the browser").catch(() => {});
        }
        if (chrome && chrome.exitCode === null && chrome.signalCode === null) chrome.kill("SIGKILL");
        if (exited) await within(exited, 10, "the browser's exit").catch(() => {});
        server.close();
    };
    for (const sig of ["SIGINT", "SIGTERM", "SIGHUP"])
        process.on(sig, () => { log(`${sig}: shutting the browser down`); shutdown().finally(() => process.exit(3)); });
    const overall = setTimeout(() => {
        log(`the whole run took longer than ${spec.timeout_s} s: the browser is shut down`);
        shutdown().finally(() => process.exit(3));
    }, (spec.timeout_s || 900) * 1000);

    try {
        const exe = spec.chromium || "/usr/bin/chromium";
        if (!fs.existsSync(exe)) throw new Error(`${exe}: no Chromium there (apt-get install chromium, or set HM_CHROMIUM)`);
        const userDir = fs.mkdtempSync(path.join(process.env.TMPDIR || "/tmp", "hm-compare-chromium-"));
        // Started by hand (not puppeteer.launch) so that its process is ours to kill whatever
        // the DevTools connection does.
        chrome = spawn(exe, [
            "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--ignore-gpu-blocklist", "--force-color-profile=srgb", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run", "--no-default-browser-check",
            "--disable-extensions", "--disable-features=Translate,MediaRouter,OptimizationHints",
            "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1", "--proxy-server=127.0.0.1:9",
            "--proxy-bypass-list=127.0.0.1", "--remote-debugging-port=0", `--user-data-dir=${userDir}`,
            "about:blank",
        ], { stdio: ["ignore", "ignore", "pipe"] });
        // Its helper processes may still be writing there for a moment after it ends: retried, and
        // a folder left in TMPDIR is never worth a crash of the driver.
        chrome.on("exit", () => {
            try { fs.rmSync(userDir, { recursive: true, force: true, maxRetries: 10, retryDelay: 100 }); }
            catch (e) { log(`could not remove ${userDir}: ${e.message}`); }
        });
        log(`browser pid ${chrome.pid}`);
        const wsUrl = await within(new Promise((resolve, reject) => {
            let buf = "";
            chrome.stderr.on("data", (d) => {
                buf += d.toString();
                const m = buf.match(/DevTools listening on (ws:\/\/\S+)/);
                if (m) resolve(m[1]);
            });
            chrome.on("exit", (code) => reject(new Error(`Chromium exited (${code}) before it listened: ${buf.slice(-400)}`)));
        }), 60, "starting Chromium");
        browser = await puppeteer.connect({ browserWSEndpoint: wsUrl, protocolTimeout: (spec.environment_timeout_s || 600) * 1000 });
        const page = await browser.newPage();
        await page.setRequestInterception(true);
        page.on("request", (req) => {
            if (req.url().startsWith(origin + "/") || req.url().startsWith("data:")) req.continue();
            else { log(`refused a request to ${req.url()}`); req.abort("blockedbyclient"); }
        });
        const pageErrors = [];
        page.on("pageerror", (e) => pageErrors.push(String(e.message || e)));
        page.on("console", (m) => {
            if (m.type() === "error") pageErrors.push(m.text());
            if (process.env.HM_COMPARE_VERBOSE) log(`page ${m.type()}: ${m.text()}`);
        });
        await within(page.goto(`${origin}/page.html`), 60, "loading the page");
        await within(page.waitForFunction("window.hmReady === true"), 60, "loading the engine");
        const gl = await page.evaluate((w, h) => window.hmInit(w, h), spec.width, spec.height);
        log(`WebGL: ${gl}`);
        // The engine's own start-up notes (no Draco decoder in the package) are no job's error.
        await new Promise((r) => setTimeout(r, 500));
        pageErrors.length = 0;

        let envNow = undefined;
        for (const job of jobs) {
            const t0 = Date.now();
            try {
                // Loader errors surface as page errors or a rejected promise; a hang as a timeout.
                pageErrors.length = 0;
                // The model first, so that a file the engine cannot load fails before any prefilter.
                const info = await within(page.evaluate((u) => window.hmLoadModel(u), job.model_url), spec.load_timeout_s || 60,
                                          `${job.model}: the Sample Viewer's load`);
                if (pageErrors.length) throw new Error(`${job.model}: the Sample Viewer reported: ${pageErrors.join("; ").slice(0, 500)}`);
                const env = job.environment_url || null;
                if (!env && envNow === undefined)
                    throw new Error("the Sample Viewer needs an environment even for punctual light only: give the job one (IBL may stay off)");
                if (env && env !== envNow) {
                    log(`${job.environment}: prefiltering (the Sample Viewer's IBL sampler; minutes on a CPU)`);
                    const t1 = Date.now();
                    await within(page.evaluate((u) => window.hmLoadEnvironment(u), env), spec.environment_timeout_s || 600,
                                 `${job.environment}: the Sample Viewer's environment prefilter`);
                    log(`${job.environment}: ready after ${((Date.now() - t1) / 1000).toFixed(1)} s`);
                    envNow = env;
                }
                for (const r of job.renders) {
                    const url = await within(page.evaluate((j, c) => window.hmRender(j, c), job, r.clear), spec.load_timeout_s || 60,
                                             `${job.model}: the Sample Viewer's frame`);
                    if (pageErrors.length) throw new Error(`${job.model}: the Sample Viewer reported: ${pageErrors.join("; ").slice(0, 500)}`);
                    fs.mkdirSync(path.dirname(r.output), { recursive: true });
                    fs.writeFileSync(r.output, Buffer.from(url.replace(/^data:image\/png;base64,/, ""), "base64"));
                }
                console.log(JSON.stringify({ id: job.id, status: "ok", meshes: info.meshes, seconds: (Date.now() - t0) / 1000 }));
            } catch (e) {
                status = 1;
                let msg = String(e.message || e).split("\n")[0];
                if (!msg.includes(job.model) && !(job.environment && msg.includes(job.environment))) msg = `${job.model}: ${msg}`;
                console.log(JSON.stringify({ id: job.id, status: "error", error: msg, seconds: (Date.now() - t0) / 1000 }));
                // A page that hung cannot take the next job.
                if (e instanceof Timeout) { status = 3; break; }
            }
        }
    } catch (e) {
        log(`error: ${String(e.message || e).split("\n")[0]}`);
        status = 3;
    } finally {
        clearTimeout(overall);
        await shutdown();
    }
    return status;
}

main().then((s) => process.exit(s), (e) => { log(`error: ${e.message || e}`); process.exit(3); });
