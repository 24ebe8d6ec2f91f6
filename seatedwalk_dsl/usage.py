"""The one exception the commands raise for a usage or I/O problem (exit status 2)."""


class UsageError(Exception):
    pass
