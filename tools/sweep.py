#!/usr/bin/env python3
"""Run a collapse sweep over aspect ratios, dry and under water, as parallel talus processes.

Each case runs examples/collapse/in.collapse (or --script) with `-var a A -var water W -var out
DIR` in its own folder OUT/aW_dry or OUT/aW_water, which then holds the case's log, screen
output, collapse_series.csv, deposit_profile.csv and result.csv. When a case finishes, its row
of result.csv is appended to the results table (OUT/results.csv unless --table), with its wall
time, and the table is flushed at once: an interrupted sweep keeps every finished row, and
running the same command again skips the cases already in the table.

Several sweeps on one machine may share one table and folder (a second one started to use cores
that became free, for example): before a case starts, a sweep rereads the table and claims the
case's folder, so each case runs once.

Cases run --jobs at a time (default: the cores divided by --threads), longest first. One line is
printed when a case starts and one when it ends; every --report seconds a line per running case
shows its latest progress (step, particle-steps per second, ETA of its current run).

Only the standard library is used.

Example:
    tools/sweep.py --aspect 0.5 1 2 4 --conditions dry water --quick --out sweep_quick
"""

import argparse
import csv
import fcntl
import io
import os
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER_ASPECTS = ["0.5", "0.6", "0.8", "1", "2", "3", "4", "6", "8"]


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--talus", default=os.path.join(ROOT, "build", "talus"), help="talus executable")
    parser.add_argument("--script", default=os.path.join(ROOT, "examples", "collapse", "in.collapse"))
    parser.add_argument("--aspect", nargs="+", default=PAPER_ASPECTS, help="aspect ratios a (default: the paper's)")
    parser.add_argument("--conditions", nargs="+", choices=["dry", "water"], default=["dry", "water"])
    parser.add_argument("--out", default="sweep", help="folder for the case folders and the table")
    parser.add_argument("--table", help="results table (default OUT/results.csv)")
    parser.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS of each case")
    parser.add_argument("--jobs", type=int, help="cases at a time (default: cores / threads)")
    parser.add_argument("--quick", action="store_true", help="pass -var quick 1 (width 4 d)")
    parser.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                        help="another -var for every case (repeatable), e.g. --var width 6")
    parser.add_argument("--report", type=float, default=60.0, help="seconds between progress reports")
    parser.add_argument("--dry-run", action="store_true", help="list the cases to run and stop")
    return parser.parse_args(argv)


def case_name(aspect, condition):
    return "a%s_%s" % (aspect, condition)


def finished_cases(table):
    """(a, water) of the rows already in the table."""
    done = set()
    if not os.path.exists(table):
        return done
    with open(table, newline="") as stream:
        fcntl.flock(stream, fcntl.LOCK_SH)  # no row half written by another sweep
        try:
            rows = list(csv.DictReader(stream))
        finally:
            fcntl.flock(stream, fcntl.LOCK_UN)
    for row in rows:
        try:
            done.add((float(row["a"]), int(float(row["water"]))))
        except (KeyError, TypeError, ValueError):
            continue
    return done


def estimated_cost(aspect, condition):
    """Relative cost: grains grow as a, run length as sqrt(a); the fluid roughly doubles it."""
    return abs(aspect) ** 1.5 * (2.2 if condition == "water" else 1.0)


def latest_progress(log):
    """The last 'progress:' line of a log, shortened, or ''."""
    try:
        with open(log, "rb") as stream:
            stream.seek(0, os.SEEK_END)
            size = stream.tell()
            stream.seek(max(0, size - 8192))
            lines = stream.read().decode("utf-8", "replace").splitlines()
    except OSError:
        return ""
    for line in reversed(lines):
        if line.startswith("progress:"):
            return line[len("progress: "):]
    return ""


def last_error(path):
    try:
        with open(path, errors="replace") as stream:
            lines = stream.read().splitlines()
    except OSError:
        return "(no output)"
    errors = [line for line in lines if line.startswith("ERROR")]
    return errors[-1] if errors else (lines[-1] if lines else "(no output)")


def append_row(table, case_dir, wall_seconds):
    """Appends the case's result row, with its wall time, to the table; writes the header first."""
    with open(os.path.join(case_dir, "result.csv"), newline="") as stream:
        rows = list(csv.reader(stream))
    if len(rows) < 2:
        raise RuntimeError("%s/result.csv has no result row" % case_dir)
    header, row = rows[0] + ["wall_s"], rows[-1] + ["%.1f" % wall_seconds]
    with open(table, "a", newline="") as stream:
        # Sweeps sharing the table append one at a time: the first row's writer, and only it,
        # sees an empty file and writes the header.
        fcntl.flock(stream, fcntl.LOCK_EX)
        try:
            text = io.StringIO()
            writer = csv.writer(text, lineterminator="\n")
            if os.fstat(stream.fileno()).st_size == 0:
                writer.writerow(header)
            writer.writerow(row)
            stream.write(text.getvalue())
            stream.flush()
            os.fsync(stream.fileno())
        finally:
            fcntl.flock(stream, fcntl.LOCK_UN)
    return dict(zip(header, row))


CLAIM = ".sweep_claim"


def claim(folder):
    """Marks the case folder as taken by this process (atomically); False when a live process
    on this machine holds it. A claim left by a process that is gone is taken over. The claim
    file appears with its owner's pid already in it (written aside, then hard-linked into
    place), so another sweep never reads an empty claim and takes it for a stale one."""
    path = os.path.join(folder, CLAIM)
    mine = "%s.%d" % (path, os.getpid())
    with open(mine, "w") as stream:
        stream.write(str(os.getpid()))
    try:
        for _ in range(2):
            try:
                os.link(mine, path)
                return True
            except FileExistsError:
                pass
            try:
                with open(path) as stream:
                    owner = int(stream.read().strip() or 0)
            except (OSError, ValueError):
                owner = 0
            if owner == os.getpid():
                return True
            if owner > 0:
                try:
                    os.kill(owner, 0)
                    return False  # alive
                except ProcessLookupError:
                    pass
                except PermissionError:
                    return False
            try:
                os.remove(path)
            except FileNotFoundError:
                pass
        return False
    finally:
        os.remove(mine)


def release(folder):
    try:
        os.remove(os.path.join(folder, CLAIM))
    except OSError:
        pass


def format_seconds(seconds):
    seconds = int(seconds)
    return "%d:%02d:%02d" % (seconds // 3600, seconds % 3600 // 60, seconds % 60)


def main(argv):
    options = parse_arguments(argv)
    out = os.path.abspath(options.out)
    table = os.path.abspath(options.table or os.path.join(out, "results.csv"))
    script = os.path.abspath(options.script)
    talus = os.path.abspath(options.talus)
    if not os.access(talus, os.X_OK):
        sys.exit("sweep: no talus executable at %s (build it, or give --talus)" % talus)
    if not os.path.isfile(script):
        sys.exit("sweep: no input script %s" % script)
    try:
        aspects = [(float(text), text) for text in options.aspect]
    except ValueError as error:
        sys.exit("sweep: --aspect takes numbers: %s" % error)
    threads = max(1, options.threads)
    jobs = options.jobs or max(1, (os.cpu_count() or 1) // threads)
    os.makedirs(out, exist_ok=True)

    done = finished_cases(table)
    cases = []
    for value, text in aspects:
        for condition in options.conditions:
            water = 1 if condition == "water" else 0
            if (value, water) in done:
                print("sweep: %s is in %s already, skipped" % (case_name(text, condition), table))
                continue
            cases.append((estimated_cost(value, condition), text, condition, water))
    cases.sort(key=lambda case: -case[0])  # longest first: the last cases to start are short
    print("sweep: %d cases to run, %d at a time with %d thread(s) each; table %s" %
          (len(cases), jobs, threads, table), flush=True)
    if options.dry_run:
        for _, text, condition, _ in cases:
            print("  " + case_name(text, condition))
        return 0

    extra = []
    if options.quick:
        extra += ["-var", "quick", "1"]
    for name, value in options.var:
        extra += ["-var", name, value]
    environment = dict(os.environ, OMP_NUM_THREADS=str(threads))
    running = {}  # process -> (name, folder, start time)
    failures = 0
    finished = 0
    total = len(cases)
    sweep_start = time.time()
    last_report = sweep_start

    def stop_all(signum, _frame):
        for process in running:
            process.send_signal(signal.SIGTERM)  # talus flushes its outputs and exits
        for process in running:
            process.wait()
        for _, folder, _ in running.values():
            release(folder)
        print("sweep: interrupted; finished rows are in %s, run the same command to resume" % table)
        sys.exit(128 + signum)

    signal.signal(signal.SIGINT, stop_all)
    signal.signal(signal.SIGTERM, stop_all)

    while cases or running:
        while cases and len(running) < jobs:
            _, text, condition, water = cases.pop(0)
            name = case_name(text, condition)
            folder = os.path.join(out, name)
            os.makedirs(folder, exist_ok=True)
            # Another sweep on the same table may have run this case, or be running it.
            if (float(text), water) in finished_cases(table):
                print("sweep: %s was finished by another sweep, skipped" % name, flush=True)
                total -= 1
                continue
            if not claim(folder):
                print("sweep: %s is being run by another sweep, skipped" % name, flush=True)
                total -= 1
                continue
            # A sweep that finished the case between the check and the claim wrote its row before
            # it released the claim: read the table again now that the claim is ours.
            if (float(text), water) in finished_cases(table):
                release(folder)
                print("sweep: %s was finished by another sweep, skipped" % name, flush=True)
                total -= 1
                continue
            command = [talus, "-in", script, "-var", "a", text, "-var", "water", str(water), "-var", "out", folder,
                       "-log", os.path.join(folder, "log.talus"), "-screen", os.path.join(folder, "screen.txt")]
            process = subprocess.Popen(command + extra, cwd=os.path.dirname(script), env=environment,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            running[process] = (name, folder, time.time())
            print("sweep: started %s (%d running, %d waiting)" % (name, len(running), len(cases)), flush=True)
        time.sleep(0.5)
        for process in [p for p in running if p.poll() is not None]:
            name, folder, start = running.pop(process)
            wall = time.time() - start
            finished += 1
            if process.returncode != 0:
                release(folder)
                failures += 1
                print("sweep: FAILED %s (exit %d after %s): %s" %
                      (name, process.returncode, format_seconds(wall), last_error(os.path.join(folder, "screen.txt"))),
                      flush=True)
                continue
            try:
                row = append_row(table, folder, wall)
            except (OSError, RuntimeError) as error:
                failures += 1
                print("sweep: FAILED %s: %s" % (name, error), flush=True)
                continue
            finally:
                release(folder)  # after the row is in the table (see the check after claim)
            print("sweep: finished %s in %s (%d of %d): runout %s, h_f/l_i %s, at rest %s" %
                  (name, format_seconds(wall), finished, total, row.get("runout"), row.get("hf_li"),
                   row.get("at_rest")), flush=True)
        if running and time.time() - last_report >= options.report:
            last_report = time.time()
            for name, folder, start in running.values():
                progress = latest_progress(os.path.join(folder, "log.talus")) or "setting up"
                print("sweep:   %s running %s: %s" % (name, format_seconds(last_report - start), progress),
                      flush=True)
    print("sweep: done in %s, %d failed; table %s" % (format_seconds(time.time() - sweep_start), failures, table))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
