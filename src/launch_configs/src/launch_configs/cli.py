"""Command-line pieces shared by bag_report and gain_sweep (doc/interfaces.md, "Command-line
conventions"): values may start with a minus sign, a bad argument is an ArgError (exit 2)."""
import argparse


class ArgError(Exception):
    """A bad command line; the tool prints it and exits 2."""


class Parser(argparse.ArgumentParser):
    """argparse that raises ArgError instead of exiting (--help still prints and exits 0)."""

    def error(self, message):
        raise ArgError(message)


def join_values(argv, flags):
    """`--flag VALUE` -> `--flag=VALUE` for the value flags, so that values starting with a
    minus sign (--gains -0.6,6.1,10, --py -2:0:11) are taken as values."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in flags and i + 1 < len(argv):
            out.append(argv[i] + "=" + argv[i + 1])
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out
