"""The walkers: one folder each (parameters, derivation, compiled terms, model)."""
