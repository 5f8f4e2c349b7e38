"""Subcommands of the ``invpose`` CLI, one module per topic (see :mod:`invpose.cli`)."""
