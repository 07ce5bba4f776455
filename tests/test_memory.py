"""Fail fast on size (issue 16): memory estimates refuse before allocating, and loops and
per-type tables take work linear in their size (counted, not timed). The estimate's accuracy
against the measured peak is validation/memory_estimate.py (not a unit test: it runs 256k atoms)."""
from __future__ import annotations

import contextlib
import io
import math
import re
import tracemalloc

import numpy as np
import pytest

import mdgpu
from mdgpu import cli, memory
from mdgpu.lammps import script as script_mod
from mdgpu.lammps.variables import Variables
from mdgpu.pair._base import PairStyle

from conftest import write

FCC = """units lj
lattice fcc 0.8442
region b block 0 {n} 0 {n} 0 {n}
create_box 1 b
create_atoms 1 box
"""
RUN = "mass 1 1.0\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0\nrun 0\n"


def test_parse_size():
    assert memory.parse_size("8G") == 8_000_000_000
    assert memory.parse_size("2GiB") == 2 * 2**30
    assert memory.parse_size("500mb") == 500_000_000
    assert memory.parse_size("1.5k") == 1500
    assert memory.parse_size(4096) == 4096
    for bad in ("8X", "", "-1G", "0", "G", "1e999G"):
        with pytest.raises(mdgpu.MdgpuError):
            memory.parse_size(bad)


def test_billion_atom_lattice_refused_without_allocating(tmp_path, monkeypatch):
    """1e9 lattice points (630^3 fcc cells): one line with the estimate and the limit, and no
    big allocation on the way (tracemalloc: numpy's allocations are traced)."""
    monkeypatch.chdir(tmp_path)
    tracemalloc.start()
    try:
        with pytest.raises(mdgpu.MdgpuError) as err:
            mdgpu.Simulation.from_string(FCC.format(n=630), backend="reference", max_memory="64G")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    text = str(err.value)
    assert "\n" not in text
    m = re.search(r"create_atoms on (\S+) lattice points needs an estimated ([\d.]+) GiB of memory, more than "
                  r"(the [\d.]+ \w+ available|the limit of 59\.6 GiB \(--max-memory\))$", text)
    assert m, text
    assert float(m.group(1)) == pytest.approx(4 * 632**3, rel=1e-3)  # plus a cell of margin
    assert float(m.group(2)) * 2**30 == pytest.approx(memory.lattice_bytes(4 * 632**3), rel=1e-2)
    assert peak < 100e6, peak


def test_max_memory_refuses_the_run_before_the_backend_allocates(tmp_path, monkeypatch):
    """4000 atoms are created within a 3 MB limit (lattice estimate ~1.8 MB) but the cpu run
    (state, ghosts, cells, neighbour rows: ~5 MB) is refused at set-up, before attach."""
    monkeypatch.chdir(tmp_path)
    attached = []
    from mdgpu.backends.cpu import CPUBackend
    monkeypatch.setattr(CPUBackend, "attach", lambda self, *a: attached.append(1))
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_string(FCC.format(n=10) + RUN, backend="cpu", max_memory="3MB")
    est = re.search(r"the run \(4000 atoms, 1 atom types, cpu backend, double\) needs an estimated ([\d.]+) MiB "
                    r"of memory, more than the limit of 2\.86 MiB \(--max-memory\)$", str(err.value))
    assert est, str(err.value)
    assert 3.0 < float(est.group(1)) < 20.0
    assert attached == []


def test_cli_max_memory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.x").write_text(FCC.format(n=4) + RUN)

    def run(*extra):
        errs = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(errs):
            rc = cli.main(["run", "in.x", "--log", "none", "--backend", "reference", *extra])
        return rc, errs.getvalue().strip()
    assert run("--max-memory", "lots") == (1, "ERROR: mdgpu: invalid memory size 'lots' (examples: 8G, 500MB, 2GiB)")
    rc, text = run("--max-memory", "10k")
    assert rc == 1 and re.fullmatch(r"ERROR: in\.x:5: create_atoms: create_atoms on 1372 lattice points needs an "
                                    r"estimated 268 KiB of memory, more than the limit of 9\.77 KiB \(--max-memory\)",
                                    text), text
    assert run("--max-memory", "1G") == (0, "")


def test_neighbor_bins_bound_on_every_backend(tmp_path):
    """LAMMPS refuses more than 2^31-1 neighbour bins; so does mdgpu, at set-up, whatever the
    backend (1 atom in a 1e4 box with a 0.001 cutoff: 2.9e14 bins)."""
    text = ("units lj\nregion b block 0 10000 0 10000 0 10000\ncreate_box 1 b\ncreate_atoms 1 single 1 1 1\n"
            "mass 1 1\npair_style lj/cut 0.001\npair_coeff 1 1 1 1\nrun 1\n")
    with pytest.raises(mdgpu.MdgpuError, match=r"Too many neighbor bins: 2\.93e\+14 for the box "
                       r"\(10000 x 10000 x 10000\) and neighbour cutoff 0\.301"):
        mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="reference")


def test_create_box_many_types_refused():
    with pytest.raises(mdgpu.MdgpuError, match=r"create_box with 1000000 atom types \(per-type tables\) needs an "
                       r"estimated 87\.3 TiB of memory"):
        mdgpu.Simulation.from_string("region b block 0 1 0 1 0 1\ncreate_box 1000000 b", backend="reference")


def test_loop_variable_next_is_constant_work():
    """next on a loop of 1e6 values neither builds nor copies a list of them (it did: 1e5
    passes took 29 s); the values are LAMMPS's, zero-padded with pad."""
    vs = Variables()
    tracemalloc.start()
    try:
        vs.define("i", "loop", ["1000000"])
        for _ in range(10):
            assert vs.next("i")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200_000, peak
    assert vs.text("i") == "11"
    vs.define("p", "loop", ["8", "12", "pad"])
    seen = [vs.text("p")]
    while vs.next("p"):
        seen.append(vs.text("p"))
    assert seen == ["08", "09", "10", "11", "12"] and not vs.exists("p")


@pytest.mark.parametrize("passes", [200])
def test_jump_label_work_is_linear(tmp_path, monkeypatch, passes):
    """A label loop after 300 other lines: the lines looked at per pass do not grow with the
    file (jump scanned the whole file for its label on every pass)."""
    calls = [0]
    real = script_mod.strip_comment

    def counting(text):
        calls[0] += 1
        return real(text)
    monkeypatch.setattr(script_mod, "strip_comment", counting)
    counts = []
    for n in (passes, 2 * passes):
        calls[0] = 0
        text = "# pad\n" * 300 + f"label a\nvariable i loop {n}\nnext i\njump SELF a\nvariable done equal 1\n"
        sim = mdgpu.Simulation.from_lammps(write(tmp_path, text), backend="reference")
        assert sim.variables.exists("done") and not sim.variables.exists("i")
        counts.append(calls[0])
    # each extra pass executes 3 lines (variable, next, jump); a rescan would add 300 more
    assert counts[1] - counts[0] <= 4 * passes, counts


class _Eps(PairStyle):
    """A two-coefficient style mixed as the lj family, for counting the work of pair_coeff."""
    style = "test/eps"
    coeff_names = ("epsilon", "sigma")

    def mix_pair(self, i, j, v):
        eps, sig, cut = v["epsilon"], v["sigma"], self.cut
        return ((memory_mix_energy(eps[i, i], eps[j, j], sig[i, i], sig[j, j], self.mix),
                 memory_mix_distance(sig[i, i], sig[j, j], self.mix)),
                memory_mix_distance(cut[i, i], cut[j, j], self.mix))


from mdgpu.pair._base import mix_distance as memory_mix_distance, mix_energy as memory_mix_energy  # noqa: E402


def test_pair_coeff_star_star_is_one_call_per_row(monkeypatch):
    calls = [0]
    real = PairStyle.set

    def counting(self, i, j, *vals):
        calls[0] += 1
        return real(self, i, j, *vals)
    monkeypatch.setattr(PairStyle, "set", counting)
    p = _Eps(ntypes=300, cut_global=2.5)
    p.coeff(["*", "*", "1.0", "1.0"])
    assert calls[0] == 300  # rows, not 300*301/2 pairs
    assert p.setflag[1:, 1:][np.triu_indices(300)].all() and not np.tril(p.setflag[1:, 1:], -1).any()


@pytest.mark.parametrize("rule", ["geometric", "arithmetic", "sixthpower"])
def test_row_mixing_matches_lammps_formulas(rule):
    """Mixed cross terms (row-at-a-time) against LAMMPS's mix_energy / mix_distance written out
    per pair here; set cross terms are kept, the tables symmetric."""
    rng = np.random.default_rng(7)
    nt = 6
    p = _Eps(ntypes=nt, cut_global=2.5)
    p.mix = rule
    eps, sig, rc = rng.uniform(0.5, 2.0, nt + 1), rng.uniform(0.8, 1.3, nt + 1), rng.uniform(2.0, 3.0, nt + 1)
    for t in range(1, nt + 1):
        p.set(t, t, eps[t], sig[t], rc[t])
    p.set(2, 5, 0.25, 0.75, 1.5)
    m, cut = p.mixed()
    # Python floats: their ** is libm's pow, as LAMMPS's (numpy's float64 power may differ in the last bit)
    eps, sig, rc = eps.tolist(), sig.tolist(), rc.tolist()

    def dist(a, b):
        if rule == "geometric":
            return math.sqrt(a * b)
        if rule == "arithmetic":
            return 0.5 * (a + b)
        return (0.5 * (a**6.0 + b**6.0)) ** (1.0 / 6.0)
    for i in range(1, nt + 1):
        for j in range(1, nt + 1):
            a, b = min(i, j), max(i, j)
            if (a, b) == (2, 5):
                want = (0.25, 0.75, 1.5)
            elif a == b:
                want = (eps[a], sig[a], rc[a])
            elif rule == "sixthpower":
                s1, s2 = sig[a], sig[b]
                want = (2.0 * math.sqrt(eps[a] * eps[b]) * s1**3.0 * s2**3.0 / (s1**6.0 + s2**6.0), dist(s1, s2),
                        dist(rc[a], rc[b]))
            else:
                want = (math.sqrt(eps[a] * eps[b]), dist(sig[a], sig[b]), dist(rc[a], rc[b]))
            assert (m["epsilon"][i, j], m["sigma"][i, j], cut[i, j]) == want
