"""Seeded fuzzing of the inputs in inputs/: mdgpu runs, or stops with exactly one line
``ERROR: FILE:LINE: COMMAND: reason`` (exit status 1); never a traceback.

Mutations: drop a token, swap two tokens, replace a number by 0, a negative, a huge value,
nan or inf. Boxes are shrunk and runs shortened first so each case takes milliseconds.
Runs in-process through ``mdgpu.cli.main`` (the CLI's own entry point).
"""
import glob
import os
import random
import re
import signal

import pytest

from mdgpu.cli import main as cli_main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
N_MUTATIONS = int(os.environ.get("MDGPU_FUZZ_N", "520"))
CASE_SECONDS = 3  # a mutation that makes a legitimately huge system/run is cut off, counted as slow


class _Slow(BaseException):
    pass


def _alarm(signum, frame):
    raise _Slow()
ERROR_LINE = re.compile(r"^ERROR: .+:\d+: \S+: .+$")
NUM = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
REPLACEMENTS = ["0", "-1", "-2.5", "1e30", "1e308", "nan", "inf", "-inf", "100000000000"]


def _shrink(text):
    """Small and short: lattice cells 20/10/... -> 3, variables 20*$x -> 3*$x, run N (or a
variable) -> run 3.
    Scripts with time-averaging fixes keep their run and thermo lengths: a fix's value read
    on a step it does not compute is LAMMPS's error too (they are small already)."""
    timed = re.search(r"\bave/(time|chunk|histo|correlate|atom)\b|\bfix\s+\S+\s+\S+\s+vector\b", text)
    if not timed:
        text = re.sub(r"\brun(\s+)(\d+|\$\{\w+\})", r"run\g<1>3", text)
    text = re.sub(r"(?m)^(variable\s+cells\s+index\s+)\d+", r"\g<1>3", text)  # in.npt_long's box
    text = re.sub(r"\b(20|10)\*", "3*", text)
    text = re.sub(r"(region\s+\S+\s+block)\s+0\s+(10|20)\s+0\s+(10|20)\s+0\s+(10|20)", r"\1 0 3 0 3 0 3", text)
    if not timed:
        text = re.sub(r"\bthermo(\s+)\d+", r"thermo\g<1>1", text)
    return text


def _sources():
    paths = sorted(glob.glob(os.path.join(ROOT, "inputs", "in.*")))
    out = []
    for p in paths:
        with open(p) as fh:
            out.append((os.path.basename(p), _shrink(fh.read())))
    return out


def mutate(text, rng):
    lines = text.splitlines()
    idx = [i for i, l in enumerate(lines) if l.strip() and not l.lstrip().startswith("#")]
    for _ in range(rng.randint(1, 3)):
        i = rng.choice(idx)
        words = lines[i].split()
        kind = rng.choice(["drop", "swap", "number", "number", "number"])
        if kind == "drop" and len(words) > 1:
            del words[rng.randrange(len(words))]
        elif kind == "swap" and len(words) > 2:
            a, b = rng.sample(range(len(words)), 2)
            words[a], words[b] = words[b], words[a]
        else:
            nums = [k for k, w in enumerate(words) if NUM.match(w)]
            if nums:
                words[rng.choice(nums)] = rng.choice(REPLACEMENTS)
            elif len(words) > 1:
                del words[rng.randrange(1, len(words))]
        lines[i] = " ".join(words)
    return "\n".join(lines) + "\n"


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """Scripts run where inputs/'s data files are (read_data names them relatively)."""
    import shutil
    for p in glob.glob(os.path.join(ROOT, "inputs", "data.*")):
        shutil.copy(p, tmp_path)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_sources_run_unmutated(workdir, capfd):
    tmp_path = workdir
    for name, text in _sources():
        p = tmp_path / name
        p.write_text(text)
        rc = cli_main(["run", str(p), "--backend", "cpu", "--log", "none", "--screen", "none"])
        out, err = capfd.readouterr()
        assert rc == 0, (name, err)


def test_fuzz_inputs(workdir, capfd):
    tmp_path = workdir
    sources = _sources()
    assert sources
    rng = random.Random(20261213)
    failures = []
    outcomes = {"ran": 0, "error": 0, "slow": 0}
    old = signal.signal(signal.SIGALRM, _alarm)
    for k in range(N_MUTATIONS):
        name, text = sources[k % len(sources)]
        mutated = mutate(text, rng)
        path = tmp_path / f"{name}.{k}"
        path.write_text(mutated)
        signal.alarm(CASE_SECONDS)
        if os.environ.get("MDGPU_FUZZ_TRACE"):
            with open(os.environ["MDGPU_FUZZ_TRACE"], "a") as fh:
                fh.write(f"case {k}\n{mutated}\n")
        try:
            rc = cli_main(["run", str(path), "--backend", "cpu", "--log", "none", "--screen", "none"])
        except _Slow:
            outcomes["slow"] += 1
            capfd.readouterr()
            continue
        except SystemExit as exc:  # argparse only; never for a script
            rc = exc.code
        except BaseException as exc:  # anything escaping main is a bug to fix
            failures.append((k, f"{type(exc).__name__}: {exc}", mutated))
            continue
        finally:
            signal.alarm(0)
        out, err = capfd.readouterr()
        lines = [l for l in err.splitlines() if l.strip()]
        if rc == 0:
            outcomes["ran"] += 1
            if "Traceback" in err or re.search(r"\bnan\b", out.lower()):
                failures.append((k, "ran but printed a traceback or nan: " + (err or out)[-300:], mutated))
        elif rc == 1 and len(lines) == 1 and ERROR_LINE.match(lines[0]):
            outcomes["error"] += 1
        else:
            failures.append((k, f"rc={rc}, stderr={err[-500:]!r}", mutated))
    signal.signal(signal.SIGALRM, old)
    print(outcomes)
    if failures:
        for k, why, text in failures[:20]:
            print(f"#{k}: {why.splitlines()[0][:200] if why else why}")
        k, why, text = failures[0]
        pytest.fail(f"{len(failures)} of {N_MUTATIONS} mutations failed; first (#{k}): {why}\n--- input ---\n{text}")
    assert outcomes["ran"] > 0 and outcomes["error"] > 0, outcomes
    assert outcomes["slow"] <= N_MUTATIONS // 10, outcomes
