"""Interactive runs: changes logged, exact rewind, branches, background play."""
import os

import numpy as np
import pytest

import mdgpu
from conftest import INPUTS
from mdgpu.interactive import Interactive, benchmark_loop, render_png


def make(name="in.langevin", cells=5, **kw):
    text = open(os.path.join(INPUTS, name)).read().replace(
        "region          box block 0 10 0 10 0 10", f"region          box block 0 {cells} 0 {cells} 0 {cells}")
    path = os.path.join(os.environ.get("PYTEST_TMP", "/tmp"), f"interactive_{name}_{os.getpid()}")
    with open(path, "w") as fh:
        fh.write(text)
    sim = mdgpu.Simulation.from_lammps(path, variables={"steps": 0}, backend="cpu")
    return Interactive(sim, **kw)


@pytest.mark.parametrize("name", ["in.langevin", "in.nvt"])
def test_rewind_then_forward_is_bitwise_the_same_run(name):
    it = make(name, chunk=10, checkpoint_every=2)
    it.advance(40)
    it.set_temperature(1.6)          # logged change at step 40
    it.advance(23)
    x63 = it.sim.positions.copy()
    v63 = it.sim.velocities.copy()
    it.advance(30)
    it.rewind(30)                    # back to 63: inside a chunk, after the logged change
    assert it.sim.step == 63
    np.testing.assert_array_equal(it.sim.positions, x63)
    np.testing.assert_array_equal(it.sim.velocities, v63)
    it.rewind(40)                    # back across the change, to 23
    it.advance(40)                   # forward again through it
    np.testing.assert_array_equal(it.sim.positions, x63)


@pytest.mark.parametrize("name", ["in.langevin", "in.nvt"])
def test_replay_from_the_first_checkpoint_is_the_same_run(name):
    """The first chunk after the script's own run: its set-up must evaluate the same forces
    as a replay from the step-0 checkpoint. (It once asked for energies because the script's
    thermo layout was still current at that set-up, and the energy kernel's force bits differ
    from the forces-only kernel's: notebook 05's intermittent rewind mismatch.)"""
    it = make(name, chunk=10, checkpoint_every=5)
    it.advance(20)
    x20 = it.sim.positions.copy()
    v20 = it.sim.velocities.copy()
    it.rewind(20)                    # the step-0 checkpoint, nothing to replay
    it.advance(20)
    np.testing.assert_array_equal(it.sim.positions, x20)
    np.testing.assert_array_equal(it.sim.velocities, v20)
    it.advance(10)
    it.rewind(10)                    # from the step-0 checkpoint again, replaying 20 steps
    np.testing.assert_array_equal(it.sim.positions, x20)


def test_change_after_rewind_forks_and_keeps_the_old_future():
    it = make(chunk=10, checkpoint_every=1)
    it.advance(50)
    it.set_temperature(2.0)
    it.advance(50)
    x100 = it.sim.positions.copy()
    it.rewind(70)                    # step 30, before the change at 50
    it.rescale_velocities(0.5)       # a new change in the past: new branch
    assert len(it.branches) == 1
    old = it.branches[0]
    assert [c.kind for c in old.log] == ["temperature"] and old.end_step == 100
    assert [c.kind for c in it.log] == ["rescale"]
    it.advance(70)
    assert not np.array_equal(it.sim.positions, x100)


def test_branch_is_independent():
    it = make(chunk=10)
    it.advance(20)
    other = it.branch()
    other.set_timestep(0.002)
    other.advance(20)
    it.advance(20)
    assert it.sim.dt == 0.005 and other.sim.dt == 0.002
    assert not np.array_equal(it.sim.positions, other.sim.positions)


def test_thermostat_off_and_on_and_background_play():
    it = make("in.nvt", chunk=10)
    it.thermostat(False)
    assert [f.style for f in it.sim.fixes] == ["nve"]
    it.play()
    import time
    time.sleep(0.5)
    it.pause()
    assert not it.playing and it.sim.step > 0 and it.sim.step % 10 == 0
    it.thermostat(True)
    assert [f.style for f in it.sim.fixes] == ["nvt"]


def test_memory_is_bounded_and_stated():
    it = make(chunk=10, checkpoint_every=1, depth=4)
    it.advance(100)
    assert len(it.checkpoints) == 4 and min(it.checkpoints) == 70
    per_atom = it.memory_bytes / (5 * it.sim.state.natoms)  # 4 checkpoints + the chunk start
    assert per_atom < 120
    with pytest.raises(mdgpu.MdgpuError, match="cannot rewind to step 10: the oldest checkpoint is step 70"):
        it.rewind(90)


def test_render_and_headless_fps():
    it = make(chunk=10)
    png = render_png(it.frame, color="speed")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    res = benchmark_loop(it, frames=3, steps_per_frame=10)
    assert res["fps"] > 0 and it.sim.step == 30
