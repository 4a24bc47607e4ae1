"""Provenance of a figure, written into its PNG text chunks (the suite's rule: every output
records its tool, version, git commit, full command line and inputs).

    fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())

Keys (PNG tEXt): "Software" (sublens and the script), "Source" (the git commit of the checkout
the script runs from, "unknown" outside git), "Description" (the command line, shell-quoted),
"Comment" (sha256 of every input file named on the command line, also as "LABEL=PATH").
Same script, commit and inputs give the same bytes.
"""
import hashlib
import os
import shlex
import subprocess
import sys


def git_commit(folder):
    try:
        out = subprocess.run(["git", "-C", folder, "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if out.returncode != 0:
        return "unknown"
    commit = out.stdout.strip()
    # "-dirty" as the C++ tools' commit (Makefile GIT_COMMIT): changes outside results/.
    dirty = subprocess.run(["git", "-C", folder, "diff", "--quiet", "HEAD", "--", ":(top)", ":(top,exclude)results"],
                           capture_output=True)
    return commit + ("-dirty" if dirty.returncode == 1 else "")


def input_files(argv):
    """The existing files named by the arguments: whole arguments, or the PATH of LABEL=PATH."""
    seen = []
    for argument in argv:
        for candidate in (argument, argument.rpartition("=")[2]):
            if candidate and candidate not in seen and os.path.isfile(candidate):
                seen.append(candidate)
                break
    return seen


def sha256_of(path):
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def command_line(argv=None):
    """The script's name and its arguments, shell-quoted."""
    argv = list(sys.argv if argv is None else argv)
    script = os.path.basename(argv[0]) if argv else "python"
    return " ".join(shlex.quote(a) for a in [script] + argv[1:])


def png_metadata(argv=None):
    argv = list(sys.argv if argv is None else argv)
    script = os.path.abspath(argv[0]) if argv else "python"
    inputs = input_files(argv[1:])
    return {
        "Software": "sublens " + os.path.basename(script),
        "Source": git_commit(os.path.dirname(script)),
        "Description": command_line(argv),
        "Comment": "; ".join(f"{path} sha256 {sha256_of(path)}" for path in inputs) or "no input files",
    }
