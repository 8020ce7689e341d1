"""harness: drives the gear-set model and its FMU, and compares them with references."""
