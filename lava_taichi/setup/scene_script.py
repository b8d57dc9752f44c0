"""A user's scene script, loaded and built with its mistakes told in one line.

``scene.load_script`` imports a script; a syntax error in it would surface as Python's
traceback, and a ``build`` that forgets its ``return`` as an AttributeError deep inside a run.
These two wrappers turn both into a ``SceneError`` naming the script (``file:line: message``
for the syntax error), as the command line shows a user's mistakes.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from ..errors import SceneError
from ..parameters import Params
from .scene import Scene, load_script


def load_scene_script(path: str | Path) -> ModuleType:
    """``load_script``, with a syntax error in the script as ``file:line: message``."""
    try:
        return load_script(path)
    except SyntaxError as error:
        where = f"{error.filename or path}:{error.lineno}" if error.lineno else str(path)
        line = f" ({error.text.strip()})" if error.text and error.text.strip() else ""
        raise SceneError(f"{where}: {error.msg}{line}: the scene script does not parse; fix "
                         "it and run again") from None


def build_scene(script: ModuleType, params: Params) -> Scene:
    """``script.build(params)``, checked to be a Scene."""
    scene = script.build(params)
    if not isinstance(scene, Scene):
        raise SceneError(f"build(params) of the scene script {script.__file__} returned "
                         f"{type(scene).__name__}, not a Scene: end it with return Scene(...)")
    return scene
