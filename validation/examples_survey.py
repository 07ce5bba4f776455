"""``python -m validation.examples_survey FOLDER [--steps 20] [--timeout 120] [--no-lammps]
[--no-scan] [--json FILE] [--markdown FILE] [--only SUBSTRING ...]``

Breadth survey: every LAMMPS input script (a file named ``in.*``) under FOLDER is shortened,
run in mdgpu (``python -m mdgpu.cli run``, cpu backend, one thread) and, where this
environment's ``lmp`` exists, in LAMMPS, each in a fresh scratch copy of the input's folder
(so its data files and includes are found). Per input it reports: whether mdgpu runs it to
the end, mdgpu's first ``ERROR`` line (the command and the reason), LAMMPS's outcome, and
whether the thermo rows both engines printed are equal (rtol 1e-8, atol 1e-10 for values
that should be zero). With the scan (default) a failing input is run again with each failing
command commented out, up to ``MAX_SCAN`` times, so every blocker of an input is listed, not
only the first; a blocker that only names an ID defined by a command already commented out
is marked as following from it and left out of the ranking.

The folder mirrors LAMMPS's repository layout (``examples/melt/in.melt``, ``bench/in.lj``):
the survey needs no network and no LAMMPS inputs in this repository. It is a tool for
agents (see validation/EXAMPLES.md for the last figures), not a CI test.

Shortening (the same idea as tests/test_fuzz.py and tests/test_log_parsers.py): ``run N``
and ``run ${var}`` become ``run STEPS`` (``upto`` and keywords kept), ``minimize`` keeps its
tolerances with maxiter and maxeval cut to STEPS and 10*STEPS. Both engines run the same
shortened text, so a script that LAMMPS itself refuses once shortened (a fix's value read on
a step it does not compute) is reported as such: mdgpu stopping at the same line counts as
running as far as LAMMPS does.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAX_SCAN = 6
RTOL, ATOL = 1e-8, 1e-10
ERROR_LINE = re.compile(r"^ERROR: (?P<file>[^:]+):(?P<line>\d+): (?P<cmd>\S+): (?P<reason>.*)$")
# commands whose second-or-later word names a style: (command, index of the style word)
STYLE_WORD = {"fix": 3, "compute": 3, "dump": 3, "region": 2, "pair_style": 1, "atom_style": 1,
              "min_style": 1, "bond_style": 1, "angle_style": 1, "kspace_style": 1,
              "comm_style": 1, "run_style": 1, "integrate": 1, "fix_modify": None,
              "neigh_modify": None, "thermo_modify": None, "compute_modify": None,
              "dump_modify": None}
# commands that define an ID (first word after the command): its later uses follow from it
DEFINES_ID = {"fix": 1, "compute": 1, "region": 1, "group": 1, "dump": 1, "variable": 1}


# ---------------------------------------------------------------------------- shortening
def shorten(text, steps):
    """The script with every run cut to ``steps`` steps and every minimize to ``steps``
    iterations (``10*steps`` evaluations); everything else as written."""
    text = re.sub(r"(?m)^(\s*run\s+)(\d+|\$\{\w+\}|\$\w)", rf"\g<1>{steps}", text)
    text = re.sub(r"(?m)^(\s*minimize\s+\S+\s+\S+\s+)\S+\s+\S+", rf"\g<1>{steps} {10 * steps}", text)
    return text


# ---------------------------------------------------------------------------- log parsing
def thermo_blocks(log_text):
    """Every thermo block of a LAMMPS-format log (LAMMPS's or mdgpu's): a list of
    ``(columns, rows)``, the header being the first line after LAMMPS's "Per MPI rank memory"
    line and the rows the all-numeric lines up to "Loop time" (warnings between rows are
    skipped). thermo_style multi and yaml blocks are left out."""
    blocks, lines, i = [], log_text.splitlines(), 0
    while i < len(lines):
        if not lines[i].startswith("Per MPI rank memory"):
            i += 1
            continue
        i += 1
        while i < len(lines) and not lines[i].strip():
            i += 1
        if i >= len(lines):
            break
        header = lines[i].split()
        rows = []
        i += 1
        while i < len(lines) and not lines[i].startswith("Loop time"):
            words = lines[i].split()
            if len(words) == len(header):
                try:
                    rows.append([float(w) for w in words])
                except ValueError:
                    pass
            i += 1
        if header and header[0] not in ("----------------", "---"):
            blocks.append((header, rows))
    return blocks


def compare_blocks(mine, theirs, rtol=RTOL, atol=ATOL):
    """``(equal, rows_compared, first_difference)`` over the blocks both logs have, in order.
    first_difference is None or "run R row K COLUMN: mdgpu X, LAMMPS Y" (or a header /
    row-count difference)."""
    compared = 0
    for r, ((h1, rows1), (h2, rows2)) in enumerate(zip(mine, theirs), start=1):
        if h1 != h2:
            return False, compared, f"run {r}: columns differ ({' '.join(h1)} | {' '.join(h2)})"
        for k, (a, b) in enumerate(zip(rows1, rows2), start=1):
            for col, x, y in zip(h1, a, b):
                if abs(x - y) > atol + rtol * abs(y):
                    return False, compared, f"run {r} row {k} {col}: mdgpu {x:.10g}, LAMMPS {y:.10g}"
            compared += 1
        if len(rows1) != len(rows2):
            return False, compared, f"run {r}: {len(rows1)} rows in mdgpu, {len(rows2)} in LAMMPS"
    if len(mine) != len(theirs):
        return False, compared, f"{len(mine)} thermo blocks in mdgpu, {len(theirs)} in LAMMPS"
    return True, compared, None


def first_error(text):
    """The first line starting ``ERROR`` in text, or None."""
    for line in text.splitlines():
        if line.startswith("ERROR"):
            return line.strip()
    return None


# ---------------------------------------------------------------------------- blockers
def command_span(lines, lineno):
    """0-based indices of the command starting at 1-based ``lineno`` with its ``&`` lines."""
    idx = [lineno - 1]
    while idx[-1] < len(lines) - 1 and lines[idx[-1]].rstrip().endswith("&"):
        idx.append(idx[-1] + 1)
    return idx


def feature_key(command_words, cmd, reason):
    """A short name for what stops an input: ``fix ehex``, ``region intersect``,
    ``neigh_modify exclude``, else the command and its reason."""
    words = command_words
    at = STYLE_WORD.get(cmd, "missing")
    if at not in (None, "missing") and len(words) > at:
        # a keyword of a style mdgpu has (fix langevin ... tally yes) names the gap better
        if "style" not in reason and "Unrecognized" not in reason:
            for w in words[at + 1:]:
                if re.fullmatch(r"[A-Za-z_/]+", w) and re.search(rf"(?<![\w/]){re.escape(w)}(?![\w/])", reason):
                    return f"{cmd} {words[at]} {w}"
        return f"{cmd} {words[at]}"
    # a keyword of the command named in the reason
    for w in words[1:]:
        if re.fullmatch(r"[A-Za-z_/]+", w) and re.search(rf"(?<![\w/]){re.escape(w)}(?![\w/])", reason):
            return f"{cmd} {w}"
    if at == "missing" and ("unknown" in reason.lower() or "not supported" in reason.lower()):
        return cmd
    return f"{cmd}: {reason}"


def uses_removed_id(words, reason, removed_ids):
    """Whether a command (or its reason) names an ID defined by a command commented out."""
    names = set()
    for w in words[1:] + re.findall(r"[\w/\-]+", reason):
        names.add(w)
        m = re.match(r"^(?:[cfv]_)?([\w\-]+)", w)
        if m:
            names.add(m.group(1))
    return bool(names & removed_ids)


# ---------------------------------------------------------------------------- running
@dataclasses.dataclass
class Outcome:
    rc: int | None        # None: timed out
    error: str | None
    log: str


def _run(cmd, cwd, timeout, log_name):
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONPATH=ROOT)
    try:
        p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
        rc, out = p.returncode, p.stdout + "\n" + p.stderr
    except subprocess.TimeoutExpired as e:
        rc = None
        out = (e.stdout or b"").decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
    path = os.path.join(cwd, log_name)
    log = open(path, errors="replace").read() if os.path.exists(path) else ""
    return Outcome(rc, first_error(out) or first_error(log), log)


def run_mdgpu(workdir, name, timeout):
    return _run([sys.executable, "-m", "mdgpu.cli", "run", name, "--backend", "cpu", "--threads", "1",
                 "--log", "log.mdgpu", "--screen", "none"], workdir, timeout, "log.mdgpu")


def run_lammps(workdir, name, timeout, lmp):
    out = _run([lmp, "-in", name, "-log", "log.lammps", "-nocite", "-echo", "log"], workdir, timeout, "log.lammps")
    if out.error:
        cmd = lammps_last_command(out.log, open(os.path.join(workdir, name)).read())
        if cmd:
            out.error = f"{out.error} [{cmd}]"
    return out


def lammps_last_command(log, script):
    """The command LAMMPS was executing when it stopped: the last command it echoed
    (``-echo log``) before its first ERROR line, commands being the lines, not indented,
    whose first word is the first word of a line of the script."""
    names = {l.split()[0] for l in script.splitlines() if l.strip() and not l.lstrip().startswith("#")}
    last = None
    for line in log.splitlines():
        if line.startswith("ERROR"):
            return last
        words = line.split()
        if words and not line[0].isspace() and words[0] in names:
            last = " ".join(words)
    return None


def find_lmp():
    """This environment's lmp (next to the Python running us), else one on PATH, else None."""
    here = os.path.join(os.path.dirname(sys.executable), "lmp")
    return here if os.access(here, os.X_OK) else shutil.which("lmp")


def _scratch(src_dir, name, text):
    work = tempfile.mkdtemp(prefix="survey_")
    shutil.copytree(src_dir, work, dirs_exist_ok=True)
    with open(os.path.join(work, name), "w") as fh:
        fh.write(text)
    return work


def survey_one(path, rel, steps=20, timeout=120, lmp=None, scan=True, keep=False):
    """The survey of one input: a dict with the keys of the table (see module docstring)."""
    name = os.path.basename(path)
    src_dir = os.path.dirname(path)
    text = shorten(open(path).read(), steps)
    res = {"input": rel, "mdgpu": None, "mdgpu_error": None, "lammps": None, "lammps_error": None,
           "rows_equal": None, "rows_compared": 0, "first_difference": None, "blockers": []}
    work = _scratch(src_dir, name, text)
    try:
        mine = run_mdgpu(work, name, timeout)
        res["mdgpu"] = "timeout" if mine.rc is None else ("ok" if mine.rc == 0 else "error")
        res["mdgpu_error"] = mine.error
        theirs = None
        if lmp:
            lwork = _scratch(src_dir, name, text)
            try:
                theirs = run_lammps(lwork, name, timeout, lmp)
            finally:
                if not keep:
                    shutil.rmtree(lwork, ignore_errors=True)
            res["lammps"] = "timeout" if theirs.rc is None else ("ok" if theirs.rc == 0 else "error")
            res["lammps_error"] = theirs.error
            blocks = thermo_blocks(theirs.log)
            res["lammps_rows"] = sum(len(rows) for _, rows in blocks)
            eq, n, diff = compare_blocks(thermo_blocks(mine.log), blocks)
            if n or res["mdgpu"] == "ok":
                res["rows_equal"], res["rows_compared"], res["first_difference"] = eq, n, diff
    finally:
        if not keep:
            shutil.rmtree(work, ignore_errors=True)
    res["runs"] = _verdict(res, text)
    if scan and res["mdgpu"] == "error":
        res["blockers"] = scan_blockers(src_dir, name, text, mine.error, timeout, lmp)
    return res


def _error_line(err):
    m = ERROR_LINE.match(err or "")
    return int(m.group("line")) if m else None


def same_stop(text, mdgpu_error, lammps_error):
    """Whether mdgpu's error is at the command LAMMPS was executing when it stopped (LAMMPS
    echoes it with variables substituted: a command with ``$`` is matched on its first two
    words)."""
    line = _error_line(mdgpu_error)
    m = re.search(r"\[(.*)\]$", lammps_error or "")
    if not (line and m):
        return False
    lines = text.splitlines()
    mine = " ".join(lines[i].rstrip().rstrip("&") for i in command_span(lines, line)).split("#")[0].split()
    theirs = m.group(1).replace("&", " ").split("#")[0].split()
    if "$" not in " ".join(mine):
        return mine == theirs
    return mine[:1] == theirs[:1] and (len(mine) < 2 or "$" in mine[1] or mine[1:2] == theirs[1:2])


def _verdict(res, text):
    """yes: mdgpu ran to the end; same-stop: it stopped where LAMMPS stops (the shortened
    script is refused by LAMMPS too, at the same command); no: it stopped before."""
    if res["mdgpu"] == "ok":
        return "yes"
    if res["mdgpu"] == "error" and res["lammps"] == "error" and same_stop(text, res["mdgpu_error"], res["lammps_error"]):
        # LAMMPS printed no thermo row: it refuses the input itself (a stale copy, a package
        # this LAMMPS lacks), which then says nothing of mdgpu's breadth
        return "same-stop" if res["rows_compared"] else "lammps-refuses"
    if res["mdgpu"] == "error" and res["lammps"] == "error" and not res.get("lammps_rows", 1):
        return "lammps-refuses"
    return "timeout" if res["mdgpu"] == "timeout" else "no"


def scan_blockers(src_dir, name, text, err, timeout, lmp=None):
    """Every command that stops mdgpu: comment out the failing command and rerun, up to
    MAX_SCAN times. Each blocker: {line, command, reason, key, follows}. With ``lmp``, a
    stop that LAMMPS makes too on the same edited script ends the scan as a blocker with
    key "as LAMMPS" (the shortening or the edit stops both engines: not mdgpu's gap)."""
    blockers, removed_ids = [], set()
    lines = text.splitlines()
    for _ in range(MAX_SCAN):
        m = ERROR_LINE.match(err or "")
        if not m or os.path.basename(m.group("file")) != name:
            if err:
                blockers.append({"line": None, "command": None, "reason": err, "key": err, "follows": False})
            break
        span = command_span(lines, int(m.group("line")))
        words = " ".join(lines[i].rstrip().rstrip("&") for i in span).split()
        if not words or lines[span[0]].lstrip().startswith("#"):
            blockers.append({"line": int(m.group("line")), "command": None, "reason": m.group("reason"),
                             "key": m.group("cmd") + ": " + m.group("reason"), "follows": False})
            break
        follows = uses_removed_id(words, m.group("reason"), removed_ids)
        blockers.append({"line": int(m.group("line")), "command": " ".join(words), "reason": m.group("reason"),
                         "key": feature_key(words, m.group("cmd"), m.group("reason")), "follows": follows})
        if words[0] in DEFINES_ID and len(words) > DEFINES_ID[words[0]]:
            removed_ids.add(words[DEFINES_ID[words[0]]])
        for i in span:
            lines[i] = "# survey: " + lines[i]
        work = _scratch(src_dir, name, "\n".join(lines) + "\n")
        try:
            out = run_mdgpu(work, name, timeout)
        finally:
            shutil.rmtree(work, ignore_errors=True)
        if out.rc == 0 or out.rc is None:
            if out.rc is None:
                blockers.append({"line": None, "command": None, "reason": "timed out", "key": "timeout",
                                 "follows": False})
            break
        err = out.error
        if lmp and out.rc == 1:
            edited = "\n".join(lines) + "\n"
            lwork = _scratch(src_dir, name, edited)
            try:
                lout = run_lammps(lwork, name, timeout, lmp)
            finally:
                shutil.rmtree(lwork, ignore_errors=True)
            if lout.rc not in (0, None) and same_stop(edited, err, lout.error):
                blockers.append({"line": _error_line(err), "command": None, "reason": err, "key": "as LAMMPS",
                                 "follows": True})
                break
    return blockers


# ---------------------------------------------------------------------------- tabulation
def find_inputs(folder, only=()):
    """Every ``in.*`` file under folder, sorted, as (path, path relative to folder)."""
    found = []
    for dirpath, _, files in os.walk(folder):
        for f in files:
            if f.startswith("in.") and not f.endswith((".py", ".md", "~")):
                p = os.path.join(dirpath, f)
                rel = os.path.relpath(p, folder)
                if not only or any(s in rel for s in only):
                    found.append((p, rel))
    return sorted(found, key=lambda t: t[1])


def _cell(s):
    return (s or "").replace("|", "\\|")


def _rows_cell(r):
    if r["rows_equal"] is None:
        return "n/a"
    if r["rows_equal"]:
        return f"yes ({r['rows_compared']} rows)"
    return f"no: {r['first_difference']} ({r['rows_compared']} equal before)"


def _stops_cell(r):
    if r["runs"] == "yes":
        return ""
    if r["blockers"]:
        keys = ["(then stops where LAMMPS stops)" if b["key"] == "as LAMMPS" else
                b["key"] + (" (follows)" if b["follows"] else "") for b in r["blockers"]]
        return "; ".join(dict.fromkeys(keys))
    return r["mdgpu_error"] or r["mdgpu"] or ""


def ranking(results):
    """(key, inputs needing it, inputs it alone would unlock) over the inputs that do not
    run, consequential blockers left out; sorted by unlock count then need count."""
    need, alone = Counter(), Counter()
    for r in results:
        if r["runs"] in ("yes", "same-stop", "lammps-refuses"):
            continue
        keys = {b["key"] for b in r["blockers"] if not b["follows"]}
        if not keys and r["mdgpu_error"]:
            keys = {r["mdgpu_error"]}
        for k in keys:
            need[k] += 1
        if len(keys) == 1:
            alone[next(iter(keys))] += 1
    return sorted(((k, n, alone[k]) for k, n in need.items()), key=lambda t: (-t[2], -t[1], t[0]))


def markdown(results):
    """The survey table, the N of M count and the ranking, as markdown text."""
    out = ["| input | runs in mdgpu | LAMMPS (same shortened input) | thermo rows equal LAMMPS's | what stops mdgpu |",
           "|---|---|---|---|---|"]
    for r in results:
        lam = r["lammps"] or "not run"
        if r["lammps"] == "error":
            lam = f"error: {r['lammps_error']}"
        out.append(f"| {_cell(r['input'])} | {r['runs']} | {_cell(lam)} | {_cell(_rows_cell(r))} | "
                   f"{_cell(_stops_cell(r))} |")
    n = sum(r["runs"] in ("yes", "same-stop") for r in results)
    m = sum(r["runs"] != "lammps-refuses" for r in results)
    out += ["", f"**{n} of {m}** run in mdgpu "
            f"({sum(r['runs'] == 'yes' for r in results)} to the end, "
            f"{sum(r['runs'] == 'same-stop' for r in results)} to the same stop as LAMMPS); "
            f"rows equal LAMMPS's in {sum(bool(r['rows_equal']) for r in results)}; "
            f"{len(results) - m} left out: LAMMPS refuses them too before any thermo row.", "",
            "| missing feature | inputs needing it | inputs it alone would unlock |", "|---|---|---|"]
    out += [f"| {_cell(k)} | {n_} | {a} |" for k, n_, a in ranking(results)]
    return "\n".join(out) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m validation.examples_survey", description=__doc__.split("\n\n")[1])
    p.add_argument("folder", help="folder of LAMMPS inputs (in.* files, with their data files beside them)")
    p.add_argument("--steps", type=int, default=20, help="steps of every run (default 20)")
    p.add_argument("--timeout", type=int, default=120, help="seconds per engine run (default 120)")
    p.add_argument("--no-lammps", action="store_true", help="do not run LAMMPS")
    p.add_argument("--lmp", default=None, help="LAMMPS executable (default: this environment's lmp)")
    p.add_argument("--no-scan", action="store_true", help="report only the first blocker")
    p.add_argument("--only", nargs="+", default=(), help="inputs whose path contains one of these")
    p.add_argument("--json", default=None, help="write the results as JSON")
    p.add_argument("--markdown", default=None, help="write the table as markdown (default: print it)")
    p.add_argument("--from-json", default=None, help="tabulate the results of an earlier --json run again")
    a = p.parse_args(argv)
    lmp = None if a.no_lammps else (a.lmp or find_lmp())
    results = []
    if a.from_json:
        results = json.load(open(a.from_json))
        for r in results:
            if r["runs"] in ("same-stop", "no") and r["lammps"] == "error" and r["rows_equal"] is None:
                r["runs"] = "lammps-refuses"
            for b in r["blockers"]:
                if b["command"]:
                    b["key"] = feature_key(b["command"].split(), b["command"].split()[0], b["reason"])
    for path, rel in ([] if a.from_json else find_inputs(a.folder, a.only)):
        r = survey_one(path, rel, a.steps, a.timeout, lmp, scan=not a.no_scan)
        print(f"{rel}: {r['runs']}  {_stops_cell(r)}  rows {_rows_cell(r)}", file=sys.stderr, flush=True)
        results.append(r)
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(results, fh, indent=1)
    md = markdown(results)
    if a.markdown:
        with open(a.markdown, "w") as fh:
            fh.write(md)
    else:
        print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
