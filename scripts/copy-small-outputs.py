#!/usr/bin/env python3
"""Copies a reproduction's small outputs (JSON, step times, PNG, Markdown, LaTeX) from one
results folder into another, keeping the layout; never other FITS, checkpoints or temporary
files unless --also names them.

    scripts/copy-small-outputs.py SOURCE_RESULTS DEST [--newer FILE] [--exclude DIR ...]
                                  [--also PATTERN ...] [--gzip PATTERN ...] [-n]

What it is for: committing a long run's outputs as it goes (results/fresh-run/ from a
from-scratch `make reproduce` in another clone: --newer that clone's make.start keeps the files
of its checkout out), and adopting a finished run's outputs into results/. A result JSON with its
step time is all a later run needs to reuse a finished search by content (README), so these
files restore a run on another machine. Prints one line per folder and a summary; -n lists
without copying. Files are written to a temporary name and renamed. A file already the same
takes the source's modification time, so a folder restored from the copy keeps make's order (a
step that reran and wrote the same bytes is newer than its prerequisites there too).

--also PATTERN (a file-name glob, repeatable) copies those files too: a run restored on another
machine needs its refines' samples to draw Figs 7, 8, 12, 13, A2 and A4 (--also
'refine_search.samples.fits'), and the checkpoints of the steps in flight to resume them rather
than start again (--also '*.checkpoint'), with the time their killed attempts took (--also
'.*.time.partial' --also '.*.time.killed', scripts/timed.sh). --gzip PATTERN copies matching files gzipped, as
NAME.gz (a refine's samples: 1.6 MB, 0.9 MB gzipped); scripts/restore-run.sh unpacks them.
"""
import argparse
import fnmatch
import gzip
import os
import shutil
import sys

KEPT_SUFFIXES = (".json", ".time", ".png", ".md", ".tex")


def small_outputs(source, newer_than, excluded, also=(), gzipped=()):
    """Yields (relative path, whether to gzip) of the files to copy."""
    for folder, subfolders, files in os.walk(source):
        relative = os.path.relpath(folder, source)
        subfolders[:] = sorted(d for d in subfolders
                               if os.path.normpath(os.path.join(relative, d)) not in excluded)
        for name in sorted(files):
            zipped = any(fnmatch.fnmatchcase(name, p) for p in gzipped)
            named = zipped or any(fnmatch.fnmatchcase(name, p) for p in also)
            # Hidden and temporary files stay out unless a pattern names them (timed.sh's
            # .TARGET.time.partial and .killed: the CPU of attempts killed at a sitting's end).
            hidden = name.startswith(".") or ".tmp" in name
            if not (named or (name.endswith(KEPT_SUFFIXES) and not hidden)):
                continue
            path = os.path.join(folder, name)
            if newer_than is not None and os.path.getmtime(path) <= newer_than:
                continue
            yield os.path.normpath(os.path.join(relative, name)), zipped


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("source")
    parser.add_argument("dest")
    parser.add_argument("--newer", help="only files modified after this file")
    parser.add_argument("--exclude", action="append", default=[],
                        help="a folder under SOURCE to skip (repeatable)")
    parser.add_argument("--also", action="append", default=[], metavar="PATTERN",
                        help="also copy files whose name matches this glob (repeatable), "
                             "e.g. 'refine_search.samples.fits' or '*.checkpoint'")
    parser.add_argument("--gzip", action="append", default=[], metavar="PATTERN",
                        help="also copy files whose name matches this glob, gzipped as NAME.gz (repeatable)")
    parser.add_argument("-n", "--dry-run", action="store_true")
    args = parser.parse_args()
    if not os.path.isdir(args.source):
        sys.exit(f"copy-small-outputs: {args.source}: not a folder; expected a results folder")
    source_real, dest_real = os.path.realpath(args.source), os.path.realpath(args.dest)
    if dest_real == source_real or dest_real.startswith(source_real + os.sep):
        sys.exit(f"copy-small-outputs: {args.dest}: inside {args.source}; expected a folder outside the one copied")
    newer_than = None
    if args.newer:
        if not os.path.exists(args.newer):
            sys.exit(f"copy-small-outputs: {args.newer}: no such file; expected the reference file of --newer")
        newer_than = os.path.getmtime(args.newer)
    excluded = {os.path.normpath(e) for e in args.exclude}
    copied = unchanged = retimed = 0
    for relative, zipped in small_outputs(args.source, newer_than, excluded, args.also, args.gzip):
        source = os.path.join(args.source, relative)
        target = os.path.join(args.dest, relative + (".gz" if zipped else ""))
        if os.path.exists(target):
            with open(source, "rb") as a, (gzip.open if zipped else open)(target, "rb") as b:
                same = a.read() == b.read()
            if same:
                unchanged += 1
                source_times = os.stat(source)
                if os.stat(target).st_mtime_ns != source_times.st_mtime_ns:
                    retimed += 1
                    if not args.dry_run:
                        os.utime(target, ns=(source_times.st_atime_ns, source_times.st_mtime_ns))
                continue
        copied += 1
        if args.dry_run:
            print(os.path.relpath(target, args.dest))
            continue
        os.makedirs(os.path.dirname(target) or ".", exist_ok=True)
        temporary = os.path.join(os.path.dirname(target) or ".", "." + os.path.basename(target) + ".copying")
        if zipped:
            # mtime 0 in the gzip header: the same file always packs to the same bytes.
            with open(source, "rb") as a, open(temporary, "wb") as raw, \
                    gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as b:
                shutil.copyfileobj(a, b)
            shutil.copystat(source, temporary)
        else:
            shutil.copy2(source, temporary)
        os.replace(temporary, target)
    print(f"copy-small-outputs: {copied} {'to copy' if args.dry_run else 'copied'}, {unchanged} already the same"
          f" ({retimed} of them {'to retime' if args.dry_run else 'retimed'} to the source's time)"
          f" ({args.source} -> {args.dest})", file=sys.stderr)


if __name__ == "__main__":
    main()
