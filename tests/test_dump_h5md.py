"""dump h5md: the PyPI lammps wheel has no H5MD package, so the file is checked through two
readers that are not ours (h5py on the H5MD layout, MDAnalysis's H5MDReader) against the
engine's own state at the written steps, captured bit for bit by a run callback."""
import numpy as np
import pytest

import mdgpu

h5py = pytest.importorskip("h5py")

SCRIPT = """
units           lj
atom_style      atomic
lattice         fcc 0.8442
region          box block 0 3 0 3 0 3
create_box      2 box
create_atoms    1 box
set             type 1 type/fraction 2 0.3 4321
mass            * 1.0
velocity        all create 3.0 87287 loop geom
pair_style      lj/cut 2.5
pair_coeff      * * 1.0 1.0 2.5
fix             1 all nve
group           light type 2
dump            d {group} h5md 10 {path} {elements}
"""


def run(tmp_path, elements, group="all", steps=40, modify=""):
    path = str(tmp_path / "t.h5")
    sim = mdgpu.Simulation.from_string(SCRIPT.format(path=path, elements=elements, group=group) + modify)
    seen = {}

    def record(s):
        st = s.state
        sel = np.flatnonzero(st.in_group(s.groups.bit(group))) if group != "all" else np.arange(st.natoms)
        sel = sel[np.argsort(st.ids[sel])]
        seen[s.step] = dict(x=st.x[sel].copy(), v=st.v[sel].copy(), f=st.f[sel].copy(),
                            image=st.image[sel].copy(), types=st.types[sel].copy(),
                            L=np.array(st.box.lengths, dtype=float))
    sim.run(steps, every=10, callback=record)
    sim.close()
    return path, seen, sim


def test_h5md_elements_equal_the_state(tmp_path):
    path, seen, _ = run(tmp_path, "position image velocity every 2 force species every 4 author 'A. User'")
    with h5py.File(path, "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 0]
        assert f["h5md/author"].attrs["name"] == "A. User"
        p = f["particles/all"]
        assert list(p["position/step"]) == [0, 10, 20, 30, 40]
        assert list(p["velocity/step"]) == [0, 20, 40]
        assert list(p["species/step"]) == [0, 40]
        assert list(p["force/step"]) == [0, 10, 20, 30, 40]
        np.testing.assert_array_equal(p["position/time"][:], np.array([0, 10, 20, 30, 40]) * 0.005)
        for k, step in enumerate(p["position/step"]):
            np.testing.assert_array_equal(p["position/value"][k], seen[step]["x"])
            np.testing.assert_array_equal(p["image/value"][k], seen[step]["image"])
            np.testing.assert_array_equal(p["force/value"][k], seen[step]["f"])
            np.testing.assert_array_equal(p["box/edges/value"][k], seen[step]["L"])
        for k, step in enumerate(p["velocity/step"]):
            np.testing.assert_array_equal(p["velocity/value"][k], seen[step]["v"])
        for k, step in enumerate(p["species/step"]):
            np.testing.assert_array_equal(p["species/value"][k], seen[step]["types"])
        assert [b.decode() if isinstance(b, bytes) else b for b in p["box"].attrs["boundary"]] == ["periodic"] * 3


def test_h5md_read_by_mdanalysis_and_appends_after_close(tmp_path):
    path, seen, sim = run(tmp_path, "position velocity", group="light", modify="dump_modify d unwrap yes\n")
    sim.run(20)  # after close(): appended, not overwritten
    sim.close()
    from MDAnalysis.coordinates.H5MD import H5MDReader
    r = H5MDReader(path, convert_units=False)  # lj numbers carry no unit attributes (as LAMMPS writes them)
    assert [ts.data["step"] for ts in r] == [0, 10, 20, 30, 40, 50, 60]
    ts = r[2]
    s = seen[20]
    np.testing.assert_allclose(ts.positions, s["x"] + s["image"] * s["L"], rtol=0, atol=1e-5)  # float32 in MDA
    np.testing.assert_allclose(ts.dimensions[:3], s["L"], rtol=1e-6)
    assert r.n_atoms == len(s["x"]) < 108


@pytest.mark.parametrize("elements,message", [
    ("image position", "Illegal dump h5md command: image must follow position"),
    ("position every 0", "Illegal dump h5md command"),
    ("position bogus", "Invalid argument to dump h5md: bogus"),
    ("position author a author b", "Illegal dump h5md command: author argument repeated"),
    ("position box", "Invalid number of arguments in dump h5md"),
    ("position file_from x", "dump h5md file_from is not supported by mdgpu"),
])
def test_h5md_refusals(tmp_path, elements, message):
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_string(SCRIPT.format(path=str(tmp_path / "t.h5"), elements=elements, group="all"))
    assert message in str(err.value)


def test_h5md_needs_an_element(tmp_path):
    with pytest.raises(mdgpu.MdgpuError) as err:
        mdgpu.Simulation.from_string(SCRIPT.format(path=str(tmp_path / "t.h5"), elements="", group="all"))
    assert "Illegal dump h5md command" in str(err.value)
