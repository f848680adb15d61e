"""The package as an editor and a user see it: stubs for every native name, docstrings,
the example scripts."""

import ast
import pathlib
import subprocess
import sys

import ppfc_rs
import ppfc_rs._native as native

PACKAGE = pathlib.Path(ppfc_rs.__file__).parent
SOURCE = pathlib.Path(__file__).resolve().parents[1]


def stub_names(file):
    tree = ast.parse(file.read_text())
    return {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}


def test_every_native_class_and_function_has_a_stub_and_a_docstring():
    public = {name for name in dir(native) if not name.startswith("_")}
    stubs = stub_names(SOURCE / "ppfc_rs" / "_native.pyi")
    assert public - stubs == set(), "native names without a stub"
    assert stubs - public == set(), "stubs of names the module does not have"
    for name in public:
        assert getattr(native, name).__doc__, f"{name} has no docstring"


def test_the_stubs_are_installed_with_the_package():
    assert (PACKAGE / "_native.pyi").is_file() and (PACKAGE / "py.typed").is_file()
    assert set(ppfc_rs.__all__) <= set(dir(ppfc_rs))


def test_the_paper_figures_example_writes_fig_6_and_7(tmp_path):
    script = SOURCE / "examples" / "paper_figures.py"
    done = subprocess.run(
        [sys.executable, str(script), "--small", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert "Table II" in done.stdout
    for name in ["fig6_path.png", "fig7_orientation.png"]:
        assert (tmp_path / name).stat().st_size > 10_000


def test_the_overheads_example_measures(tmp_path):
    script = SOURCE / "examples" / "overheads.py"
    done = subprocess.run(
        [sys.executable, str(script), "--cycles", "20", "--repeats", "3"],
        capture_output=True, text=True, timeout=600,
    )
    assert done.returncode == 0, done.stderr
    assert "overhead mean" in done.stdout and "per callback call" in done.stdout
