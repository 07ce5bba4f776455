"""Re-export: RanMars lives in the engine core (:mod:`mdgpu.random_mars`), where fix langevin uses it."""
from ..random_mars import RanMars  # noqa: F401
