"""What every command shares: its exit statuses, and the one exception it raises for a
usage or I/O problem found before anything moved."""

# 0: done, no errors (warnings allowed); 1: errors found, or a fault (a safe stop);
# 2: a usage or I/O problem; 130: an e-stop (Ctrl-C, SIGTERM, SIGHUP)
EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class UsageError(Exception):
    """A usage or I/O problem: `sw COMMAND: error: ...` on one line, exit status 2."""
