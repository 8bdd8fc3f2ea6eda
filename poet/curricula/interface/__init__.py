"""The teacher interface (``teacher``) and the registry of teachers by name (``registry``)."""
