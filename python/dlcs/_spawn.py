"""The one rule of starting worker processes from a script: the ``if __name__ == "__main__":`` guard.

Local runs and a Dask ``LocalCluster`` start their workers with multiprocessing's *spawn* method
(:mod:`dlcs.runners`: polars' thread pool does not survive a fork). A spawned worker imports the
main script again (as ``__mp_main__``) before it can take work; a sweep called at the script's top
level would then start again inside every worker, and Python stops it there, which the caller sees
as a ``BrokenProcessPool`` some seconds later. :func:`check_main_guard` finds that case before any
process starts and says what to write instead (DECISIONS N4).
"""

from __future__ import annotations

import ast
import sys
import types
from functools import cache
from pathlib import Path

GUARD_HELP = (
    "{what} starts worker processes, which import your script {script} again: put the code that "
    "starts runs under `if __name__ == \"__main__\":` (see docs/tutorial.md, 'Many runs'), or pass "
    "jobs=1 to run in this process"
)


@cache
def _guarded_lines(path: str) -> frozenset[int]:
    """The lines of ``path`` inside an ``if __name__ == "__main__":`` block (its body)."""
    try:
        tree = ast.parse(Path(path).read_text(encoding="utf-8"), filename=path)
    except (OSError, SyntaxError, UnicodeDecodeError, ValueError):
        return frozenset()
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "__name__" in ast.unparse(node.test) and "__main__" in ast.unparse(node.test):
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return frozenset(lines)


def unguarded_call_line() -> int | None:
    """The line of the main script's top-level code that (directly or through functions) called
    us outside an ``if __name__ == "__main__":`` block; None if there is no such line (a guarded
    call, an interactive session, a notebook, ``python -c``, a test runner)."""
    main = sys.modules.get("__main__")
    script = getattr(main, "__file__", None)
    if not script or not str(script).endswith(".py"):
        return None
    spec = getattr(main, "__spec__", None)
    if spec is not None and (spec.name == "__main__" or str(spec.name).endswith(".__main__")):
        # `python -m package`, a directory or a zip: multiprocessing does not run a __main__.py
        # again in its workers (multiprocessing.spawn._fixup_main_from_name).
        return None
    script = str(Path(script).resolve())
    frame: types.FrameType | None = sys._getframe(1)
    top = None
    while frame is not None:
        code = frame.f_code
        if code.co_name == "<module>" and frame.f_globals.get("__name__") in ("__main__", "__mp_main__"):
            try:
                if str(Path(code.co_filename).resolve()) == script:
                    top = frame.f_lineno
            except OSError:
                pass
        frame = frame.f_back
    if top is None or top in _guarded_lines(script):
        return None
    return top


def check_main_guard(what: str) -> None:
    """Raise a RuntimeError naming the script and line when ``what`` (about to spawn worker
    processes) was called from the main script's unguarded top level."""
    line = unguarded_call_line()
    if line is not None:
        script = getattr(sys.modules["__main__"], "__file__", "?")
        raise RuntimeError(GUARD_HELP.format(what=what, script=f"{script} (line {line})"))
