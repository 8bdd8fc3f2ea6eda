"""Policy networks and policy files."""
