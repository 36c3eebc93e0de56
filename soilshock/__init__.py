"""soilshock: shock, blast and impact loading of soft soils by Godunov's method."""

__version__ = "0.1.0"
