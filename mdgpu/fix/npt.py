"""``fix ID GROUP npt temp Tstart Tstop Tdamp iso|aniso|x|y|z Pstart Pstop Pdamp [couple ...]
[tchain N] [pchain N] [mtk yes|no] [tloop N] [ploop N] [nreset N] [drag D] [dilate all|GROUP]
[fixedpoint x y z]``: Nose-Hoover thermostat and MTK barostat (LAMMPS's fix npt; see nh.py)."""
from ..styles import fix_style
from .nh import FixNH


@fix_style("npt")
class FixNPT(FixNH):
    tstat_style = True
