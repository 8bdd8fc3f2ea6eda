"""poet: open-ended curriculum learning of legged locomotion (learning, curricula, CLI)."""

__version__ = "0.1.0"
