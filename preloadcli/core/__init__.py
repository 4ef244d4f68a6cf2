"""The core: pure functions on numpy arrays (kinematics, statics, kernels, intervals, certifier)."""
