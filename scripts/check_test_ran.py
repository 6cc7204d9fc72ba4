#!/usr/bin/env python3
"""After a ctest run: every registered Catch case that ctest ran must have run, on its device.

Issue 36: a registered test must never pass by matching nothing. tests/support/main.cpp appends
"<device>\\t<case>\\t<ran|skipped: reason>" to $HM_TEST_RAN_LOG for every case a process ran.
This script compares, per device, the cases ctest registered (label 'catch', from
`ctest --show-only=json-v1`) and reported as passed or skipped (ctest's output, e.g. ctest.log)
with the log, and fails on any difference:
  - a registered case that passed but is not in the log (it ran nothing, or something else);
  - a case the log has but that ctest did not register for that device;
  - a case ctest reports skipped without a reason in the log, or logged skipped but passed;
  - a case skipped on every device it is registered on (unsupported everywhere);
  - a case a test binary declares (--list-test-names-only) that is registered on no device.
Skipped cases are counted apart, per device, with their reasons.

Usage: check_test_ran.py BUILD_DIR CTEST_OUTPUT RAN_LOG
       check_test_ran.py --self-test
"""
import json
import os
import re
import subprocess
import sys
import tempfile
from collections import defaultdict

RESULT = re.compile(r"Test\s+#(\d+): (.+?) \.+\s*(\*\*\*)?(Passed|Failed|Skipped|Not Run|Timeout|Exception)")


def unescape_spec(spec):
    """The case name a spec from hm_catch_spec matches: drop each escaping backslash."""
    out, i = [], 0
    while i < len(spec):
        if spec[i] == "\\" and i + 1 < len(spec):
            i += 1
        out.append(spec[i])
        i += 1
    return "".join(out)


def registered_cases(ctest_json):
    """{ctest name: (device, case, executable)} for the tests labelled 'catch'."""
    out = {}
    for t in ctest_json.get("tests", []):
        props = {p["name"]: p["value"] for p in t.get("properties", [])}
        labels = props.get("LABELS", [])
        if "catch" not in labels:
            continue
        env = dict(e.split("=", 1) for e in props.get("ENVIRONMENT", []) if "=" in e)
        cmd = t.get("command", [])
        if len(cmd) < 2:
            continue
        out[t["name"]] = (env.get("HM_TEST_BACKEND", "-"), unescape_spec(cmd[1]), cmd[0])
    return out


def ctest_results(text):
    """{ctest name: result word} from ctest's output."""
    res = {}
    for m in RESULT.finditer(text):
        res[m.group(2)] = m.group(4)
    return res


def ran_log(text):
    """{(device, case): [result, ...]} from $HM_TEST_RAN_LOG."""
    log = defaultdict(list)
    for line in text.splitlines():
        parts = line.split("\t")
        if len(parts) == 3:
            log[(parts[0], parts[1])].append(parts[2])
    return log


def check(registered, results, log, binary_cases):
    """Returns (problems, summary lines)."""
    problems = []
    skipped = defaultdict(list)
    optional = defaultdict(set)
    checked = 0
    expected = set()
    per_case_devices = defaultdict(set)
    per_case_skips = defaultdict(set)
    for test, (device, case, exe) in registered.items():
        expected.add((device, case))
        per_case_devices[(exe, case)].add(device)
        result = results.get(test)
        if result not in ("Passed", "Skipped"):
            continue  # failed or not run in this invocation: ctest itself reports it
        checked += 1
        entries = log.get((device, case), [])
        if not entries:
            problems.append(f"'{test}': ctest says {result}, but the case '{case}' did not run on device '{device}'")
            continue
        skips = [e for e in entries if e.startswith("skipped: ") or e.startswith("skipped-optional: ")]
        if result == "Skipped":
            if not skips:
                problems.append(f"'{test}': ctest says Skipped, but the case logged no reason")
            else:
                kind, reason = skips[0].split(": ", 1)
                skipped[device].append((case, reason))
                if kind == "skipped":
                    per_case_skips[(exe, case)].add(device)
                else:
                    optional[(exe, case)].add(device)
        elif skips:
            problems.append(f"'{test}': logged as skipped ({skips[0]}) but ctest counted it as passed")
    for (device, case), entries in log.items():
        if (device, case) not in expected:
            problems.append(f"the case '{case}' ran on device '{device}', where ctest registered no such test")
    for key, devices in per_case_devices.items():
        if per_case_skips.get(key) and per_case_skips[key] == devices:
            problems.append(f"the case '{key[1]}' is skipped on every device it is registered on ({', '.join(sorted(devices))})")
    for exe, cases in binary_cases.items():
        for case in cases:
            if (exe, case) not in per_case_devices:
                problems.append(f"{os.path.basename(exe)} declares the case '{case}', which is registered on no device")
    summary = [f"check_test_ran: {checked} registered Catch cases checked against the cases that ran"]
    for key, devices in sorted(optional.items()):
        if devices == per_case_devices[key]:
            summary.append(f"  runs on no device here (an optional capability; a GPU has it): {key[1]}")
    for device in sorted(skipped):
        summary.append(f"  skipped with reason on {device}: {len(skipped[device])}")
        for case, reason in skipped[device]:
            summary.append(f"    {case}: {reason}")
    return problems, summary


def list_binary_cases(registered):
    out = {}
    for exe in sorted({exe for (_, _, exe) in registered.values()}):
        p = subprocess.run([exe, "--list-test-names-only"], capture_output=True, text=True)
        out[exe] = [l for l in p.stdout.splitlines() if l.strip()]
    return out


def self_test():
    """The check fails on each kind of difference and passes on agreement."""
    reg = {
        "a [vulkan]": ("vulkan", "a", "bin"),
        "a [gl-egl]": ("gl-egl", "a", "bin"),
        "GTAO is in [0, 1] [vulkan]": ("vulkan", "GTAO is in [0, 1]", "bin"),
    }
    passed = {"a [vulkan]": "Passed", "a [gl-egl]": "Passed", "GTAO is in [0, 1] [vulkan]": "Passed"}
    full = ran_log("vulkan\ta\tran\ngl-egl\ta\tran\nvulkan\tGTAO is in [0, 1]\tran\n")
    cases = {"bin": ["a", "GTAO is in [0, 1]"]}
    failures = []
    checks = [0]

    def expect(name, problems, want_problem):
        checks[0] += 1
        if bool(problems) != want_problem:
            failures.append(f"{name}: problems {problems}")

    expect("agreement passes", check(reg, passed, full, cases)[0], False)
    # The bug issue 36 found: the spec matched nothing, ctest said Passed.
    missing = ran_log("vulkan\ta\tran\ngl-egl\ta\tran\n")
    expect("a registered case that did not run fails", check(reg, passed, missing, cases)[0], True)
    wrong_device = ran_log("vulkan\ta\tran\nvulkan\ta\tran\nvulkan\tGTAO is in [0, 1]\tran\n")
    expect("a case run on the wrong device fails", check(reg, passed, wrong_device, cases)[0], True)
    extra = dict(cases, bin=cases["bin"] + ["unregistered"])
    expect("a declared case registered nowhere fails", check(reg, passed, full, extra)[0], True)
    skipped_all = {"a [vulkan]": "Skipped", "a [gl-egl]": "Skipped", "GTAO is in [0, 1] [vulkan]": "Passed"}
    skip_log = ran_log("vulkan\ta\tskipped: no 8x\ngl-egl\ta\tskipped: no 8x\nvulkan\tGTAO is in [0, 1]\tran\n")
    expect("a case skipped everywhere fails", check(reg, skipped_all, skip_log, cases)[0], True)
    skipped_one = {"a [vulkan]": "Skipped", "a [gl-egl]": "Passed", "GTAO is in [0, 1] [vulkan]": "Passed"}
    one_log = ran_log("vulkan\ta\tskipped: no 8x\ngl-egl\ta\tran\nvulkan\tGTAO is in [0, 1]\tran\n")
    problems, summary = check(reg, skipped_one, one_log, cases)
    expect("a case skipped with a reason on one device passes", problems, False)
    if not any("no 8x" in l for l in summary):
        failures.append("the skip reason is not in the summary")
    expect("a skip without a reason fails", check(reg, skipped_one, full, cases)[0], True)
    opt_log = ran_log("vulkan\ta\tskipped-optional: no 8x\ngl-egl\ta\tskipped-optional: no 8x\nvulkan\tGTAO is in [0, 1]\tran\n")
    problems, summary = check(reg, skipped_all, opt_log, cases)
    expect("an optional capability skipped everywhere passes", problems, False)
    if not any("runs on no device here" in l for l in summary):
        failures.append("an optional capability missing everywhere is not listed")
    text = ("  12/700 Test  #12: GTAO is in [0, 1] [vulkan] ......   Passed    1.00 sec\n"
            "  13/700 Test  #13: a [vulkan] ..........***Skipped   0.10 sec\n")
    if ctest_results(text) != {"GTAO is in [0, 1] [vulkan]": "Passed", "a [vulkan]": "Skipped"}:
        failures.append(f"ctest output parsed as {ctest_results(text)}")
    if unescape_spec(r"GTAO is in \[0\, 1\]") != "GTAO is in [0, 1]":
        failures.append("unescape_spec")
    for f in failures:
        print("self-test FAILED:", f)
    print(f"check_test_ran self-test: {checks[0]} difference checks, 3 parser checks, {len(failures)} misbehaved")
    return 1 if failures else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    if len(sys.argv) != 4:
        print(__doc__)
        return 2
    build, ctest_out, log_path = sys.argv[1:]
    js = subprocess.run(["ctest", "--test-dir", build, "--show-only=json-v1"], capture_output=True, text=True, check=True).stdout
    registered = registered_cases(json.loads(js))
    with open(ctest_out, errors="replace") as f:
        results = ctest_results(f.read())
    log = ran_log(open(log_path, errors="replace").read()) if os.path.exists(log_path) else {}
    problems, summary = check(registered, results, log, list_binary_cases(registered))
    print("\n".join(summary))
    for p in problems:
        print("check_test_ran: FAIL:", p)
    print(f"check_test_ran: {'FAILED, ' + str(len(problems)) + ' problem(s)' if problems else 'ok'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
