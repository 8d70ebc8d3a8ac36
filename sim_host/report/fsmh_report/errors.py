"""The two kinds of failure fsmh-report reports (as one line `fsmh-report: ...`)."""

PROG = "fsmh-report"


class ReportError(Exception):
    """A problem with the inputs or the environment: reported as one line, exit status 1."""


class UsageError(Exception):
    """A bad command line: reported as one line, exit status 2."""
