"""The ``mosaic`` command.

Subcommands live one per module in :mod:`mosaicrun.commands`; each module
defines ``NAME``, ``HELP`` (one line), ``EXAMPLE``, ``add_arguments(parser)``
and ``run(args) -> int``, and may define ``demo(out_dir) -> list[Path]`` with
``DEMO_ORDER`` to add a step to ``mosaic demo``. Modules import only the
standard library at top level so that ``--help`` answers at once; the heavy
imports happen inside ``run``.

Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 internal error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import re
import sys
from types import ModuleType

PROG = "mosaic"


class UsageError(Exception):
    """Raised by the parser instead of printing usage and exiting."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        # '-5e-3' is a number, not an option (argparse knows only '-5' and '-0.005'): pure shear's strains
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message):  # one line, not usage + message
        raise UsageError(f"{self.prog}: {message} (see '{self.prog} --help')")


def command_modules() -> list[ModuleType]:
    """The subcommand modules, sorted by name."""
    from . import commands

    mods = []
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mods.append(importlib.import_module(f"{commands.__name__}.{info.name}"))
    return mods


class _Version(argparse.Action):
    """--version without importing the packages (and numpy) for every --help."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        from globalchart import __version__

        print(f"{PROG} {__version__}")
        parser.exit()


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    parser = _Parser(prog=PROG, description="Geometry of fracture mosaics on the global chart "
                     "(n̄, v̄, p in 2D; f̄, v̄ in 3D).",
                     epilog="Run 'mosaic demo --out demo-out' for the bundled samples end to end.")
    parser.add_argument("--version", action=_Version, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    table = {}
    for mod in command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP,
                           epilog=f"example:\n  {mod.EXAMPLE}" if getattr(mod, "EXAMPLE", "") else None,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        mod.add_arguments(p)
        table[mod.NAME] = mod
    return parser, table


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    import warnings

    # the libraries' own warnings (GEOS on NaN coordinates, an empty legend) are not the user's to read:
    # what matters reaches the report's warnings and its one line on stderr
    warnings.filterwarnings("ignore", module=r"(shapely|matplotlib|numpy|scipy|trimesh|skimage|PIL)(\.|$)")
    default_show = warnings.showwarning

    def one_line(message, category, filename, lineno, file=None, line=None):
        if category.__module__.startswith(("mosaicrun", "globalchart", "mosaic2d", "mosaic3d", "dem")):
            _say(f"{PROG}: warning: {message}")          # ours: one line, no source line
        else:
            default_show(message, category, filename, lineno, file, line)

    warnings.showwarning = one_line
    try:
        parser, table = build_parser()
        args = parser.parse_args(argv)
        if not args.command:      # a usage error (DESIGN.md): the help, and exit status 2
            parser.print_help(sys.stderr)
            return 2
        return int(table[args.command].run(args) or 0)
    except UsageError as exc:
        _say(str(exc))
        return 2
    except Exception as exc:  # noqa: BLE001 - classified below, imported late to keep --help light
        return _fail(exc)
    except KeyboardInterrupt as exc:  # a sweep's message says what is saved, how to resume
        _say(f"{PROG}: interrupted" + (f": {exc}" if str(exc) else ""))
        return 130
    except SystemExit as exc:  # argparse --help / --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2


def _fail(exc: Exception) -> int:
    from globalchart.errors import MosaicError

    if isinstance(exc, BrokenPipeError):  # `mosaic ... | head`: the reader left, nothing to say
        _quiet_stdout()
        return 0
    if isinstance(exc, MosaicError):
        _say(f"{PROG}: error: {exc}")
        return 2
    if isinstance(exc, (FileNotFoundError, IsADirectoryError, PermissionError, NotADirectoryError)):
        _say(f"{PROG}: error: {exc.strerror or exc}: {exc.filename}")
        return 2
    if isinstance(exc, MemoryError):
        _say(f"{PROG}: error: out of memory; try a smaller input or a lighter --preset")
        return 2
    if os.environ.get("MOSAIC_DEBUG"):
        raise exc
    _say(f"{PROG}: internal error: {type(exc).__name__}: {exc} (set MOSAIC_DEBUG=1 for a traceback)")
    return 1


def _quiet_stdout() -> None:
    # Python flushes stdout again at exit; point it at /dev/null so that flush cannot fail.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _say(line: str) -> None:
    sys.stderr.write(line.replace("\n", " ") + "\n")


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
