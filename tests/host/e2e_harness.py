"""The harness the end-to-end scripts of tests/host share (host_e2e.py, export_e2e.py,
gltf_validator_e2e.py): a table of cases per script, one Failure, the runner of the built
`pointanim`, the paths of a run and the main that runs one case.

A script makes its table with `CASES, case = e2e_harness.case_table()`, decorates its cases with
`@case` and ends with `sys.exit(e2e_harness.main(CASES, 'pa_NAME_', __doc__))`. The parsed
arguments (--exe, --source-dir, the case, the script's own options, and `tmp`, the run's folder)
are `e2e_harness.ARGS`, one object for every module of the run. Standard library only.
"""
import argparse
import json
import os
import shutil
import subprocess
import tempfile

ARGS = None


class Failure(Exception):
    pass


class PromiseBroken(Failure):
    """What a case checks does not hold (as opposed to a set-up that went wrong)."""


def check(condition, message):
    if not condition:
        raise Failure(message)


def case_table():
    """({name: function}, the decorator that adds a function to it under its name)."""
    cases = {}

    def case(function):
        cases[function.__name__] = function
        return function

    return cases, case


class Run:
    def __init__(self, argv, completed):
        self.argv = argv
        self.status = completed.returncode
        self.stdout = completed.stdout
        self.stderr = completed.stderr

    def describe(self):
        return "pointanim %s -> exit %d\nstdout: %s\nstderr: %s" % (
            " ".join(self.argv),
            self.status,
            self.stdout.strip(),
            self.stderr.strip(),
        )


def pointanim(*argv, expect=0, timeout=300, **popen):
    """Runs the built executable (no shell); Failure unless it exits `expect` (None: any)."""
    argv = [str(a) for a in argv]
    completed = subprocess.run(
        [ARGS.exe] + argv, capture_output=True, text=True, timeout=timeout, **popen
    )
    run = Run(argv, completed)
    if expect is not None and run.status != expect:
        raise Failure("expected exit %d\n%s" % (expect, run.describe()))
    return run


def repo(*parts):
    return os.path.join(ARGS.source_dir, *parts)


def tmp(name):
    return os.path.join(ARGS.tmp, name)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def write_json(name, document):
    path = tmp(name)
    with open(path, "w", encoding="utf-8") as f:
        json.dump(document, f, indent=1)
    return path


def main(cases, prefix, description, add_arguments=None, before=None):
    """Parses the arguments, runs the chosen case in a fresh folder and returns the exit status:
    0 passed (the folder removed), 1 failed (the folder kept and named). With --known-failure
    WHY, a PromiseBroken passes loudly and a pass fails, so that the mark is removed once the
    promise holds; any other failure still fails. `add_arguments(parser)` adds a script's own
    options; `before()` runs once ARGS is set."""
    global ARGS
    parser = argparse.ArgumentParser(description=description.strip().splitlines()[0])
    parser.add_argument("--exe", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("case", choices=sorted(cases))
    parser.add_argument(
        "--known-failure",
        metavar="WHY",
        help="the promise the case checks is known not to hold today: its "
        "breaking passes, loudly, and its holding fails, so that the mark is "
        "removed when it is fixed; any other failure still fails",
    )
    if add_arguments is not None:
        add_arguments(parser)
    ARGS = parser.parse_args()
    ARGS.tmp = tempfile.mkdtemp(prefix="%s%s_" % (prefix, ARGS.case))
    if before is not None:
        before()
    try:
        cases[ARGS.case]()
    except PromiseBroken as failure:
        if not ARGS.known_failure:
            print("FAILED %s: %s" % (ARGS.case, failure))
            print("(files kept in %s)" % ARGS.tmp)
            return 1
        print("KNOWN FAILURE %s (%s): %s" % (ARGS.case, ARGS.known_failure, failure))
    except Failure as failure:
        print("FAILED %s: %s" % (ARGS.case, failure))
        print("(files kept in %s)" % ARGS.tmp)
        return 1
    else:
        if ARGS.known_failure:
            print(
                "FAILED %s: marked as a known failure (%s) but it now holds: remove "
                "--known-failure from its ctest in tests/host/CMakeLists.txt"
                % (ARGS.case, ARGS.known_failure)
            )
            return 1
        print("passed %s" % ARGS.case)
    shutil.rmtree(ARGS.tmp, ignore_errors=True)
    return 0


def use(args):
    """For a script with a main of its own (gltf_validator_e2e.py): these arguments, with `tmp`
    set, become ARGS for the helpers."""
    global ARGS
    ARGS = args
