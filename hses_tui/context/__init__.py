"""What turns a controller's numbers into an operator's words: its own name files, job listings and
alarm remedies (issue 11; shared/hses/FILES.md).

    report = await load_names(client, ControllerFiles.of(host, port), local=settings.names_file)
    report.names.label(Address(VarType.B, 10))      # "B010 PART_COUNT"
    report.names.lookup("part_count")               # Address(B, 10); case-insensitive
    report.names.byte_names(2001)                   # the 8 names of I/O byte 2001 (#20010..#20017)
    report.files                                    # per file: controller / cache / local / none
    job, outcome = await load_job(client, cache, "WELD-A01")  # downloaded and cached by name
    job.around(job_info.line)                       # the job around its current line (NOP = 0)
    remedy_for(1377)                                # what to check, and where that came from

Modules: ``ionames`` / ``varnames`` (tolerant parsers: warnings, never exceptions), ``signals``
(``#20010``), ``names`` (the lookup), ``cache`` (per controller and file), ``loading`` (controller,
else cache, else local file), ``jobs`` (JBI), ``remedies``, ``alarms`` (merged history, CSV).
A core package: no textual, no rich (tests/test_import_hygiene.py).
"""

from .alarms import PENDANT_NAMES, HistoryEntry, history_csv, merge_history, read_merged_history
from .cache import CachedFile, ControllerFiles, controller_key
from .ionames import IONames, parse_ioname
from .jobs import NUMBERING, JobLine, JobListing, inner_name, parse_job
from .loading import (NAME_FILES, FileOutcome, NamesReport, cached_job, cached_names, load_job, load_names,
                      parse_names)
from .names import AmbiguousName, Names, Target
from .remedies import REMEDIES, Remedy, remedy_for
from .signals import Signal, looks_like_signal, parse_signal
from .varnames import VarNameEntry, VarNames, parse_varname

__all__ = [
    "PENDANT_NAMES", "HistoryEntry", "history_csv", "merge_history", "read_merged_history",
    "CachedFile", "ControllerFiles", "controller_key", "IONames", "parse_ioname", "NUMBERING",
    "JobLine", "JobListing", "parse_job", "inner_name", "NAME_FILES", "FileOutcome", "NamesReport",
    "cached_names", "load_names", "parse_names", "cached_job", "load_job", "AmbiguousName", "Names", "Target", "REMEDIES",
    "Remedy", "remedy_for", "Signal", "looks_like_signal", "parse_signal", "VarNameEntry",
    "VarNames", "parse_varname",
]
