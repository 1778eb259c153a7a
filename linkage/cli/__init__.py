"""The ``linkage`` command line."""
