"""The numpydoc rule, checked per parameter on every public function, method and class.

A name is public when it is in its module's ``__all__`` or does not start with ``_``; it is
checked in the module that defines it, when no component of that module's name starts with
``_``, in the four packages ``mbs_jitter``, ``structures``, ``nastran_io`` and ``mbs_io``.
The rule, as :func:`api_docs.numpydoc_problems` checks it with ``numpydoc.docscrape``:

1. It has a docstring, and numpydoc parses it without a warning.
2. Every parameter of its signature (``self`` and ``cls`` aside; ``*args`` and ``**kwargs``
   only if the docstring lists them, as ``*args`` and ``**kwargs``) is listed under
   Parameters or Other Parameters; for a class, in the class's docstring or in its
   ``__init__``'s. A class that inherits its constructor is checked where it is defined.
3. Every field of a dataclass, a NamedTuple or a pydantic model is listed under Parameters
   or Attributes; a pydantic field whose ``Field`` carries a ``description`` counts as listed
   (the scenario's tables state each field's text, unit and source there, once, and
   ``docs/reference-case.md`` is generated from it).
4. Nothing is listed under Parameters or Other Parameters that the signature (or, for a
   class, the constructor and the fields) lacks.
5. Every entry of Parameters, Other Parameters and Attributes has the form ``name : type``
   with its description indented below; every entry of Returns and Yields is ``name : type``
   or ``type``, its description indented below. A type is not a sentence: it does not end
   with a period and has at most :data:`api_docs.MAX_TYPE_WORDS` words, a bracketed group
   (``[...]``, ``(...)``, ``{...}``) counting as one word.
6. A function or method that returns a value (an annotation other than ``None``, or,
   unannotated, a ``return <value>`` in its own body) has a Returns section; a generator has
   a Yields section. Properties are not checked for it (their docstring is the attribute's).
7. A typer command (a function registered on a ``typer.Typer`` app of its module or of a
   package above it, or one with a parameter whose default is a ``typer.Option(...)`` or
   ``typer.Argument(...)``) is checked by this rule instead of 2, 4 and 6: typer prints its
   docstring as the command's ``--help`` (the summary line first, also the line of the
   command's listing) and each parameter's ``help=`` as that option's line. It has a
   docstring; every parameter (a ``typer.Context`` aside) has a ``typer.Option`` or
   ``typer.Argument`` default with a non-empty ``help``; and it has no Parameters or Other
   Parameters section, which ``--help`` would print after the options' own lines.

Modules in :data:`NOT_YET_CONVERTED` are skipped, and the test fails for one of them that
already keeps the rule: the set only shrinks.
"""

from __future__ import annotations

import textwrap

import pytest
from api_docs import MAX_TYPE_WORDS, numpydoc_problems, public_modules

PACKAGES = ("mbs_jitter", "structures", "nastran_io", "mbs_io")

#: modules whose docstrings are not yet in the numpydoc form of the rule above
NOT_YET_CONVERTED = frozenset({
    # rewritten on other branches at the time of the conversion (the budget, the jobs, the command
    # line, the mirror, the sources, the campaign, and the pointing, signals, plotting, sources-table
    # and SADM co-simulation modules); to be converted once those rewrites land. Their packages'
    # __init__ and mbs_jitter.config.limits keep the rule already and are checked (the compiled kernels,
    # mbs_jitter._kernels, are private by the naming rule above)
    "mbs_jitter.budget.calibrate.findings", "mbs_jitter.budget.calibrate.gearbox",
    "mbs_jitter.budget.calibrate.paper", "mbs_jitter.budget.calibrate.parameters", "mbs_jitter.budget.calibrate.probe",
    "mbs_jitter.budget.closed_loop",
    "mbs_jitter.budget.frequency", "mbs_jitter.budget.loop", "mbs_jitter.budget.plots", "mbs_jitter.budget.report",
    "mbs_jitter.budget.screen", "mbs_jitter.budget.source_plots",
    "mbs_jitter.budget.sources.case", "mbs_jitter.budget.sources.frequency", "mbs_jitter.budget.sources.response",
    "mbs_jitter.budget.sources.sweep", "mbs_jitter.budget.sources.time_domain",
    "mbs_jitter.budget.study",
    "mbs_jitter.jobs.budget", "mbs_jitter.jobs.calibrate", "mbs_jitter.jobs.campaign",
    "mbs_jitter.jobs.demo", "mbs_jitter.jobs.fsm", "mbs_jitter.jobs.hifi", "mbs_jitter.jobs.lft",
    "mbs_jitter.jobs.model", "mbs_jitter.jobs.nastran", "mbs_jitter.jobs.sadm",
    "mbs_jitter.jobs.structure", "mbs_jitter.jobs.view",
    "mbs_jitter.cli.budget",
    "mbs_jitter.plotting",
    "mbs_jitter.sadm.cosim", "mbs_jitter.sadm.simulate",
})

MODULES = public_modules(PACKAGES)


@pytest.mark.parametrize("module_name", MODULES)
def test_numpydoc_rule(module_name):
    problems = numpydoc_problems(module_name)
    if module_name in NOT_YET_CONVERTED:
        assert problems, f"{module_name} keeps the numpydoc rule now: remove it from NOT_YET_CONVERTED"
        pytest.skip(f"{module_name}: not yet converted ({len(problems)} problems)")
    assert not problems, f"{len(problems)} problems:\n" + "\n".join(problems)


def test_not_yet_converted_names_modules():
    """A name in the set that is not a checked module would skip nothing and hide a typo."""
    assert NOT_YET_CONVERTED <= set(MODULES), sorted(NOT_YET_CONVERTED - set(MODULES))


_SAMPLE = '''
"""A sample module."""
from dataclasses import dataclass

__all__ = ["good", "sentence_type", "missing", "extra", "no_returns", "Table"]


def good(x: float, *args, flag: bool = False) -> float:
    """Twice ``x``.

    Parameters
    ----------
    x : float
        the value.
    flag : bool, optional
        a flag.

    Returns
    -------
    float
        ``2 x``.
    """
    return 2 * x


def sentence_type(x):
    """A sentence as the type.

    Parameters
    ----------
    x : the value, in m.
    """


def missing(x, y):
    """One parameter left out.

    Parameters
    ----------
    x : float
        the value.
    """


def extra(x):
    """A parameter the signature lacks.

    Parameters
    ----------
    x : float
        the value.
    z : float
        not a parameter.
    """


def no_returns(x):
    """A value returned, no Returns section.

    Parameters
    ----------
    x : float
        the value.
    """
    return x


@dataclass
class Table:
    """A dataclass with one field undocumented.

    Attributes
    ----------
    a : float
        the first field.
    """

    a: float
    b: float
'''


def test_rule_refuses_each_breach(tmp_path, monkeypatch):
    """Each breach of the rule in a sample module is reported, and only those."""
    (tmp_path / "docstring_rule_sample.py").write_text(textwrap.dedent(_SAMPLE))
    monkeypatch.syspath_prepend(str(tmp_path))
    problems = numpydoc_problems("docstring_rule_sample")
    assert not [p for p in problems if ".good:" in p]
    assert any(".sentence_type: Parameters entry 'x'" in p and "ends with a period" in p for p in problems)
    assert any(".sentence_type: Parameters entry 'x'" in p and "no description" in p for p in problems)
    assert ["docstring_rule_sample.missing: parameter 'y' not under Parameters"] == \
        [p for p in problems if ".missing:" in p]
    assert ["docstring_rule_sample.extra: documents 'z', which the signature lacks"] == \
        [p for p in problems if ".extra:" in p]
    assert ["docstring_rule_sample.no_returns: returns a value but has no Returns section"] == \
        [p for p in problems if ".no_returns:" in p]
    assert ["docstring_rule_sample.Table: field 'b' under neither Parameters nor Attributes"] == \
        [p for p in problems if ".Table:" in p]


_COMMAND_SAMPLE = '''
"""A sample command-line module."""
import typer

__all__ = ["app", "good", "no_help", "no_docstring", "with_parameters", "plain"]

app = typer.Typer()


def good(
    path: str = typer.Argument(..., help="the input file"),
    quiet: bool = typer.Option(False, "--quiet", help="print nothing"),
) -> None:
    """Read PATH and print what it holds.

    The summary line above is the command's line in the listing.
    """


def no_help(
    path: str = typer.Argument(..., help="the input file"),
    quiet: bool = typer.Option(False, "--quiet"),
) -> None:
    """An option without its help."""


def no_docstring(path: str = typer.Argument(..., help="the input file")) -> None:
    pass


def with_parameters(quiet: bool = typer.Option(False, "--quiet", help="print nothing")) -> None:
    """A Parameters section that --help would print.

    Parameters
    ----------
    quiet : bool
        print nothing.
    """


def plain(count):
    """Registered on the app, a parameter with no typer default."""


app.command("plain")(plain)
'''


def test_command_rule_refuses_each_breach(tmp_path, monkeypatch):
    """A typer command is documented by its docstring and its options' help, with no Parameters
    section: each breach in a sample module is reported, and only those."""
    (tmp_path / "docstring_command_sample.py").write_text(textwrap.dedent(_COMMAND_SAMPLE))
    monkeypatch.syspath_prepend(str(tmp_path))
    problems = numpydoc_problems("docstring_command_sample")
    assert not [p for p in problems if ".good:" in p], problems
    assert ["docstring_command_sample.no_help: parameter 'quiet': its typer option has no help"] == \
        [p for p in problems if ".no_help:" in p]
    assert ["docstring_command_sample.no_docstring: no docstring"] == \
        [p for p in problems if ".no_docstring:" in p]
    assert [p for p in problems if ".with_parameters:" in p] == [
        "docstring_command_sample.with_parameters: a typer command with a Parameters section "
        "(--help would print it; each option's help= documents it)"]
    assert [p for p in problems if ".plain:" in p] == [
        "docstring_command_sample.plain: parameter 'count' is not a typer.Option or typer.Argument "
        "(its help= is the documentation of a command's parameter)"]
    assert len(problems) == 4, problems


def test_type_word_count():
    """A bracketed group is one word: ``ndarray, shape (n, 3), optional`` has four words; a
    sentence of seven words is refused."""
    from api_docs import _type_words

    assert _type_words("ndarray, shape (n, 3), optional") == 4
    assert _type_words("dict[str, tuple[float, float]] or None") == 3
    assert _type_words("the angle of the joint about z") == 7 > MAX_TYPE_WORDS
