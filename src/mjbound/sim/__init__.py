"""Simulation: the stepping loop over one MjData or a `mujoco.batch.Batch`, one run
end to end, and a run's output files."""
