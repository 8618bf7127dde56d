"""The command reference in ``docs/cli.md``, generated from the typer app: ``python -m prcli.cli.reference [--check]``.

Every command and sub-command of :data:`prcli.cli.app`, in the order the app lists them, gets its usage line,
its docstring's first paragraph and a table of its arguments and options (names, type, default, help), as
``--help`` has them but with no terminal width, colour or wrapping. The text goes between the two marker
comments :data:`START` and :data:`END`; the rest of the file (the hand-written contract) is left as it is.
``--check`` writes nothing and exits 1, in one line naming the file, when that part is not current (CI runs it).
"""

from __future__ import annotations

import argparse
import re
import sys
from enum import Enum
from pathlib import Path
from typing import Any

#: the file the reference goes into
DOC = Path(__file__).resolve().parents[2] / "docs" / "cli.md"
START = "<!-- reference:start -->"
END = "<!-- reference:end -->"
#: what the generated part opens with, under the start marker
PREAMBLE = (
    "## Every command and option\n\n"
    "Generated from the typer app by `python -m prcli.cli.reference` (CI checks it is current with `--check`): "
    "edit the commands' docstrings and help texts, not this section. Every command also takes `--help`."
)


def _plain(text: str) -> str:
    """Help text as the console shows it: rich markup rendered to plain text (typer's rich markup mode)."""
    from rich.markup import render

    return render(text).plain


def _escape(text: str) -> str:
    """Markdown-safe text for a table cell or a paragraph; its `code spans` are kept (unless they hold a ``|``)."""

    def prose(part: str) -> str:
        part = part.replace("\\", "\\\\").replace("*", "\\*").replace("<", "&lt;")
        part = part.replace("|", "\\|").replace("[", "\\[").replace("]", "\\]")
        return re.sub(r"(?<![A-Za-z0-9])_|_(?![A-Za-z0-9])", r"\\_", part)  # an intraword _ is no emphasis

    pieces = re.split(r"(`[^`]+`)", " ".join(text.split()))
    return "".join(p if p.startswith("`") and "|" not in p else prose(p.strip("`") if p.startswith("`") else p) for p in pieces)


def _code(text: str) -> str:
    """``text`` as a code span, or escaped prose where it holds a ``|`` (which would split a table cell)."""
    return "" if not text else (f"`{text}`" if "|" not in text and "`" not in text else _escape(text))


def _names(param: Any) -> str:
    """An option's spellings (``--lambda, -l``; ``--progress / --no-progress``), an argument's display name."""
    if param.param_type_name == "argument":
        return (param.metavar or param.name) + ("..." if param.nargs != 1 else "")
    names = ", ".join(param.opts)
    return names + (" / " + ", ".join(param.secondary_opts) if param.secondary_opts else "")


def _type(param: Any, ctx: Any) -> str:
    """The value's type as ``--help`` names it (``int``, ``list[float]``, a metavar); empty for a flag."""
    if getattr(param, "is_flag", False) or getattr(param, "count", False):
        return "flag"
    if param.param_type_name == "option" and param.metavar is not None:
        return str(param.metavar)
    return str(param.display_type(ctx)).removeprefix("<").removesuffix(">")


def _default(param: Any, ctx: Any) -> str:
    """The default as ``--help`` shows it, ``required`` for a required parameter, empty for none."""
    if param.required:
        return "required"
    if isinstance(param.show_default, str):
        return param.show_default
    if param.show_default is False:
        return ""
    value = param.get_default(ctx, call=False)

    def one(v: Any) -> str:
        if v is None:
            return ""
        if callable(v):
            return "(dynamic)"
        return str(v.value) if isinstance(v, Enum) else str(v)

    if getattr(param, "is_bool_flag", False):
        if param.secondary_opts:
            return (param.opts if value else param.secondary_opts)[0]
        return param.opts[0] if value else ""
    if isinstance(value, (list, tuple)):
        return ", ".join(s for s in map(one, value) if s)
    return one(value)


def _params_table(cmd: Any, ctx: Any) -> str:
    """A Markdown table of the command's visible arguments and options (``--help`` itself left out)."""
    params = [p for p in cmd.params if not p.hidden]
    if not params:
        return "No arguments or options but `--help`."
    rows = ["| name | type | default | help |", "|---|---|---|---|"]
    for p in params:
        kind = "argument " if p.param_type_name == "argument" else ""
        help_ = _escape(_plain(getattr(p, "help", None) or ""))
        default = _default(p, ctx)
        cells = [kind + _code(_names(p)), _escape(_type(p, ctx)), default if p.required else _code(default), help_]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def _commands(cmd: Any, ctx: Any) -> list[tuple[Any, Any]]:
    """The command and every sub-command under it, depth first, each with its context, as the app lists them."""
    import typer

    out = [(cmd, ctx)]
    if hasattr(cmd, "list_commands"):
        for name in cmd.list_commands(ctx):
            sub = cmd.get_command(ctx, name)
            if sub is not None and not sub.hidden:
                out += _commands(sub, typer.Context(sub, parent=ctx, info_name=name))
    return out


def command_paths() -> list[str]:
    """Every command's path (``prcli``, ``prcli train``, ``prcli plot curves``, ...), as the reference lists them."""
    return [ctx.command_path for _, ctx in _walk()]


def _walk() -> list[tuple[Any, Any]]:
    import typer

    from prcli.cli import app

    root = typer.main.get_command(app)
    return _commands(root, typer.Context(root, info_name="prcli"))


def render() -> str:
    """The generated part of ``docs/cli.md``, markers included, ending in a newline."""
    sections = [START, PREAMBLE]
    for cmd, ctx in _walk():
        usage = " ".join([ctx.command_path, *cmd.collect_usage_pieces(ctx)])
        first = _plain((cmd.help or "").strip()).split("\n\n")[0]
        sections += [f"### {ctx.command_path}", f"```text\n{usage}\n```"]
        if first:
            sections.append(_escape(first))
        sections.append(_params_table(cmd, ctx))
    return "\n\n".join([*sections, END]) + "\n"


def updated(text: str) -> str:
    """``text`` with its generated part replaced by :func:`render` (appended, after a blank line, if absent)."""
    start, end = text.find(START), text.find(END)
    if start < 0 and end < 0:
        return (text.rstrip("\n") + "\n\n" if text.strip() else "") + render()
    if start < 0 or end < start:
        raise ValueError(f"the markers {START} and {END} are not in that order, once each")
    return text[:start] + render().rstrip("\n") + text[end + len(END) :]


def main(argv: list[str] | None = None) -> int:
    """Write the reference into the file (0), or with ``--check`` say whether it is current (0) or stale (1)."""
    parser = argparse.ArgumentParser(prog="python -m prcli.cli.reference", description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if the file's reference is stale")
    parser.add_argument("--path", type=Path, default=DOC, help="the Markdown file (default: docs/cli.md)")
    args = parser.parse_args(argv)
    path: Path = args.path
    shown = path.relative_to(Path.cwd()) if path.is_absolute() and path.is_relative_to(Path.cwd()) else path
    text = path.read_text() if path.is_file() else ""
    try:
        new = updated(text)
    except ValueError as err:
        print(f"error: {shown}: {err}", file=sys.stderr)
        return 1
    if args.check:
        if new != text:
            fix = "run python -m prcli.cli.reference"
            print(f"{shown} is stale: its command reference differs from the app; {fix}", file=sys.stderr)
            return 1
        return 0
    if new != text:
        path.write_text(new)
        print(f"wrote {shown}")
    else:
        print(f"{shown} is current")
    return 0


if __name__ == "__main__":
    sys.exit(main())
