"""The pass/fail book the tests/cli checks keep: one line per named check, the problems of a
failed one indented under it (with the command, its exit status and its stderr), and the
closing `N passed, N failed` line ctest's log is read by."""


class Tally:
    def __init__(self):
        self.failed, self.passed = [], []

    def record(self, name, problems, proc=None):
        """Books check `name`: passed if `problems` is empty. `proc` (a CompletedProcess with
        a `cmd` string) adds what was run to a failure's report."""
        if problems:
            if proc is not None:
                problems.append("command: " + proc.cmd)
                problems.append(f"exit status {proc.returncode}")
                problems.append("stderr:\n" + proc.stderr.rstrip())
            self.failed.append(name)
        else:
            self.passed.append(name)
        print(f"{'FAIL' if problems else 'ok  '}  {name}", flush=True)
        for p in problems:
            print("      " + p.replace("\n", "\n      "))

    def summary(self):
        """Prints the closing line; the exit status: 1 if any check failed."""
        print(f"{len(self.passed)} passed, {len(self.failed)} failed")
        return 1 if self.failed else 0
