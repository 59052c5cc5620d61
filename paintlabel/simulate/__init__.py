"""``paintlabel simulate``: painted-cloth recordings (and their ground truth) from MuJoCo."""

from paintlabel.simulate.config import SimulateConfig
from paintlabel.simulate.stage import SimulateSummary, simulate

__all__ = ["SimulateConfig", "SimulateSummary", "simulate"]
