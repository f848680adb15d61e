"""The Python code of the book's chapter "From Python" and of the README runs as written."""

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def python_blocks(markdown):
    return re.findall(r"```python\n(.*?)```", markdown, flags=re.S)


def run_blocks(file, tmp_path, monkeypatch):
    blocks = python_blocks((ROOT / file).read_text())
    assert blocks, f"{file} has no python block"
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__docs__"}
    for number, block in enumerate(blocks, 1):
        exec(compile(block, f"{file}, python block {number}", "exec"), namespace)
    return len(blocks)


def test_the_from_python_chapter_runs(tmp_path, monkeypatch):
    assert run_blocks("book/src/from-python.md", tmp_path, monkeypatch) >= 7


def test_the_readme_example_runs(tmp_path, monkeypatch):
    assert run_blocks("README.md", tmp_path, monkeypatch) == 1
