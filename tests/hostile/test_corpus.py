"""Every case of the hostile corpus (tests/hostile/corpus.py) ends as it states: a located error
(exit 2), a warning, or a correct run; never a traceback. Run in-process, so the whole corpus
takes seconds; ``tools/hostile.py`` runs the same cases as processes with a timeout (hangs)."""

from __future__ import annotations

import contextlib
import io

import pytest

from hisnet.faces import cli

from .corpus import CASES, LOCATED, WARNED, Case


def run_case(case: Case, folder) -> tuple[int, str]:
    """Exit code and printed text (stdout and stderr) of the case, run through ``hisnet.faces.cli.main``."""
    argv = case.make(folder)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main(argv)
        except SystemExit as exc:  # argparse refuses an argument with exit 2
            rc = exc.code if isinstance(exc.code, int) else 2
    return rc, out.getvalue() + err.getvalue()


def test_the_corpus_covers_every_kind():
    kinds = {c.kind for c in CASES}
    assert {"quantity", "file", "ignored", "argument", "size", "plausibility", "output", "corrupt", "ok"} <= kinds
    assert {"frf", "ride", "handling", "layouts", "compare"} <= kinds
    assert len({c.name for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.name)
def test_case_ends_as_stated(case, tmp_path):
    rc, text = run_case(case, tmp_path)
    if case.expect == "error":
        assert rc == 2, text
        assert LOCATED.search(text), text
    elif case.expect == "warning":
        assert rc == 0, text
        assert WARNED.search(text), text
    else:
        assert rc == 0, text
        assert not WARNED.search(text), text
    assert case.needle in text, text
