"""Print the README's quick-start commands, one per line, exactly as written.

The quick start is the first ```bash block after the marker line
``<!-- quickstart -->`` in README.md; CI runs these lines verbatim so the README's
promise and CI cannot drift apart.
"""
import sys

MARKER = "<!-- quickstart -->"


def commands(text):
    lines = text.splitlines()
    try:
        start = lines.index(MARKER)
    except ValueError:
        sys.exit(f"README has no {MARKER} marker")
    out, inside = [], False
    for line in lines[start + 1:]:
        if not inside:
            if line.strip().startswith("```"):
                inside = True
            continue
        if line.strip().startswith("```"):
            break
        if line.strip() and not line.lstrip().startswith("#"):
            out.append(line.strip())
    if not out:
        sys.exit("the quick-start block is empty")
    return out


if __name__ == "__main__":
    with open(sys.argv[1] if len(sys.argv) > 1 else "README.md") as f:
        print("\n".join(commands(f.read())))
