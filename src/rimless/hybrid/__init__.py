"""The generic hybrid engine: flows, events, resets, records; it knows no model."""
