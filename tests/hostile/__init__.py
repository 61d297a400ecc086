"""The hostile corpus (issue 8, item 12): specs, arguments, output folders, counterexample files and signals,
each with its expected exit code and a time bound, run as subprocesses by `test_corpus.py`.

    python -m pytest tests/hostile                      # against the installed package
    CERTIFY_CORPUS_PYTHONPATH=/tmp/old python -m pytest tests/hostile   # against another source tree
    python -m tests.hostile.report [--ids ...]          # a table of every case: passed / what went wrong
"""
