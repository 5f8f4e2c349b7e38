"""The command line a newcomer reads: every option's help (text, default, range, choices), error lines
named by their subcommand, the ``align`` report's wording, and a light ``invpose --help``."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys

import pytest

from invpose.cli import build_parser, main
from invpose.cli._common import HelpFormatter

#: The exit code of bad input or usage (the command-line contract, ARCHITECTURE.md and docs/cli.md).
EXIT_BAD_INPUT = 2
#: Raw reStructuredText or German figure names have no place in a terminal.
FORBIDDEN = re.compile(r"``|:(func|mod|class|meth|data|attr):|`[^`]+`_|\bAbb\.")


def _subparsers(parser: argparse.ArgumentParser, prefix: str = "invpose"):
    """``(prog, parser)`` for every parser below ``parser`` (``invpose listing fit`` included)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield f"{prefix} {name}", sub
                yield from _subparsers(sub, f"{prefix} {name}")


PARSERS = dict(_subparsers(build_parser()))


def _options(parser: argparse.ArgumentParser):
    return [a for a in parser._actions if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]


def _rendered(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    """The help line of ``action`` exactly as ``--help`` expands it."""
    fmt = parser._get_formatter()
    return fmt._expand_help(action) if action.help else ""


def test_every_subcommand_is_walked():
    assert {"invpose align", "invpose camrot", "invpose listing fit", "invpose listing figure",
            "invpose calibrate", "invpose batch", "invpose search"} <= set(PARSERS)


@pytest.mark.parametrize("prog", sorted(PARSERS))
def test_every_option_has_readable_help(prog):
    parser = PARSERS[prog]
    assert parser.prog == prog and isinstance(parser._get_formatter(), HelpFormatter)
    assert parser.description and not FORBIDDEN.search(parser.description), parser.description
    for action in _options(parser):
        name = "/".join(action.option_strings) or action.dest
        text = _rendered(parser, action)
        assert text.strip(), f"{prog} {name}: no help"
        assert not FORBIDDEN.search(text), f"{prog} {name}: {text}"
        if action.option_strings and action.nargs != 0 and not action.required:  # takes a value, optional
            assert "default" in text.lower(), f"{prog} {name}: the default is not shown: {text}"
        span = getattr(action.type, "span", "")
        if span:
            assert span in text, f"{prog} {name}: the range {span} is not shown: {text}"
        for choice in action.choices or ():
            assert str(choice) in text or str(choice) in parser.format_usage(), f"{prog} {name}: {choice}"
    assert not FORBIDDEN.search(parser.format_help())


def test_top_level_help_is_readable():
    text = build_parser().format_help()
    assert not FORBIDDEN.search(text) and "exit codes" in text


def test_order_range_is_said_and_enforced(capsys):
    inv = PARSERS["invpose invariants"]
    order = next(a for a in inv._actions if a.dest == "order")
    assert "3..20" in _rendered(inv, order) and "default: 4" in _rendered(inv, order)
    assert build_parser().parse_args(["invariants", "x.ply", "--order", "20"]).order == 20
    for bad in ("2", "21", "4.5"):
        with pytest.raises(SystemExit) as exc:
            main(["invariants", "x.ply", "--order", bad])
        assert exc.value.code == EXIT_BAD_INPUT
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("invpose invariants: argument --order: "), err
        assert "3..20" in err


def test_calibrate_help_documents_the_pose_file():
    text = PARSERS["invpose calibrate"].format_help()
    for key in ('"R"', '"t"', "X2 = R X1 + t", "x1,y1,x2,y2"):
        assert key in text, key


def _error_line(capsys, argv) -> str:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    assert code == EXIT_BAD_INPUT and out == "" and err.count("\n") == 1, (code, out, err)
    return err


@pytest.mark.parametrize("argv, prefix", [
    (["camrot", "missing_a.png", "missing_b.png", "--focal", "500"], "invpose camrot: "),  # InputError
    (["camrot", "a.png", "b.png", "--focal", "-1"], "invpose camrot: argument --focal: "),  # usage
    (["invariants", "missing.ply"], "invpose invariants: "),
    (["listing", "fit", "missing.csv"], "invpose listing fit: "),
    (["calibrate", "--image-size", "640", "480"], "invpose calibrate: "),  # --pair is required
    (["batch", "x", "--out", "t.csv", "--bogus"], "invpose batch: unrecognized arguments: --bogus"),
    (["listing"], "invpose listing: a subcommand is required"),
])
def test_errors_name_the_subcommand(capsys, tmp_path, monkeypatch, argv, prefix):
    monkeypatch.chdir(tmp_path)
    err = _error_line(capsys, argv)
    assert err.startswith(prefix) and "error:" not in err and "usage" not in err, err


def test_align_names_a_rotoreflection_as_such(capsys):
    code = main(["align", "--allow-reflection", "--seed", "5"])  # this seed draws det R = -1
    out = capsys.readouterr().out
    assert code == 0
    assert "copy rotoreflected" in out and "recovered rotoreflection R" in out and "reflection: yes" in out
    assert "recovered rotation" not in out and "reflection: no" not in out
    assert re.search(r"^conditioning [\d.e-]+ \(.*0 = undetermined", out, re.M)
    assert re.search(r"^ambiguity [\d.e-]+ \(.*undetermined", out, re.M)


def test_align_names_a_rotation_as_such(capsys):
    assert main(["align", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "recovered rotation R" in out and "reflection: no (det R = +1)" in out


def test_help_imports_no_heavy_library():
    heavy = ["scipy", "trimesh", "matplotlib", "SimpleITK", "nibabel", "dask", "kingdon", "skimage", "cv2",
             "pandas", "pyarrow", "imageio", "tifffile", "pydicom"]
    code = ("import sys, invpose.cli as c; c.build_parser().format_help(); "
            f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({heavy!r})))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True).stdout
    assert out.strip() == "[]", out
