"""The picture a running simulation refreshes every N steps: ``Simulation.run(until, view=N)``.

In a Jupyter kernel the image under the cell is replaced in place (an IPython display handle);
elsewhere the PNG file ``path`` (default ``lava_view.png`` in the working folder) is rewritten,
atomically, so an image viewer that reloads files follows the run; the first refresh says where.
Each picture frames the lava as it is and takes its colour range from it (the lava spreads and
its fields change), unlike ``lava-taichi render``, whose frames share one camera and one range. A
state without lava yet (a vent before its first particle) is not drawn.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable

import xarray as xr

from ..errors import RenderError
from .render import frame_for, scene_info
from .show import in_notebook, snapshot_image


class LiveView:
    """Draws the lava every ``every`` steps with ``lava-taichi render``'s field and view."""

    def __init__(self, every: int, path: str | Path = "lava_view.png", field: str | None = None,
                 view: str = "oblique", window_size: tuple[int, int] = (800, 533)):
        if isinstance(every, bool) or not isinstance(every, int) or every < 1:
            raise RenderError(f"view must be a number of steps >= 1 (or a LiveView), not "
                              f"{every!r}")
        self.every = every
        self.path = Path(path)
        self.field = field
        self.view = view
        self.window_size = tuple(window_size)
        self.steps = 0
        self.info: dict | None = None  # the scene's solids, vent and terrain, set by attach
        self._handle = None  # the IPython display handle, once an image is shown
        self._announced = False  # the file's name is told once

    def attach(self, scene) -> LiveView:
        """Read the solids, vent and terrain to draw from the simulation's scene."""
        self.info = scene_info(scene)
        return self

    def after_step(self, dataset: Callable[[], xr.Dataset]) -> None:
        """Count a step; on every ``every``-th, refresh the picture from ``dataset()``."""
        self.steps += 1
        if self.steps % self.every == 0:
            self.refresh(dataset())

    def refresh(self, ds: xr.Dataset) -> None:
        """Draw ``ds`` and show it: in place in Jupyter, else into the PNG file."""
        if ds.sizes["particle"] == 0:
            return
        frame = frame_for([ds], self.field, self.info or {}, self.view, self.window_size)
        image = snapshot_image(ds, frame)
        if in_notebook():
            self._show_inline(image)
            return
        if not self._announced:
            print(f"lava-taichi: the live view is {self.path}, redrawn every {self.every} steps",
                  file=sys.stderr)
            self._announced = True
        self.path.parent.mkdir(parents=True, exist_ok=True)
        temporary = self.path.with_name(f".{self.path.name}.tmp.png")
        image.save(temporary)
        os.replace(temporary, self.path)

    def _show_inline(self, image) -> None:
        from IPython.display import display

        if self._handle is None:
            self._handle = display(image, display_id=True)
        else:
            self._handle.update(image)


def live_view(view, scene) -> LiveView:
    """The LiveView of ``Simulation.run(view=...)``: a number of steps, or a LiveView as given
    (its step count goes on from one run call to the next)."""
    live = view if isinstance(view, LiveView) else LiveView(view)
    return live.attach(scene)
