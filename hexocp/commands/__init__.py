"""Sub-commands of the ``hexocp`` CLI, one module each (see :mod:`hexocp.cli`)."""
