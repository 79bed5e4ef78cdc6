"""Small helpers shared by the benchmark scripts: timing, peak memory, subprocess cases, tables.

Import from a script in this folder with ``from _common import ...`` (a script's own
folder is on ``sys.path`` when it is run as ``python benchmarks/<script>.py``).

* :func:`median_time` -- median of repeats, one run only when a run is slow;
* :func:`memory`, :func:`reset_peak` -- current and peak resident memory of this process
  (Linux ``VmRSS`` / ``VmHWM``; ``ru_maxrss`` elsewhere, which an exec'd child may inherit
  from its parent, so run each measured case in a fresh subprocess);
* :func:`load_average` -- the 1-minute load average for a run's header;
* :func:`run_case` -- run ``python <script> <args>`` in a fresh process with a time budget
  and read the JSON object it prints last;
* :func:`markdown_table`, :func:`fmt_seconds`, :func:`fmt_ratio`, :func:`fmt_mib`.
"""
import json
import os
import resource
import statistics
import subprocess
import sys
import time

__all__ = [
    "median_time",
    "memory",
    "reset_peak",
    "run_case",
    "markdown_table",
    "fmt_seconds",
    "fmt_ratio",
    "fmt_mib",
    "load_average",
]


def median_time(fn, repeats=3, *, once_above=10.0):
    """Time ``fn()``; repeat up to ``repeats`` runs unless the first takes ``once_above`` s.

    Returns ``(median seconds, list of seconds, result of the last call)``.
    """
    times, result = [], None
    for i in range(max(1, repeats)):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
        if i == 0 and times[0] >= once_above:
            break
    return statistics.median(times), times, result


def memory():
    """``(resident bytes now, peak resident bytes)`` of this process.

    On Linux the peak is the kernel's ``VmHWM`` (resettable with :func:`reset_peak`);
    elsewhere ``ru_maxrss`` stands in for both.
    """
    try:
        with open("/proc/self/status") as f:
            fields = dict(line.split(":", 1) for line in f if ":" in line)
        return int(fields["VmRSS"].split()[0]) * 1024, int(fields["VmHWM"].split()[0]) * 1024
    except (OSError, KeyError):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        peak *= 1 if sys.platform == "darwin" else 1024
        return peak, peak


def load_average():
    """The 1-minute load average (NaN where the platform has none), for a run's header."""
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def reset_peak():
    """Reset ``VmHWM`` to the current resident size (Linux; a no-op elsewhere)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        pass


def run_case(script, args, *, timeout=None):
    """Run ``python script *args`` in a fresh process; return its last stdout line as JSON.

    Returns ``None`` if the process exceeds ``timeout`` seconds (it is killed). A failing
    process raises :class:`subprocess.CalledProcessError` with its stderr attached.
    """
    try:
        out = subprocess.run(
            [sys.executable, script, *map(str, args)],
            capture_output=True, text=True, timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return None
    if out.returncode != 0:
        raise subprocess.CalledProcessError(out.returncode, out.args, out.stdout, out.stderr)
    return json.loads(out.stdout.strip().splitlines()[-1])


def markdown_table(headers, rows, *, align=None):
    """A GitHub markdown table; ``align`` is a string of ``l``/``r`` per column (default:
    first column left, others right)."""
    if align is None:
        align = "l" + "r" * (len(headers) - 1)
    cells = [list(map(str, headers))] + [list(map(str, r)) for r in rows]
    widths = [max(len(r[j]) for r in cells) for j in range(len(headers))]

    def line(r):
        return "| " + " | ".join(
            c.ljust(w) if a == "l" else c.rjust(w) for c, w, a in zip(r, widths, align)
        ) + " |"

    rule = "|" + "|".join(
        ("-" * (w + 1) + ":") if a == "r" else ("-" * (w + 2)) for w, a in zip(widths, align)
    ) + "|"
    return "\n".join([line(cells[0]), rule] + [line(r) for r in cells[1:]])


def fmt_seconds(s, *, lower_bound=False):
    """``1.23`` / ``0.0123`` / ``> 60`` style seconds."""
    if s is None:
        return "–"
    if lower_bound:
        return f"> {s:g}"
    prefix = ""
    if s >= 100:
        return f"{prefix}{s:.0f}"
    if s >= 1:
        return f"{prefix}{s:.2f}"
    return f"{prefix}{s:.3g}"


def fmt_ratio(r, *, lower_bound=False):
    if r is None:
        return "–"
    prefix = "> " if lower_bound else ""
    return f"{prefix}{r:.0f}×" if r >= 100 else f"{prefix}{r:.1f}×" if r >= 10 else f"{prefix}{r:.2f}×"


def fmt_mib(b):
    return "–" if b is None else f"{b / 2**20:.0f}"
