"""The built-in teachers, one module per registered name (``open-poet`` is ``open_poet``)."""
