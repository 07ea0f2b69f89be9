"""The examples in the package docstring and the READMEs (the repository's and the
binding's) run as written."""

from __future__ import annotations

import doctest

import pytest

import mms


def test_package_docstring():
    result = doctest.testmod(mms, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("readme", ["README.md", "crates/mms-py/README.md"])
def test_readme(repo, readme, monkeypatch):
    path = repo / readme
    monkeypatch.chdir(repo)  # examples name scenario files relative to the repository
    text = path.read_text()
    # The ```python blocks hold doctest examples.
    blocks = [b.split("```", 1)[0] for b in text.split("```python")[1:]]
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    globs: dict = {}
    for i, block in enumerate(blocks):
        test = parser.get_doctest(block, globs, f"README block {i}", str(path), 0)
        runner.run(test, clear_globs=False)
        globs.update(test.globs)  # later blocks go on from earlier ones
    assert runner.tries > 0
    assert runner.failures == 0
