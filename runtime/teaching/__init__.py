"""Teaching: the constrained teaching method's teaching phase, around the engine."""
