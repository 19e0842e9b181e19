"""Will the planned replay buffers fit? A warning before a grid starts, not a guarantee."""

from __future__ import annotations

import psutil

from benchsuite.results import RunSpec

OBS_BYTES = 8
"""Observations are stored at the observation space's dtype: float64 for MuJoCo and Fetch."""


def replay_buffer_bytes(spec: RunSpec) -> int:
    """Planned bytes of the run's replay buffer at full capacity (0 if it has none).

    Per transition: observation and next observation, the action (float32), reward, done and
    timeout flags (float32), as stable-baselines3's buffers store them.
    """
    capacity = spec.config.get("buffer_size")
    if not isinstance(capacity, int):
        return 0
    obs = int(spec.env_info.get("obs_dim", 0))
    act = int(spec.env_info.get("action_dim", 0))
    return capacity * (2 * obs * OBS_BYTES + 4 * act + 12)


def memory_warning(
    specs: list[RunSpec], concurrent: int, available: int | None = None
) -> str | None:
    """A warning when the ``concurrent`` largest buffers exceed the available memory."""
    if not specs:
        return None
    available = psutil.virtual_memory().available if available is None else available
    sizes = sorted((replay_buffer_bytes(s) for s in specs), reverse=True)
    planned = sum(sizes[:concurrent])
    if planned <= available:
        return None
    gib = 2**30
    return (
        f"{concurrent} concurrent runs plan {planned / gib:.1f} GiB of replay buffers at full "
        f"capacity, but only {available / gib:.1f} GiB of memory is available: runs may be "
        "killed. Lower --workers or --set buffer_size=..."
    )
