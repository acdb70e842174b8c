#!/usr/bin/env python3
"""Runs the command lines of the README as written, so the README and the program agree.

Every line of every ```sh block in README.md is a command (a trailing backslash continues it,
a `#` after a blank starts a comment). Each one either
  - runs as written, in README order, from a scratch folder that looks like the repository
    (scenarios/, worlds/, models/, data/, fuzz/, results/baselines/ and the build folder as
    build/; ../shared/data beside it), and must exit 0 (or the code EXIT below names), or
  - is slow or needs what a test cannot have (listed in SLOW with the reason): then the cheap
    check named there runs instead, with the same files and options where it can.
A command matched by neither list runs, so a new README command is never skipped silently. The
Layout section is checked too: it names every tracked top-level folder, script, doc and benchmark
program, and every path it starts a line with exists.

Usage: readme-commands.py --readme README.md --build BUILD --work DIR [--shared-data DIR] [--list]
Exit 0 when every command did what the README says, 1 otherwise.
"""
import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

# Commands that do not run as written: (regex on the command, reason, check command or None).
# The check runs in the same folder; None means nothing cheap exercises it (the reason says why).
SLOW = [
    (r"^make (demo|test)\b", "the set-up commands: CI runs `make test` itself (.ci/run)", None),
    (r"carbench sweep scenarios/sweeps/barn\.json -j 2", "600 runs, about 10 min",
     "build/src/app/carbench sweep scenarios/sweeps/barn.json --list"),
    (r"carbench sweep scenarios/sweeps/barn_known_map\.json -j 2", "600 runs, about 8 min",
     "build/src/app/carbench sweep scenarios/sweeps/barn_known_map.json --list"),
    (r"carbench sweep scenarios/sweeps/corridors\.json -j 2", "100 runs, about 1 min",
     "build/src/app/carbench sweep scenarios/sweeps/corridors.json --list"),
    (r"carbench sweep scenarios/suites/league\.json -j 2", "300 runs, about 3.5 min",
     "build/src/app/carbench sweep scenarios/suites/league.json --list"),
    (r"carbench report results/sweeps/league$", "needs the league sweep above",
     "build/src/app/carbench validate scenarios/suites/league.json"),
    (r"carbench tune scenarios/standard_track\.json --set controller\.type=mpc", "30 evaluations x 3 seeds, about 1 min",
     "build/src/app/carbench tune scenarios/standard_track.json --set controller.type=mpc "
     "--params controller.lateral_weight=200:20000,controller.rate_weight=0.05:5 --seeds 1,2,3 -j 2 --budget 2 "
     "--set duration_s=2 --out results/tune/standard_track --quiet"),
    (r"carbench sweep results/tune/standard_track/best\.json", "reruns the tuned cases", None),
    (r"carbench sweep \S+ --slurm --shards", "needs a Slurm cluster (tests/batch/slurm runs one)",
     "{cmd} --dry-run"),
    (r"carbench bench --out results/bench", "runs every benchmark program, minutes",
     "build/src/app/carbench bench --out results/bench --filter BM_PhysicsStep --min-time 0.01"),
    (r"^build/bench/bench_(slam|planning)$", "a benchmark program, minutes", "{cmd} --benchmark_list_tests"),
    (r"carbench render scenarios/standard_track\.json --out track\.mp4", "600 frames at 1280x720, about 20 s CPU",
     "{cmd} --fps 2"),
    (r"--png-dir frames", "600 PNG frames", "{cmd} --fps 2"),
    (r"carbench sweep scenarios/sweeps/lag_x_lookahead\.json --video worst", "50 runs and a video",
     "build/src/app/carbench sweep scenarios/sweeps/lag_x_lookahead.json --video worst --list"),
    (r"^LSAN_OPTIONS=.*build-asan/", "needs the sanitizer build (make sanitize)", None),
    (r"carbench-fuzz \S+ --seconds 600", "fuzzes for ten minutes", "{cmd_runs_50}"),
]

# Commands that exit with another code than 0, as the README says.
EXIT = [
    (r"run scenarios/straight_10m_jp61\.json --set estimator\.type=wheel_odometry", 1),
]

# Commands that need the public data sets beside the repository: those naming them, and those
# reading what such a command wrote (the Intel SLAM run and its relations).
NEEDS_SHARED_DATA = [r"\.\./shared/data", r"results/slam/intel", r"intel\.relations"]

TIMEOUT_S = 300


def commands(readme):
    """(line, command) for every command of every sh block."""
    out, block, pending, start = [], False, "", 0
    for number, line in enumerate(open(readme, encoding="utf-8"), 1):
        line = line.rstrip("\n")
        if line.startswith("```"):
            block = line.strip() in ("```sh", "```bash") if not block else False
            continue
        if not block:
            continue
        text = strip_comment(line).strip()
        if not pending:
            start = number
        if text.endswith("\\"):
            pending += text[:-1].strip() + " "
            continue
        pending += text
        if pending.strip():
            out.append((start, pending.strip()))
        pending = ""
    return out


def strip_comment(line):
    """The line without a `#` comment that follows a blank, outside quotes."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            quote = None if c == quote else quote
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i]
    return line


def classify(cmd):
    for pattern, reason, check in SLOW:
        if re.search(pattern, cmd):
            if check is not None:
                check = check.replace("{cmd}", cmd).replace("{cmd_runs_50}", re.sub(r"--seconds 600", "--runs 50", cmd))
            return reason, check
    return None, cmd


def expected_exit(cmd):
    for pattern, code in EXIT:
        if re.search(pattern, cmd):
            return code
    return 0


def scratch(work, source, build, shared):
    """A folder that looks like the repository, beside a ../shared/data."""
    if os.path.exists(work):
        shutil.rmtree(work)
    repo = os.path.join(work, "repo")
    os.makedirs(os.path.join(repo, "results"))
    for name in ("scenarios", "worlds", "models", "data", "fuzz", "docs", "scripts"):
        os.symlink(os.path.join(source, name), os.path.join(repo, name))
    os.symlink(os.path.abspath(build), os.path.join(repo, "build"))
    shutil.copytree(os.path.join(source, "results", "baselines"), os.path.join(repo, "results", "baselines"))
    if shared:
        os.makedirs(os.path.join(work, "shared"))
        os.symlink(os.path.abspath(shared), os.path.join(work, "shared", "data"))
    return repo


def layout_problems(readme, source):
    """What the README's Layout block misses or names wrongly: every tracked top-level entry, every
    script, doc and benchmark program is named, and every path a line starts with exists."""
    text = open(readme, encoding="utf-8").read()
    start = text.index("## Layout")
    block = text[text.index("```", start) + 3:]
    block = block[:block.index("```")]
    tracked = subprocess.run(["git", "ls-files"], cwd=source, capture_output=True, text=True).stdout.split()
    problems = []
    heads = {line.split()[0] for line in block.splitlines() if line.strip() and not line.startswith(" ")}
    for head in sorted(heads):
        if not os.path.exists(os.path.join(source, head)):
            problems.append(f"Layout names {head}, which does not exist")
    for top in sorted({f.split("/")[0] + ("/" if "/" in f else "") for f in tracked}):
        if top not in (".gitignore", "README.md") and not any(h.startswith(top) for h in heads):
            problems.append(f"Layout does not name {top}")
    for f in tracked:
        name = os.path.basename(f)
        named = (f.startswith("scripts/") or (f.startswith("docs/") and f.endswith(".md"))
                 or (f.startswith("bench/") and f.endswith(".cc")))
        if named and name not in block and os.path.splitext(name)[0] not in block:
            problems.append(f"Layout does not name {f}")
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--readme", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--shared-data", default="")
    ap.add_argument("--list", action="store_true", help="print what would run, run nothing")
    a = ap.parse_args()
    source = os.path.dirname(os.path.abspath(a.readme))
    todo = commands(a.readme)
    if a.list:
        for line, cmd in todo:
            reason, run = classify(cmd)
            print(f"README.md:{line}: {'CHECK ' + str(run) + '  (' + reason + ')' if reason else 'RUN ' + cmd}")
        return 0
    if a.shared_data and not os.path.isdir(a.shared_data):
        if os.environ.get("CI") == "true":
            print(f"--shared-data {a.shared_data}: no such folder, and CI=true requires the public data sets")
            return 1
        a.shared_data = ""
    problems = layout_problems(a.readme, source) if os.path.isdir(os.path.join(source, ".git")) else []
    for p in problems:
        print(f"README.md Layout: {p}")
    repo = scratch(a.work, source, a.build, a.shared_data)
    env = dict(os.environ, CARBENCH_DATA_DIR=repo)
    failed = 0
    for line, cmd in todo:
        reason, run = classify(cmd)
        if run is None:
            print(f"README.md:{line}: not run ({reason}): {cmd}", flush=True)
            continue
        if not a.shared_data and any(re.search(p, run) for p in NEEDS_SHARED_DATA):
            print(f"README.md:{line}: not run (no ../shared/data here): {cmd}", flush=True)
            continue
        t0 = time.monotonic()
        try:
            p = subprocess.run(["bash", "-c", run], cwd=repo, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
            code, output = p.returncode, p.stdout + p.stderr
        except subprocess.TimeoutExpired:
            code, output = "timeout", f"ran past {TIMEOUT_S} s"
        want = expected_exit(cmd)
        verdict = "ok" if code == want else f"FAILED (exit {code}, expected {want})"
        what = f"check for `{cmd}` ({reason}): {run}" if reason else run
        print(f"README.md:{line}: {verdict} in {time.monotonic() - t0:.1f} s: {what}", flush=True)
        if code != want:
            failed += 1
            print("    " + "\n    ".join(output.strip().splitlines()[-15:]), flush=True)
    print(f"{len(todo)} README commands: {failed} failed; Layout: {len(problems)} problems")
    return 1 if failed or problems else 0


if __name__ == "__main__":
    sys.exit(main())
