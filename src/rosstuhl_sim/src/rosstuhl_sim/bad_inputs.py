"""The bad-input table: every file format and parameter the project reads, fed many bad variants.

A *case* is one bad variant of one *format* (a table row: "scenario YAML",
"chair profile", "CLI sim_demo", ...).  Its ``judge()`` feeds the variant
to the project's real loader, parser or command and says what happened:

=============  =================================================================
``clean``      refused with one line (at most :data:`MAX_LINE` characters) that
               names what it must name (the file, the key or parameter): for a
               loader an exception of the package's error base, for a command
               exit status 2 and one line on stderr, for a node exit 2 and one
               fatal line, for a stream parser the item dropped and counted
``valid``      accepted, and the variant is a *probe* that may be valid (a
               negative offset, a file of all defaults): only a traceback, a
               hang or a blow-up counts against it
``accepted``   a variant that must be refused was accepted without a word
``unclear``    refused, but not in one clear line (several lines, too long,
               the file or key not named, the wrong exception type)
``traceback``  an exception outside the package's error base
``hang``       no answer within the case's timeout (the worker is killed)
``memory``     more memory than :data:`MEMORY_LIMIT` (an rlimit in the worker)
``crash``      the worker died (a signal) during the case
=============  =================================================================

In-process cases run in a worker process (``python3 -m rosstuhl_sim.bad_inputs
--worker FOLDER``, the cases on stdin) with an address-space rlimit and a per-case alarm, so a
hang or a blow-up costs one case, never the run: the parent restarts the
worker at the next case.  Command and node cases are subprocesses of their
own and run a few at a time in the parent.

The corpus (the formats and their variants) is in
:mod:`rosstuhl_sim.bad_input_corpus`; ``rosrun rosstuhl_sim bad_inputs``
prints the table (docs/bad_inputs.md).
"""
import contextlib
import json
import os
import select
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

from . import bad_input_commands, bad_input_corpus
from .bad_input_judge import FIRED, GOOD, KINDS, MEMORY_LIMIT, Hang, Result, short


def _vm_size():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def _on_alarm(signum, frame):
    FIRED.append(True)
    raise Hang()


def worker(folder, items):
    """Judge the in-process cases ``items`` ([format, index] pairs); one JSON line per case on stdout."""
    import resource
    built = {}
    for fmt in dict.fromkeys(fmt for fmt, _ in items):
        built[fmt] = bad_input_corpus.build(fmt, folder)
    limit = _vm_size() + MEMORY_LIMIT
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    signal.signal(signal.SIGALRM, _on_alarm)
    out = sys.stdout
    sys.stdout = sys.stderr           # a loader's prints must not garble the protocol
    for k, (fmt, i) in enumerate(items):
        case = built[fmt][i]
        print(json.dumps({"start": k}), file=out, flush=True)
        FIRED.clear()
        signal.setitimer(signal.ITIMER_REAL, case.timeout)
        started = time.monotonic()
        try:
            kind, detail = case.judge()
        except Hang:
            kind, detail = "hang", f"no answer within {case.timeout:.0f} s"
        except MemoryError:
            kind, detail = "memory", f"more than {MEMORY_LIMIT >> 20} MiB"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        if FIRED:
            kind, detail = "hang", f"no answer within {case.timeout:.0f} s"
        print(json.dumps({"k": k, "kind": kind, "detail": detail, "s": round(time.monotonic() - started, 3)}),
              file=out, flush=True)
    print(json.dumps({"done": len(items)}), file=out, flush=True)


def _read_line(proc, deadline):
    """One line from the worker's stdout, or None at its end or once ``deadline`` has passed."""
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        ready, _, _ = select.select([proc.stdout], [], [], left)
        if ready:
            line = proc.stdout.readline()
            return json.loads(line) if line else None


def _run_worker(items, timeouts, folder):
    """{(format, index): (kind, detail)} of the in-process cases ``items``, restarting the worker after a loss.

    ``timeouts``: each item's case timeout [s] (the worker gets 5 s more before it is killed).
    """
    results = {}
    left = list(items)
    while left:
        proc = subprocess.Popen([sys.executable, "-m", "rosstuhl_sim.bad_inputs", "--worker", folder],
                                stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                start_new_session=True)
        proc.stdin.write(json.dumps([list(item) for item in left]))
        proc.stdin.close()
        current = None
        deadline = time.monotonic() + 120.0          # building the corpus and the imports
        while True:
            msg = _read_line(proc, deadline)
            if msg is None or "done" in msg:
                break
            if "start" in msg:
                current = msg["start"]
                deadline = time.monotonic() + timeouts[current] + 5.0
            elif "k" in msg:
                results[tuple(left[msg["k"]])] = (msg["kind"], msg["detail"], msg["s"])
                current = None
                deadline = time.monotonic() + 30.0
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        if current is None:
            break
        code = proc.returncode
        results[tuple(left[current])] = ("hang", "no answer (worker killed)") if code in (-signal.SIGKILL, None) \
            else ("crash", f"worker died with status {code}")
        timeouts = timeouts[current + 1:]
        left = left[current + 1:]
    return results


@contextlib.contextmanager
def environment(folder):
    """What the command rows need while the table runs (a ROS master for the node rows, started on demand)."""
    with bad_input_commands.master(folder):
        yield


def run(formats=None, sample=1, folder=None, jobs=4, progress=None, sample_for=None, slow_factor=1, match=""):
    """Judge every ``sample``-th case of each format (all of them by default); a list of Results.

    ``sample_for``: {format: n} for the formats sampled more sparsely (the command rows in a quick test);
    ``slow_factor``: slow cases (Case.slow) are sampled this many times more sparsely again;
    ``match``: only the cases whose name holds this text.
    """
    sample_for = sample_for or {}
    import tempfile
    formats = formats or list(bad_input_corpus.FORMATS)
    own = folder is None
    folder = folder or tempfile.mkdtemp(prefix="bad_inputs_")
    corpus = os.path.join(folder, "corpus")
    try:
        with environment(folder):
            cases = {fmt: bad_input_corpus.build(fmt, corpus) for fmt in formats}
            wanted = [(fmt, i) for fmt in formats for i, case in enumerate(cases[fmt])
                      if i % (sample_for.get(fmt, sample) * (slow_factor if case.slow else 1)) == 0
                      and match in case.name]
            inproc = [(fmt, i) for fmt, i in wanted if not cases[fmt][i].process]
            got = _run_worker(inproc, [cases[f][i].timeout for f, i in inproc], corpus) if inproc else {}
            with ThreadPoolExecutor(jobs) as pool:
                futures = {(f, i): pool.submit(cases[f][i].judge) for f, i in wanted if cases[f][i].process}
                for key, fut in futures.items():
                    got[key] = fut.result()
    finally:
        if own:
            subprocess.run(["rm", "-rf", folder], check=False)
    results = [Result(f, cases[f][i].name, *got.get((f, i), ("crash", "no result"))) for f, i in wanted]
    for fmt in formats:
        if progress:
            progress(fmt, [r for r in results if r.fmt == fmt])
    return results


def table(results, known=()):
    """The markdown table: one row per format, a column per kind, then the total."""
    fmts = list(dict.fromkeys(r.fmt for r in results))
    head = "| format | tried | clean | valid (probe) | " + " | ".join(KINDS[2:]) + " |"
    lines = [head, "|" + "---|" * (4 + len(KINDS) - 2)]
    for fmt in fmts + [None]:
        rows = [r for r in results if fmt is None or r.fmt == fmt]
        counts = [sum(r.kind == k for r in rows) for k in KINDS]
        name = "**all**" if fmt is None else fmt
        lines.append(f"| {name} | {len(rows)} | " + " | ".join(str(c) for c in counts) + " |")
    return "\n".join(lines)


def failures(results):
    return [r for r in results if r.kind not in GOOD]


def main(argv=None):
    from omnicam.cli_args import OneLineParser
    parser = OneLineParser(prog="bad_inputs", description="Feed every file format and parameter the project "
                           "reads its bad variants; print the table (docs/bad_inputs.md).")
    parser.add_argument("formats", nargs="*", help="formats (table rows) to run; default: all")
    parser.add_argument("--sample", type=int, default=1, help="judge every N-th case only (default 1: all)")
    parser.add_argument("--match", default="", help="only the cases whose name holds this text")
    parser.add_argument("--list", action="store_true", help="list the formats")
    parser.add_argument("--json", help="also write every result to this JSON file")
    args = parser.parse_args(argv)
    unknown = [f for f in args.formats if f not in bad_input_corpus.FORMATS]
    if unknown:
        parser.error(f"unknown format {short(unknown[0], 80)!r}; known: {', '.join(bad_input_corpus.FORMATS)}")
    if args.sample < 1 or args.sample > 1000:
        parser.error(f"argument --sample: must be in 1..1000, got {args.sample}")
    if args.list:
        for fmt in bad_input_corpus.FORMATS:
            print(fmt)
        return 0
    started = time.monotonic()
    results = run(args.formats or None, sample=args.sample, match=args.match, progress=lambda fmt, rows: print(
        f"{fmt}: {len(rows)} tried, {sum(r.kind in GOOD for r in rows)} good", file=sys.stderr, flush=True))
    print(table(results))
    bad = failures(results)
    print(f"\n{len(results)} bad inputs tried, {sum(r.kind == 'clean' for r in results)} refused cleanly, "
          f"{sum(r.kind == 'valid' for r in results)} probes accepted as valid, {len(bad)} failures "
          f"({time.monotonic() - started:.0f} s)")
    for r in bad:
        known = " (known)" if (r.fmt, r.name) in bad_input_corpus.KNOWN else ""
        print(f"- {r.fmt} / {r.name}: {r.kind}{known}: {r.detail}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump([r.__dict__ for r in results], f, indent=0)
    return 1 if any((r.fmt, r.name) not in bad_input_corpus.KNOWN for r in bad) else 0


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(sys.argv[2], json.loads(sys.stdin.read()))
    else:
        sys.exit(main())
