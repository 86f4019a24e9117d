"""The API reference: every public function and class of ``optiride.__all__`` has
numpydoc sections (Parameters and Returns, or Attributes for a class) and appears in
docs/api.md, which mkdocstrings renders (``mkdocs build --strict`` in .ci/run)."""

import inspect
import re
from pathlib import Path

import pytest

import optiride

API_PAGE = Path(__file__).resolve().parents[1] / "docs" / "api.md"
PUBLIC = [n for n in optiride.__all__ if not n.startswith("__")]


def _sections(doc):
    """The numpydoc section titles of a docstring (a title line over a dashed line)."""
    lines = inspect.cleandoc(doc or "").splitlines()
    return {a.strip() for a, b in zip(lines, lines[1:])
            if b.strip() and set(b.strip()) == {"-"} and len(b.strip()) >= len(a.strip()) > 0}


@pytest.mark.parametrize("name", PUBLIC)
def test_public_api_has_numpydoc_sections_and_a_reference_entry(name):
    obj = getattr(optiride, name)
    if not (inspect.isclass(obj) or inspect.isfunction(obj)):
        return                              # a table (GAIN_COLUMNS, METRICS): no sections
    found = _sections(obj.__doc__)
    if inspect.isclass(obj):
        assert {"Parameters", "Attributes"} & found, (name, found)
        for meth_name, meth in vars(obj).items():
            if inspect.isfunction(meth) and not meth_name.startswith("_"):
                takes = len(inspect.signature(meth).parameters) > 1     # beyond self
                need = {"Parameters", "Returns"} if takes else {"Returns"}
                assert need <= _sections(meth.__doc__), \
                    (f"{name}.{meth_name}", _sections(meth.__doc__))
    else:
        assert {"Parameters", "Returns"} <= found, (name, found)
    entries = set(re.findall(r"(?m)^::: ([\w.]+)", API_PAGE.read_text()))
    assert f"{obj.__module__}.{obj.__qualname__}" in entries, name


def test_the_section_reader_reads_sections():
    doc = """Summary.

    Parameters
    ----------
    x : int
        A number.

    Returns
    -------
    int
    """
    assert _sections(doc) == {"Parameters", "Returns"}
    assert _sections("No sections here.") == set()


def test_the_command_reference_page_is_current(load_script):
    """docs/cli.md is what ``python docs/gen_cli.py`` writes from the parsers now (run
    it after changing an option)."""
    gen = load_script(API_PAGE.parent / "gen_cli.py")
    assert (API_PAGE.parent / "cli.md").read_text(encoding="utf-8") == gen.page(), \
        "docs/cli.md is stale: python docs/gen_cli.py"
