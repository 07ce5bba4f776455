"""``fix ID GROUP nph iso|aniso|x|y|z Pstart Pstop Pdamp [keywords as npt, no temp]``: the MTK
barostat without a thermostat (LAMMPS's fix nph; see nh.py). The barostat's masses use the
temperature at the first set-up (or ``ptemp``)."""
from ..styles import fix_style
from .nh import FixNH


@fix_style("nph")
class FixNPH(FixNH):
    tstat_style = False
