"""Built-in algorithm plugins, registered through the ``benchsuite.algorithms`` entry points."""
