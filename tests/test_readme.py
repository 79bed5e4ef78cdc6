"""The README's promises: its Python example runs, and its quick start is what CI runs."""
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def readme():
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        return f.read()


def test_python_examples_run(capsys):
    text = readme()  # the blocks of "Your data" run in test_readme_your_data.py
    head, rest = text.split("## Your data", 1)
    text = head + ("\n## " + rest.split("\n## ", 1)[1] if "\n## " in rest else "")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {})
    n_clusters, acc = capsys.readouterr().out.split()
    assert int(n_clusters) >= 2 and 0.0 <= float(acc) <= 1.0


def test_quick_start_is_what_ci_runs():
    out = subprocess.run([sys.executable, os.path.join(ROOT, ".ci", "quickstart.py"),
                          os.path.join(ROOT, "README.md")], capture_output=True, text=True, check=True)
    commands = out.stdout.splitlines()
    assert commands[0].startswith("pip install")
    assert any(c.startswith("ogahc-nx demo") for c in commands)
    assert commands[-1].strip() in ("python -m pytest", "pytest")
