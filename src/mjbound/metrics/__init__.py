"""Post-processing of recorded runs: the documented log, strides, push ends, the
summary and the energy bookkeeping. Nothing here steps a simulation."""
