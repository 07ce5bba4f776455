"""LAMMPS's own command line (``lmp -in in.lj -var x 2 -log none -sf omp -pk omp 2``) for mdgpu.

``mdgpu`` given lmp's switches instead of a subcommand runs the script as ``mdgpu run`` does;
with no ``-in`` the script is read from standard input, as ``lmp < in.x``. Accelerator
switches choose the backend: ``-sf gpu|kk`` -> cuda, ``-sf omp`` -> cpu, ``-pk omp N`` -> N
threads; the other suffixes and packages have no meaning here and are ignored with a note.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

from .errors import MdgpuError

# lmp's long and short spellings -> the canonical switch
SWITCHES = {
    "-in": "in", "-i": "in", "-var": "var", "-v": "var", "-log": "log", "-l": "log",
    "-screen": "screen", "-sc": "screen", "-echo": "echo", "-e": "echo",
    "-nocite": "nocite", "-nc": "nocite", "-suffix": "suffix", "-sf": "suffix",
    "-package": "package", "-pk": "package", "-help": "help", "-h": "help",
    "-skiprun": "skiprun", "-sr": "skiprun", "-nonbuf": "nonbuf", "-nb": "nonbuf",
    "-kokkos": "kokkos", "-k": "kokkos", "-cite": "cite", "-c": "cite",
}
# LAMMPS switches about MPI partitions or restart conversion: no meaning in one process
UNSUPPORTED = {"-partition", "-p", "-plog", "-pscreen", "-reorder", "-ro", "-restart2data", "-r2data",
               "-restart2dump", "-r2dump", "-mpicolor", "-mdi", "-in2", "-python"}
SUFFIX_BACKEND = {"gpu": "cuda", "kk": "cuda", "omp": "cpu"}
ECHO = ("none", "screen", "log", "both")

HELP = """usage: mdgpu [lmp switches]   (or: mdgpu run|validate|bench|... -h)

LAMMPS's command line, as lmp takes it:
  -in FILE | -i FILE          input script (default: standard input)
  -var NAME VALUE... | -v     index variable
  -log FILE|none | -l         log file (default log.lammps)
  -screen FILE|none | -sc     screen output to a file, or none
  -echo none|screen|log|both  echo the input lines (default log)
  -nocite | -nc               accepted (mdgpu writes no citation file)
  -suffix STYLE | -sf         gpu, kk -> cuda backend; omp -> cpu backend; others ignored
  -package STYLE ARGS | -pk   omp N -> N CPU threads; others ignored
  -skiprun | -sr              set up every run but take no steps
  -nonbuf | -nb               flush screen and log after every line
  -help | -h                  this text
"""


@dataclass
class LmpArgs:
    input: str | None = None
    variables: dict = field(default_factory=dict)
    log: str | None = "log.lammps"
    screen: str | None = ""      # "" = the terminal, None = nowhere, else a file
    echo: str = "log"
    backend: str = "auto"
    threads: int | None = None
    skip_runs: bool = False
    unbuffered: bool = False
    help: bool = False
    notes: list = field(default_factory=list)


def looks_like_lmp(argv) -> bool:
    """True when argv is lmp's (a switch first, or nothing at all with a script on stdin)."""
    if not argv:
        return not sys.stdin.isatty()
    return argv[0] in SWITCHES or argv[0] in UNSUPPORTED


def parse(argv) -> LmpArgs:
    """lmp's switches -> LmpArgs, with LAMMPS's refusals as one line."""
    a = LmpArgs()
    i = 0

    def take(n, what):
        nonlocal i
        vals = argv[i + 1:i + 1 + n]
        if len(vals) < n or any(v.startswith("-") and v not in ("-",) and not _number(v) for v in vals):
            raise MdgpuError(f"Invalid command-line argument: {argv[i]} needs {what}")
        i += 1 + n
        return vals

    while i < len(argv):
        word = argv[i]
        if word in UNSUPPORTED:
            raise MdgpuError(f"command-line switch {word} is not supported by mdgpu (one process, no MPI partitions)")
        key = SWITCHES.get(word)
        if key is None:
            raise MdgpuError(f"Invalid command-line argument: {word}")
        if key == "in":
            a.input = take(1, "a file name")[0]
        elif key == "var":
            name = take(1, "a name and at least one value")[0]
            values = []
            while i < len(argv) and not (argv[i].startswith("-") and not _number(argv[i])):
                values.append(argv[i])
                i += 1
            if not values:
                raise MdgpuError(f"Invalid command-line argument: -var {name} needs a value")
            a.variables[name] = values
        elif key == "log":
            v = take(1, "a file name or none")[0]
            a.log = None if v == "none" else v
        elif key == "screen":
            v = take(1, "a file name or none")[0]
            a.screen = None if v == "none" else v
        elif key == "echo":
            v = take(1, "none, screen, log or both")[0]
            if v not in ECHO:
                raise MdgpuError(f"Invalid command-line argument: -echo {v} (none, screen, log or both)")
            a.echo = v
        elif key == "suffix":
            v = take(1, "a suffix style")[0]
            if v in SUFFIX_BACKEND:
                a.backend = SUFFIX_BACKEND[v]
            else:
                a.notes.append(f"-sf {v} has no mdgpu equivalent; ignored")
        elif key == "package":
            style = take(1, "a package style")[0]
            rest = []
            while i < len(argv) and not argv[i].startswith("-"):
                rest.append(argv[i])
                i += 1
            if style == "omp":
                if not rest or not rest[0].isdigit():
                    raise MdgpuError("Invalid command-line argument: -pk omp needs a thread count")
                n = int(rest[0])
                a.threads = None if n == 0 else n  # LAMMPS: 0 = as many as OMP_NUM_THREADS
            else:
                a.notes.append(f"-pk {' '.join([style, *rest])} has no mdgpu equivalent; ignored")
        elif key == "kokkos":
            v = take(1, "on or off")[0]
            while i < len(argv) and not argv[i].startswith("-"):
                i += 1
            if v not in ("on", "off"):
                raise MdgpuError(f"Invalid command-line argument: -kokkos {v}")
            if v == "on":
                a.backend = "cuda"
        elif key == "cite":
            take(1, "screen, log or a file name")
            a.notes.append("-cite: mdgpu writes no citation report; ignored")
        elif key in ("nocite", "skiprun", "nonbuf", "help"):
            i += 1
            a.skip_runs |= key == "skiprun"
            a.unbuffered |= key == "nonbuf"
            a.help |= key == "help"
    return a


def _number(word):
    try:
        float(word)
        return True
    except ValueError:
        return False


def main(argv) -> int:
    """Run as lmp would: returns the exit status (errors are raised as MdgpuError)."""
    a = parse(argv)
    if a.help:
        sys.stdout.write(HELP)
        return 0
    for note in a.notes:
        print(f"WARNING: {note}", file=sys.stderr)
    from .lammps.script import run_script, run_string
    kwargs = dict(variables=a.variables, backend=a.backend, threads=a.threads, screen=a.screen,
                  log=a.log, skip_runs=a.skip_runs, echo=a.echo, unbuffered=a.unbuffered)
    if a.input is None:
        if sys.stdin.isatty():
            raise MdgpuError("no input script: give -in FILE or pipe the script to standard input")
        sim = run_string(sys.stdin.read(), label="<stdin>", **kwargs)
    else:
        sim = run_script(a.input, **kwargs)
    sim.close()
    return getattr(sim, "quit_status", 0)  # `quit N` in the script
