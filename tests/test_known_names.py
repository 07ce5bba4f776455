"""The table of LAMMPS names: it must hold what users write, strip accelerator suffixes, and reject
names LAMMPS does not have, so a refusal says "not supported by mdgpu" only for real LAMMPS names."""
import pytest

from mdgpu import styles
from mdgpu.lammps import known_names as kn
from mdgpu.lammps.commands import Commands
from mdgpu.lammps.script import FLOW

MET = {
    "command": "minimize compute fix change_box write_restart kspace_style read_restart balance "
               "neb/spin temper/npt fix_modify compute_modify run_style min_style",
    "fix": "npt deform nvt/sllod ave/time setforce wall/lj93 rigid/small nve langevin temp/csvr "
           "press/berendsen box/relax spring/self ave/chunk shake momentum",
    "compute": "rdf msd temp/partial pe/atom stress/atom chunk/atom temp ke/atom reduce "
               "property/atom com msd/chunk centro/atom cna/atom heat/flux",
    "pair": "lj/cut/coul/long eam/alloy tersoff lj/smooth/linear soft table hybrid/overlay lj/cut "
            "morse buck/coul/long sw eam/fs lj/charmm/coul/long zero",
    "bond": "harmonic fene morse", "angle": "harmonic charmm cosine/squared",
    "dihedral": "opls charmm harmonic", "improper": "harmonic cvff",
    "kspace": "pppm ewald pppm/tip4p", "atom": "atomic full charge sphere",
    "region": "block sphere prism", "dump": "atom custom xyz image",
    "min": "cg fire sd", "integrate": "verlet respa",
}


@pytest.mark.parametrize("kind", sorted(MET))
def test_names_users_meet_are_known(kind):
    missing = [name for name in MET[kind].split() if not kn.kind_of(kind, name)]
    assert missing == []


# The manual's tables at the time of writing: 114 commands, 277 fixes, 177 computes, 327 pair
# styles (more with the retired names); a few-percent change per release is normal, a big drop
# means a list was cut.
@pytest.mark.parametrize("table, low, high", [
    (kn.COMMANDS, 110, 200), (kn.FIX_STYLES, 270, 450), (kn.COMPUTE_STYLES, 170, 300),
    (kn.PAIR_STYLES, 320, 500), (kn.BOND_STYLES, 25, 60), (kn.ANGLE_STYLES, 25, 60),
    (kn.DIHEDRAL_STYLES, 15, 40), (kn.IMPROPER_STYLES, 12, 30), (kn.KSPACE_STYLES, 20, 40),
    (kn.ATOM_STYLES, 25, 50), (kn.DUMP_STYLES, 25, 60),
])
def test_table_sizes_fit_the_current_manual(table, low, high):
    assert low <= len(table) <= high


def test_accelerator_suffixes_resolve_to_the_base_style():
    assert kn.kind_of("pair", "lj/cut/omp")
    assert kn.kind_of("pair", "lj/cut/coul/long/gpu")
    assert kn.kind_of("pair", "eam/alloy/opt")
    assert kn.kind_of("pair", "lj/cut/kk/device")
    assert kn.kind_of("fix", "nve/kk/host")
    assert kn.kind_of("fix", "npt/intel")
    assert kn.kind_of("compute", "temp/kk")
    assert kn.base_name("lj/cut/kk/device") == "lj/cut"
    # a suffix on a name that is not a style does not make it one; no suffix alone is a style
    assert not kn.kind_of("pair", "lj/nonesuch/omp")
    assert not kn.kind_of("pair", "omp")


def test_made_up_and_misplaced_names_are_unknown():
    assert not kn.kind_of("pair", "lj/cut/wibble")
    assert not kn.kind_of("fix", "nvt/quantum-foam")
    assert not kn.kind_of("command", "minimise")
    assert not kn.kind_of("compute", "npt")   # a fix, not a compute
    assert not kn.kind_of("fix", "msd")       # a compute, not a fix
    assert not kn.kind_of("command", "nve")   # a fix style, not a command
    assert not kn.kind_of("command", "neb_spin")  # LAMMPS spells it neb/spin


def test_retired_names_are_known_and_kept_apart():
    assert kn.kind_of("pair", "reax/c") and kn.kind_of("command", "box")
    assert kn.kind_of("fix", "ave/spatial") and "lj/sdk" in kn._RETIRED_PAIR_STYLES


def test_unknown_kind_is_a_programming_error():
    with pytest.raises(ValueError, match="kind must be one of"):
        kn.kind_of("pairs", "lj/cut")


def test_names_are_clean_and_unsuffixed():
    for kind in kn.KINDS:
        for name in kn._KINDS[kind]:
            assert name == name.strip() and name and not name.startswith("/"), (kind, name)
            # accelerated variants are found through kind_of, never listed themselves
            assert kn.base_name(name) == name, (kind, name)


def test_every_command_mdgpu_runs_is_a_lammps_command():
    ours = {m[len("cmd_"):] for m in dir(Commands) if m.startswith("cmd_")} | set(FLOW)
    assert sorted(ours - kn.COMMANDS) == []


@pytest.mark.parametrize("kind", ["pair", "fix", "compute"])
def test_every_style_mdgpu_registers_is_a_lammps_style(kind):
    assert sorted(name for name in styles.load(kind) if not kn.kind_of(kind, name)) == []
