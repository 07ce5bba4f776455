"""Writes the notebooks (no outputs) from the cell sources kept here: python notebooks/make_notebooks.py"""
import nbformat as nbf, sys

def nb(cells, path):
    n = nbf.v4.new_notebook()
    n.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    for kind, src in cells:
        if kind == "md":
            n.cells.append(nbf.v4.new_markdown_cell(src))
        else:
            cell = nbf.v4.new_code_cell(src)
            if kind == "params":  # papermill injects its parameters after the cell tagged so
                cell.metadata["tags"] = ["parameters"]
            n.cells.append(cell)
    nbf.write(n, path)

nb([
("md", "# Quick start: run `inputs/in.lj` from Python\n\nLAMMPS's own Lennard-Jones benchmark, run by mdgpu's numba CPU backend. Sizes are set small at the top so the notebook runs in seconds; set `SCALE = 1` for the real 32000-atom benchmark. All numbers are in LAMMPS `lj` units."),
("code", "import os\nimport matplotlib.pyplot as plt\nimport numpy as np\nimport mdgpu\n\nROOT = os.path.abspath(\"..\") if os.path.basename(os.getcwd()) == \"notebooks\" else os.getcwd()"),
("params", "SCALE = 0.5      # in.lj's x, y, z multipliers: 0.5 -> 4000 atoms, 1 -> 32000\nSTEPS = 100"),
("code", "sim = mdgpu.Simulation.from_lammps(os.path.join(ROOT, \"inputs\", \"in.lj\"),\n                                   variables={\"x\": SCALE, \"y\": SCALE, \"z\": SCALE}, backend=\"cpu\",\n                                   skip_runs=True)\nsim.thermo_settings.every = 10\nsim.keep(every=10)\nsim.run(STEPS)\nprint(sim.state.natoms, \"atoms,\", sim.step, \"steps, loop time\", round(sim.loop_time, 3), \"s\")"),
("md", "The thermo table is a dict of numpy arrays keyed by LAMMPS's column names; it plots itself."),
("code", "axes = sim.thermo.plot(\"Temp\", \"E_pair\", \"TotEng\", \"Press\")\nplt.tight_layout()\nassert abs(sim.thermo[\"TotEng\"][-1] - sim.thermo[\"TotEng\"][0]) < 0.02  # NVE: total energy kept"),
("md", "## The final frame\nA slab of the box seen along z, coloured by speed."),
("code", "x = sim.positions\nspeed = np.linalg.norm(sim.velocities, axis=1)\nL = sim.box.lengths\nslab = x[:, 2] < 0.25 * L[2]\nfig, ax = plt.subplots(figsize=(5, 5))\nsc = ax.scatter(x[slab, 0], x[slab, 1], c=speed[slab], s=8, cmap=\"viridis\")\nax.set_aspect(\"equal\"); ax.set_xlabel(\"x (sigma)\"); ax.set_ylabel(\"y (sigma)\")\nfig.colorbar(sc, label=\"speed (sigma/tau)\")\nprint(f\"mean speed {speed.mean():.3f}, T = {sim.thermo['Temp'][-1]:.4f}\")"),
("md", "## Structure with MDAnalysis\n`sim.universe()` is an MDAnalysis Universe over the kept frames (lengths in sigma, times in tau)."),
("code", "import mdgpu.analysis as an\nr, g = an.rdf(sim.universe(\"wrapped\"), bins=80, r_max=3.0)\nplt.figure(); plt.plot(r, g); plt.xlabel(\"r (sigma)\"); plt.ylabel(\"g(r)\")\nprint(\"first peak at r =\", round(float(r[np.argmax(g)]), 3))"),
], "notebooks/01_quickstart.ipynb")

nb([
("md", "# Diffusion in a Lennard-Jones liquid\n\nMean-squared displacement with MDAnalysis's `EinsteinMSD` at a few temperatures, and the diffusion coefficient from its slope, D = MSD / (6 t) at long times. Small system and short runs (set at the top) so the notebook finishes quickly; lj units throughout."),
("code", "import os\nimport matplotlib.pyplot as plt\nimport numpy as np\nimport mdgpu\nfrom MDAnalysis.analysis.msd import EinsteinMSD\n\nROOT = os.path.abspath(\"..\") if os.path.basename(os.getcwd()) == \"notebooks\" else os.getcwd()"),
("params", "TEMPERATURES = [1.0, 1.5, 2.0]\nEQUIL, PROD, EVERY = 1000, 2000, 20\nCELLS = 5  # fcc cells per side: 500 atoms"),
("code", "template = open(os.path.join(ROOT, \"inputs\", \"in.nvt\")).read().replace(\n    \"region          box block 0 10 0 10 0 10\", f\"region          box block 0 {CELLS} 0 {CELLS} 0 {CELLS}\")\nos.makedirs(\"nb_work\", exist_ok=True)\npath = os.path.join(\"nb_work\", \"in.diffusion\")\nopen(path, \"w\").write(template)\n\nresults = {}\nfor T in TEMPERATURES:\n    sim = mdgpu.Simulation.from_lammps(path, variables={\"t\": T, \"steps\": EQUIL}, backend=\"cpu\")\n    sim.keep(every=EVERY)\n    sim.run(PROD)\n    msd = EinsteinMSD(sim.universe(\"unwrapped\"), select=\"all\", msd_type=\"xyz\", fft=False).run()\n    t = np.arange(msd.n_frames) * EVERY * sim.dt\n    half = len(t) // 2\n    slope = np.polyfit(t[half:], msd.results.timeseries[half:], 1)[0]\n    results[T] = (t, msd.results.timeseries, slope / 6.0, sim.thermo[\"Temp\"][-len(t):].mean())\n    print(f\"T target {T}: mean T {results[T][3]:.3f}, D = {results[T][2]:.4f} sigma^2/tau\")"),
("code", "fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))\nfor T, (t, m, D, Tm) in results.items():\n    a1.plot(t, m, label=f\"T = {T}\")\na1.set_xlabel(\"t (tau)\"); a1.set_ylabel(\"MSD (sigma^2)\"); a1.legend()\nTs = list(results)\nDs = [results[T][2] for T in Ts]\na2.plot(Ts, Ds, \"o-\"); a2.set_xlabel(\"T\"); a2.set_ylabel(\"D (sigma^2/tau)\")\nplt.tight_layout()\nassert all(np.diff(Ds) > 0), \"diffusion must speed up with temperature\""),
], "notebooks/04_diffusion.ipynb")

nb([
("md", "# Validate a run against LAMMPS\n\nThe same input in LAMMPS (the `lammps` Python module) and in mdgpu, from the same initial state: step-0 energies and forces at full precision, the thermo series while the two trajectories are still close, production means with block-averaged errors, the energy drift (econserve) of both engines, and g(r) from each engine's own dump via MDAnalysis. Small run lengths at the top keep it quick."),
("code", "import os, json\nimport matplotlib.pyplot as plt\nimport matplotlib.image as mpimg\nfrom mdgpu.validate import validate\n\nROOT = os.path.abspath(\"..\") if os.path.basename(os.getcwd()) == \"notebooks\" else os.getcwd()\nINPUT = os.path.join(ROOT, \"inputs\", \"in.melt\")"),
("params", "STEPS = 1500\nOUT = os.path.join(\"nb_work\", \"validate-melt\")"),
("code", "rep = validate(INPUT, steps=STEPS, out_dir=OUT, progress=False, frames=30)\nfor c in rep.checks:\n    print(f\"{'pass' if c.passed else 'FAIL'}  {c.name}: {c.value}  (limit {c.limit})\")\nprint(\"verdict:\", \"PASS\" if rep.passed else \"FAIL\")"),
("md", "The report folder holds `report.md`, `report.json` and the plots; here are the overlays."),
("code", "pngs = sorted(p for p in os.listdir(OUT) if p.endswith(\".png\"))\nfor name in pngs:\n    plt.figure(figsize=(8, 5)); plt.imshow(mpimg.imread(os.path.join(OUT, name))); plt.axis(\"off\"); plt.title(name)\nfigures = rep.figures()\nprint(json.dumps({k: figures[k] for k in (\"step0_epair_rel\", \"step0_force_rel\", \"first_divergence\", \"mean_z\")}, indent=1))\nassert rep.passed and figures[\"step0_epair_rel\"] < 1e-10"),
], "notebooks/02_validate_against_lammps.ipynb")

nb([
("md", "# Speed against error\n\n`mdgpu bench --quick`: backend x precision x timestep on in.lj-type systems, and LAMMPS (serial, `-sf opt`, `-sf omp`) on the same inputs in the same invocation; each configuration's throughput next to its error (NVE drift, mean PE against the LAMMPS double reference in units of its statistical error). The numbers depend on the machine this runs on."),
("code", "import os, json\nimport matplotlib.pyplot as plt\nimport matplotlib.image as mpimg\nfrom mdgpu.bench.cli import main as bench"),
("params", "OUT = os.path.join(\"nb_work\", \"bench\")"),
("code", "# a reduced quick matrix so the notebook stays under two minutes; mdgpu bench --quick is the full quick one\nassert bench([\"--quick\", \"--precisions\", \"double,single\", \"--repeats\", \"1\", \"--steps\", \"100\", \"--out\", OUT]) == 0\nres = json.load(open(os.path.join(OUT, \"bench.json\")))\nprint(open(os.path.join(OUT, \"bench.md\")).read() if os.path.exists(os.path.join(OUT, \"bench.md\")) else sorted(os.listdir(OUT)))"),
("code", "pngs = sorted(p for p in os.listdir(OUT) if p.endswith(\".png\"))\nassert pngs, \"the bench writes a speed-vs-error plot\"\nfor name in pngs:\n    plt.figure(figsize=(8, 6)); plt.imshow(mpimg.imread(os.path.join(OUT, name))); plt.axis(\"off\"); plt.title(name)"),
], "notebooks/03_speed_vs_error.ipynb")

nb([
("md", "# Interactive: watch, change, step backward\n\nThe run advances in chunks in a background thread; changes (temperature target, timestep, thermostat on/off, LJ parameters, a velocity rescale) are logged with their step; `rewind` restores the nearest checkpoint and re-runs forward to the exact step, bit for bit. In a live notebook the view below updates while it plays; in CI a fixed script of actions drives it and the assertions check the outcome."),
("code", "import os, time\nimport numpy as np\nimport mdgpu\nfrom mdgpu.interactive import Interactive, LiveView, benchmark_loop\n\nROOT = os.path.abspath(\"..\") if os.path.basename(os.getcwd()) == \"notebooks\" else os.getcwd()"),
("params", "CELLS = 6  # fcc cells per side: 864 atoms"),
("code", "text = open(os.path.join(ROOT, \"inputs\", \"in.nvt\")).read().replace(\n    \"region          box block 0 10 0 10 0 10\", f\"region          box block 0 {CELLS} 0 {CELLS} 0 {CELLS}\")\nos.makedirs(\"nb_work\", exist_ok=True)\nopen(\"nb_work/in.live\", \"w\").write(text)\nsim = mdgpu.Simulation.from_lammps(\"nb_work/in.live\", variables={\"steps\": 0}, backend=\"cpu\")\nit = Interactive(sim, chunk=10, checkpoint_every=5)"),
("code", "view = LiveView(it, max_fps=4)\nview.widget  # controls: play/pause, temperature slider, rewind"),
("md", "A fixed script of actions (what a user would click):"),
("code", "it.play(); time.sleep(1.0); it.pause()\nstep_a, T_a = it.sim.step, it.frame.temperature\nx_a = it.sim.positions.copy()\nview.temp.value = 2.0          # the slider logs a temperature change\nit.advance(400)\nT_hot = it.frame.temperature\nit.rewind(400)                  # back to the moment of the change\nassert it.sim.step == step_a and np.array_equal(it.sim.positions, x_a)\nit.advance(400)\nassert it.frame.temperature == T_hot  # the same future again, bit for bit\nprint(f\"after play: step {step_a}, T {T_a:.2f}; 400 steps after the target went to 2.0: T {T_hot:.2f}; rewind exact\")\nprint(f\"checkpoints held: {len(it.checkpoints)}, {it.memory_bytes / 1e6:.1f} MB\")\nassert T_hot > T_a + 0.3"),
("code", "res = benchmark_loop(it, frames=10, steps_per_frame=10)\nprint(f\"{res['natoms']} atoms: {res['fps']:.1f} frames/s at {res['steps_per_frame']} steps per frame (run + copy + render)\")"),
], "notebooks/05_interactive.ipynb")

nb([
("md", "# Build and change a system from Python\n\nNo script file: `mdgpu.lj_fluid` sets up an fcc-started LJ fluid, `sim.command` changes it in LAMMPS's own words (as the lammps module's `command`), `sim.run(..., callback=...)` watches it. The last cell checks that the same thing written as a LAMMPS input script gives the same thermo rows, bit for bit. lj units."),
("code", "import os\nimport matplotlib.pyplot as plt\nimport numpy as np\nimport mdgpu"),
("params", "CELLS = 4         # fcc cells per side: 256 atoms\nTEMPERATURE = 1.2\nSTEPS = 400"),
("code", "sim = mdgpu.lj_fluid(cells=CELLS, density=0.8, temperature=TEMPERATURE, seed=2026, thermo=50, backend=\"cpu\")\nsim.command(\"thermo_style custom step temp pe etotal press\")\nsim.run(STEPS // 2)\nsim.commands_list([\"unfix 1\", f\"fix 1 all nvt temp {TEMPERATURE} 2.0 0.5\"])  # heat it up\nseen = []\nsim.run(STEPS // 2, every=50, callback=lambda s: seen.append((s.step, s.get_thermo(\"temp\"))))\nprint(\"temperatures seen by the callback:\", [(st, round(t, 3)) for st, t in seen])\naxes = sim.thermo.plot(\"Temp\", \"PotEng\", \"TotEng\")"),
("md", "The same run as a LAMMPS input script, executed with `Simulation.from_lammps`:"),
("code", "script = f\"\"\"units lj\natom_style atomic\nlattice fcc 0.8\nregion box block 0 {CELLS} 0 {CELLS} 0 {CELLS}\ncreate_box 1 box\ncreate_atoms 1 box\nmass 1 1.0\nvelocity all create {TEMPERATURE} 2026 loop geom\npair_style lj/cut 2.5\npair_coeff 1 1 1.0 1.0 2.5\nneighbor 0.3 bin\nneigh_modify delay 0 every 20 check no\ntimestep 0.005\nfix 1 all nve\nthermo 50\nthermo_style custom step temp pe etotal press\nrun {STEPS // 2}\nunfix 1\nfix 1 all nvt temp {TEMPERATURE} 2.0 0.5\nrun {STEPS // 2}\n\"\"\"\nos.makedirs(\"nb_work\", exist_ok=True)\nopen(\"nb_work/in.same\", \"w\").write(script)\nref = mdgpu.Simulation.from_lammps(\"nb_work/in.same\", backend=\"cpu\")\nassert list(ref.thermo) == list(sim.thermo)\nfor col in ref.thermo:\n    assert np.array_equal(ref.thermo[col], sim.thermo[col]), col\nassert np.array_equal(ref.positions, sim.positions)\nprint(\"Python-built run and script: identical thermo rows\", list(sim.thermo), \"and positions\")"),
], "notebooks/06_python_api.ipynb")
