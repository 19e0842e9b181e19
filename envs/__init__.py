"""Environment plugins for benchsuite (registered through the ``benchsuite.envs`` entry points)."""
