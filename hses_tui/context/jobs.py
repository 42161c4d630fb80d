"""A job file (.JBI) as the pendant lists it: numbered instruction lines, its name, the jobs it calls.

FILES.md / PROTOCOL.md §9.5: ``/JOB``, ``//NAME <job>``, ``//POS`` (position data), ``//INST``
(``///`` header lines), then the instructions from ``NOP`` to ``END``. The line that 0x73 reports
counts instruction lines with NOP as line 0 [I]: that is the numbering here (``NUMBERING`` says so
for a screen to show). Tolerant: a file that is not a job gives what could be read and warnings.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .ionames import decode_lines

NUMBERING = "line 0 = NOP (assumed, FILES.md)"
_CALL = re.compile(r"\bCALL\s+JOB:([^\s,()]+)", re.IGNORECASE)


@dataclass(frozen=True)
class JobLine:
    number: int  # 0 = NOP
    text: str


@dataclass
class JobListing:
    name: str = ""
    lines: list[JobLine] = field(default_factory=list)
    calls: list[str] = field(default_factory=list)  # called jobs, first call first, no repeats
    date: str = ""
    warnings: list[str] = field(default_factory=list)

    def line(self, number: int) -> JobLine | None:
        """The instruction at a line number as 0x73 reports it, or None outside the job."""
        return self.lines[number] if 0 <= number < len(self.lines) else None

    def around(self, number: int, before: int = 3, after: int = 3) -> list[JobLine]:
        """The lines around ``number`` (clipped to the job), for showing the current line in context."""
        if not self.lines:
            return []
        centre = min(max(number, 0), len(self.lines) - 1)
        return self.lines[max(0, centre - before):centre + after + 1]


def parse_job(data: bytes | str, encoding: str = "cp932") -> JobListing:
    job = JobListing()
    try:
        _parse(decode_lines(data, encoding, job.warnings), job)
    except Exception as exc:  # tolerant by contract: a bad file never breaks a screen
        job.warnings.append(f"stopped reading the file: {type(exc).__name__}: {exc}")
    return job


def inner_name(file_name: str, data: bytes, encoding: str = "cp932") -> str | None:
    """The job name a .JBI's ``//NAME`` line (in ``data``, the file or its first 4 kB) gives when it is not the file name's (``TEST`` inside
    ``TEST.OLD.JBI``), else None. A controller files a loaded job by that name, so an upload under
    another file name may land as, and replace, the job it names (no source here says either way:
    the operator is told before the upload, FILES.md)."""
    if not file_name.upper().endswith(".JBI"):
        return None
    head = data[:4096].split(b"//INST", 1)[0]  # //NAME is in the header, before //INST
    name = parse_job(head, encoding).name
    if not name or name.upper() == file_name[:-4].upper():
        return None
    return name


def _parse(lines: list[str], job: JobListing) -> None:
    in_inst = ended = False
    for line in lines:
        text = line.rstrip()
        if not in_inst:
            if text.startswith("//NAME"):
                job.name = text[len("//NAME"):].strip()
            elif text.upper() == "//INST":
                in_inst = True
            continue
        if not job.lines and text.startswith("/"):
            if text.startswith("///DATE"):
                job.date = text[len("///DATE"):].strip()
            continue  # the //INST header lines
        if not job.lines and not text:
            continue
        job.lines.append(JobLine(len(job.lines), text))
        for called in _CALL.findall(text):
            if called not in job.calls:
                job.calls.append(called)
        if text.upper() == "END":
            ended = True
            break
    if not in_inst:
        job.warnings.append("no //INST section: not a job file, or a damaged one")
    elif not job.lines:
        job.warnings.append("no instructions after //INST")
    else:
        if job.lines[0].text.upper() != "NOP":
            job.warnings.append(f"the first instruction is {job.lines[0].text!r}, not NOP: line "
                                "numbers may be off by one")
        if not ended:
            job.warnings.append("no END: the file may be cut short")
