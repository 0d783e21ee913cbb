"""Mutation check: do the tests catch small, realistic mistakes in the code?

Each mutant of ``tools/mutant_list.py`` (a file, an exact piece of its text, a
replacement, and the tests that should notice) is applied, one at a time, to a
temporary copy of the working tree (tracked and untracked-but-not-ignored
files; the working tree itself is never touched), and its tests are run with
``pytest -x -q``:

* **killed**: a test failed (or errored, or the run hung past the timeout);
* **survived**: every test passed — a requirement no test checks;
* **error**: the mutant cannot be judged: its original text is not found
  exactly once (the list is stale), or its tests fail or select nothing on
  the unmutated copy (the baseline, run once per test set).

Mutants marked ``equivalent`` (no test can tell them apart from the code) are
listed with the reason and not run.  The kill rate is killed / (killed +
survived).  ``make mutants`` runs this (not CI: it takes minutes).

Usage::

    python tools/mutants.py                  # every mutant, one at a time
    python tools/mutants.py --jobs 2         # two copies side by side
    python tools/mutants.py --list           # what would run
    python tools/mutants.py --only 'shader-*' --only cli-oserror-exit

Exit status 0 when the kill rate is at least ``--min-rate`` (default 95 %)
and no mutant is an error, 1 otherwise, 2 on bad usage.  The reference data
(``../shared``) is passed on to the copies (``INKEDU_SHARED_DIR`` when the
checkout has no ``../shared``); a test set whose tests are all skipped is an
error, never a survivor.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import fnmatch
import os
import queue
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from mutant_list import MUTANTS, Mutant  # noqa: E402

#: pytest options of every run: stop at the first failure, quiet, no cache or bytecode in the copy.
PYTEST = ("-x", "-q", "-p", "no:cacheprovider", "--no-header")


# ------------------------------------------------------------------------------ the list
def check_list(mutants=MUTANTS, root: Path = ROOT) -> list[str]:
    """Problems with the list: duplicate names, missing files, original text not found exactly
    once, no-op replacements, test paths that do not exist.  Empty when the list is sound."""
    problems, seen = [], set()
    for m in mutants:
        if m.name in seen:
            problems.append(f"{m.name}: duplicate name")
        seen.add(m.name)
        path = root / m.file
        if not path.is_file():
            problems.append(f"{m.name}: {m.file} does not exist")
            continue
        n = path.read_text(encoding="utf-8").count(m.original)
        if n != 1:
            problems.append(f"{m.name}: the original text occurs {n} times in {m.file} (must be once)")
        if m.original == m.mutated:
            problems.append(f"{m.name}: the replacement equals the original")
        for arg in test_paths(m.tests):
            if not (root / arg.split("::")[0]).exists():
                problems.append(f"{m.name}: test path {arg} does not exist")
    return problems


def test_paths(tests: str) -> list[str]:
    """The file and node arguments of a test spec (its -k / -m expressions left out)."""
    args, out, skip = shlex.split(tests), [], False
    for a in args:
        if skip:
            skip = False
        elif a in ("-k", "-m"):
            skip = True
        elif not a.startswith("-"):
            out.append(a)
    return out


# ------------------------------------------------------------------------------ copies
def tree_files(root: Path = ROOT) -> list[str]:
    """Tracked and untracked-but-not-ignored files of the working tree (as they are now)."""
    out = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                         cwd=root, capture_output=True, check=True).stdout
    return [p for p in out.decode("utf-8").split("\0") if p and (root / p).is_file()]


def make_copy(dest: Path, files, root: Path = ROOT) -> Path:
    for rel in files:
        target = dest / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / rel, target)
    return dest


def shared_dir() -> Path | None:
    """The reference data (``shared/``) the checkout's tests use, found as
    :func:`inkedu.data.shared_dir` finds it from here (a copy has no ``../shared``)."""
    env = os.environ.get("INKEDU_SHARED_DIR")
    for cand in ([Path(env)] if env else []) + [ROOT.parent / "shared", ROOT / "shared"]:
        if (cand / "meshes").is_dir() or (cand / "oracle").is_dir():
            return cand.resolve()
    return None


def run_env(copy: Path) -> dict:
    """The environment of a run in ``copy``: its inkedu first on the path, no bytecode written
    (a restored file must never meet its mutant's .pyc), the reference data found."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(copy)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    shared = shared_dir()
    if shared is not None:
        env["INKEDU_SHARED_DIR"] = str(shared)
    return env


def check_copy_imports_itself(copy: Path) -> None:
    done = subprocess.run([sys.executable, "-c", "import inkedu; print(inkedu.__file__)"], cwd=copy,
                          env=run_env(copy), capture_output=True, text=True, timeout=120)
    where = done.stdout.strip()
    if done.returncode != 0 or not Path(where).resolve().is_relative_to(copy.resolve()):
        raise SystemExit(f"mutants: the copy in {copy} imports inkedu from {where or done.stderr.strip()!r}; "
                         "an installed inkedu would hide the mutants")


# ------------------------------------------------------------------------------ running
@dataclass
class Outcome:
    name: str
    status: str  # killed | survived | error | equivalent
    seconds: float = 0.0
    detail: str = ""


def run_pytest(copy: Path, tests: str, timeout: float) -> tuple[int | None, str, float]:
    """(exit code or None on timeout, output, seconds) of ``pytest tests`` in ``copy``."""
    cmd = [sys.executable, "-m", "pytest", *PYTEST, *shlex.split(tests)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=copy, env=run_env(copy), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
        code = proc.returncode
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the run and everything it started
        out, _ = proc.communicate()
        code = None
    return code, out, time.perf_counter() - t0


def ran_tests(output: str) -> bool:
    """Whether pytest's summary line reports a test that ran (passed or failed), not only skips."""
    tail = [ln for ln in output.splitlines() if ln.strip()][-1:] or [""]
    return any(f" {w}" in " " + tail[0] for w in ("passed", "failed", "error"))


def first_failure(output: str) -> str:
    for line in output.splitlines():
        if line.startswith(("FAILED ", "ERROR ")):
            return line[:160]
    lines = [ln for ln in output.splitlines() if ln.strip()]
    return lines[-1][:160] if lines else ""


def judge(m: Mutant, copy: Path, timeout: float) -> Outcome:
    path = copy / m.file
    if not path.is_file():
        return Outcome(m.name, "error", 0.0, f"{m.file} does not exist")
    text = path.read_text(encoding="utf-8")
    n = text.count(m.original)
    if n != 1:
        return Outcome(m.name, "error", 0.0, f"the original text occurs {n} times in {m.file}")
    path.write_text(text.replace(m.original, m.mutated), encoding="utf-8")
    try:
        code, out, secs = run_pytest(copy, m.tests, timeout)
    finally:
        path.write_text(text, encoding="utf-8")
    if code is None:
        return Outcome(m.name, "killed", secs, f"timeout after {timeout:.0f} s")
    if code == 0:
        return Outcome(m.name, "survived", secs, "every test passed")
    if code in (1, 2):  # tests failed, or the mutant broke their collection
        return Outcome(m.name, "killed", secs, first_failure(out))
    return Outcome(m.name, "error", secs, f"pytest exit {code}: {first_failure(out)}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="tools/mutants.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--list", action="store_true", help="print the mutants and their tests, run nothing")
    p.add_argument("--only", action="append", default=[], metavar="NAME",
                   help="run only this mutant (a name or a glob such as 'shader-*'; repeatable)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="copies run side by side (default 1)")
    p.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="seconds per mutant (default: 3 x its baseline + 60, at most 900)")
    p.add_argument("--no-baseline", action="store_true", help="do not run the test sets unmutated first")
    p.add_argument("--min-rate", type=float, default=95.0, metavar="PCT",
                   help="kill rate (%%) below which the exit status is 1 (default 95)")
    p.add_argument("--keep", action="store_true", help="keep the temporary copies")
    args = p.parse_args(argv)
    if args.jobs < 1:
        p.error("--jobs must be at least 1")

    problems = check_list()
    chosen = [m for m in MUTANTS if not args.only or any(fnmatch.fnmatchcase(m.name, pat) for pat in args.only)]
    if not chosen:
        p.error(f"no mutant matches {args.only}; see --list")
    if args.list:
        for m in chosen:
            tag = f"  [equivalent: {m.equivalent}]" if m.equivalent else ""
            print(f"{m.name:34s} {m.file}\n{'':34s}   {m.original!r} -> {m.mutated!r}\n"
                  f"{'':34s}   tests: {m.tests}{tag}")
        print(f"{len(chosen)} mutants ({sum(1 for m in chosen if m.equivalent)} marked equivalent)")
        for line in problems:
            print("problem:", line)
        return 1 if problems else 0

    runnable = [m for m in chosen if not m.equivalent]
    outcomes = {m.name: Outcome(m.name, "equivalent", 0.0, m.equivalent) for m in chosen if m.equivalent}
    t_start = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="inkedu-mutants-"))
    lock = threading.Lock()

    def say(text):
        with lock:
            print(text, flush=True)

    try:
        files = tree_files()
        copies: queue.Queue = queue.Queue()
        for j in range(min(args.jobs, max(1, len(runnable)))):
            copies.put(make_copy(tmp / f"copy{j}", files))
        check_copy_imports_itself(copies.queue[0])
        if shared_dir() is None:
            say("mutants: no reference data (../shared, or INKEDU_SHARED_DIR): mutants whose tests "
                "need it are errors, not survivors")
        say(f"mutants: {len(runnable)} to run ({len(outcomes)} equivalent), {copies.qsize()} "
            f"cop{'y' if copies.qsize() == 1 else 'ies'} in {tmp}")

        def in_a_copy(fn):
            copy = copies.get()
            try:
                return fn(copy)
            finally:
                copies.put(copy)

        baseline: dict[str, tuple[int | None, float, str]] = {}
        if not args.no_baseline:
            specs = sorted({m.tests for m in runnable})
            say(f"baseline: {len(specs)} test sets, unmutated")
            with concurrent.futures.ThreadPoolExecutor(args.jobs) as ex:
                futs = {ex.submit(in_a_copy, lambda c, s=s: run_pytest(c, s, 1800.0)): s for s in specs}
                for fut in concurrent.futures.as_completed(futs):
                    code, out, secs = fut.result()
                    why = first_failure(out)
                    if code == 0 and not ran_tests(out):  # everything skipped: it would "survive"
                        code, why = 5, f"every selected test was skipped ({why})"
                    baseline[futs[fut]] = (code, secs, why)
                    if code != 0:
                        say(f"  BASELINE FAILS ({code}) {futs[fut]}: {why}")
            say(f"baseline: done in {time.perf_counter() - t_start:.0f} s")

        def one(m):
            b = baseline.get(m.tests)
            if b is not None and b[0] != 0:
                return Outcome(m.name, "error", 0.0, f"its tests fail unmutated: {b[2]}")
            timeout = args.timeout or min(900.0, 3.0 * (b[1] if b else 60.0) + 60.0)
            return in_a_copy(lambda c: judge(m, c, timeout))

        with concurrent.futures.ThreadPoolExecutor(args.jobs) as ex:
            for o in ex.map(one, runnable):
                outcomes[o.name] = o
                say(f"{o.status.upper():9s} {o.name:34s} {o.seconds:6.1f} s  {o.detail}")
    finally:
        if args.keep:
            print(f"copies kept in {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)

    total = time.perf_counter() - t_start
    res = [outcomes[m.name] for m in chosen]
    count = {s: sum(1 for o in res if o.status == s) for s in ("killed", "survived", "error", "equivalent")}
    judged = count["killed"] + count["survived"]
    rate = 100.0 * count["killed"] / judged if judged else 0.0
    print()
    for o in res:
        if o.status in ("survived", "error", "equivalent"):
            print(f"{o.status:10s} {o.name}: {o.detail}")
    print(f"mutants: {count['killed']} killed, {count['survived']} survived, {count['error']} error, "
          f"{count['equivalent']} equivalent (not run); kill rate {rate:.1f} % "
          f"({count['killed']}/{judged}) in {total / 60:.1f} min with --jobs {args.jobs}")
    for line in problems:
        print("problem:", line)
    return 0 if (rate >= args.min_rate and count["error"] == 0 and not problems) else 1


if __name__ == "__main__":
    sys.exit(main())
