"""Closed-loop MuJoCo simulation of the hexapod, built from the same URDF (needs ``hexocp[sim]``)."""
