"""Graceful stop requests for a running run: a signal, or a ``stop.request`` file.

The harness checks :meth:`StopRequest.requested` between training chunks; when set, the run
checkpoints, is marked interrupted and exits. The file form works for every executor (a Ray
worker on another machine sees it on the shared results storage). A second signal in the
same process stops at once.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path

STOP_FILE = "stop.request"


class StopRequest:
    """Set by SIGINT/SIGTERM (once installed) or by a ``stop.request`` file in the run dir."""

    def __init__(self, run_dir: Path) -> None:
        self.file = run_dir / STOP_FILE
        self.signalled = False

    def install_handlers(self) -> None:
        """First SIGINT/SIGTERM: request a graceful stop. Second: exit at once."""

        def handler(signum: int, frame: object) -> None:
            if self.signalled:
                os._exit(128 + signum)
            self.signalled = True

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)

    def clear(self) -> None:
        self.file.unlink(missing_ok=True)

    @property
    def requested(self) -> bool:
        return self.signalled or self.file.exists()


def request_stop(run_dir: Path) -> None:
    """Ask the run in ``run_dir`` to checkpoint and stop at its next chunk boundary."""
    (run_dir / STOP_FILE).touch()
