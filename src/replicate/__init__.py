"""Replication of 'Impact of Gear Backlash Function on the Dynamic Behavior of Helical Gear
Transmission Systems': backlash fits, the 3-DOF helical-gear model, sweeps, Lyapunov exponents."""

__version__ = "0.1.0"
