//! Deployment: policy bundle, runtime, sim-to-sim, G1 adapter.
