"""Simulator configuration: the model, the cell, and every uncertain (`[?]`) protocol fact as an option."""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class SimConfig:
    """How the simulated controller is built and how it answers.

    Cell: ``model`` (a key of ``MODELS``), ``robots`` (1 = R1 only), ``base_axes`` (0-3: a base
    group B1 with that many axes), ``station_axes`` (0-6: a station S1), ``seed`` (same seed, same
    initial state), ``motion`` (False freezes time-driven changes: ``serve`` does not advance the
    clock and moves complete instantly; ``Simulator.tick`` still works when called), ``demo``
    (a lively cell: PLAY + remote, AUTO, servo on, MASTER running and calling its jobs, D000
    counting finished cycles, a wire-stick alarm now and then, alarm history, sample files;
    see ``SimConfig.demo_preset``), ``encoding`` (pendant language for seeded text, cp932).
    Table sizes: ``b_count`` ``i_count`` ``d_count`` ``r_count`` ``s_count`` (100),
    ``p_count`` ``bp_count`` ``ex_count`` (128).

    Uncertain facts (PROTOCOL.md §3.3, §13, §16), with their defaults:

    - ``error_style``: ``"added"`` (default) answers bad commands / instances / attributes with
      0x1F + A000 / A001 / A002; ``"cip"`` answers 0x08 / 0x28 / 0x09 with no added status.
    - ``service_error``: a service the command does not allow: ``"status"`` (default, 0x08, size 0)
      or ``"added"`` (0x1F + A002).
    - ``control_value_error``: added status for a control command value that does not exist
      (servo 3, cycle 7): 0xB004 (default; 0x1010 and 0x1012 are the alternatives).
    - ``readonly_write_error``: writing read-only I/O or a register >= 560: 0x2110 (alt. 0xA001).
    - ``plural_count_error``: plural count 0, odd for B/IO, or over the maximum: 0xB003 (alt. 0xA101).
    - ``plural_write_echo``: plural writes answer the 4-byte count (True, default) or nothing.
    - ``pseudo_input_writable``: pseudo inputs writable like network inputs (False, default).
    - ``p_element_access``: P variables (0x7F) also accept 0x0E / 0x10 per element (True).
    - ``undefined_position_error``: reading an untaught P/BP/EX: 0xB001 (None = read zeros).
    - ``position_answer_size``: bytes of a 0x75 get-all answer, 52 (default), 48 or 44 (axes 7/8
      left out, as the dissector and the C# library allow, §4.2); ``torque_answer_size``: bytes
      of a 0x77 get-all answer, 32 (default), 28 or 24 (§5.8).
    - ``temperature_single_element``: 0x0411 / 0x0413 read with 0x0E answer one element (4
      bytes) instead of the whole record (False, default; §5.25, §5.27 [?]).
    - ``management_time_size``: bytes of a 0x88 get-all answer: 28 (default, the manual) or more
      (moto-hses' mock sends 32, §5.20); the bytes after the 28 are NUL.
    - ``duplicates``: ``"execute"`` (default: every datagram is executed, as a stateless controller
      does) or ``"replay"`` (a repeated (address, request id, bytes) of a write/control request gets
      the cached answer without executing again).
    - ``bad_identifier``: ``"drop"`` (default) or ``"answer"`` (0x1F + E4A6).
    - ``writes_need_remote``: variable / I/O writes need command remote (False, default).
    - ``writes_in_play``: variable / I/O writes allowed in PLAY (True; False = 0x2080, as with
      S2C541/S2C542 not set).
    - ``control_needs_remote``: control commands (0x82-0x87, 0x8A/0x8B) need command remote (True).
    - File control: ``files_need_remote`` (False; True = load/save/delete/list with remote off gives
      0x1F + E2B2), ``load_needs_teach`` (None, default: per model, True on the YRC1000 family,
      which refuses loading and deleting files in PLAY per yrcom's notes from a live controller,
      False on the others; True = loading or deleting in PLAY gives 0x2080, the code being
      unknown [?] (PROTOCOL.md §9.3); the job being played back can never be loaded over or
      deleted: 0x2090),
      ``file_overwrite`` (True; False = loading over an existing file gives E28C), ``empty_pattern``
      (``"jobs"``: an empty list pattern lists *.JBI as the manual says; ``"error"``: 0x1F + E2A7 as
      yrcom saw on a YRC1000), ``no_match`` (``"empty"``: one empty block 0x8000_0001; ``"error"``:
      E2A7), ``missing_file_error`` (0xE2B3; alt. 0xE29C), ``validate_jobs`` (True: a loaded .JBI
      without /JOB, NOP and END is refused with 0x5130 / 0x5170), ``file_session_timeout``
      (5.0 s without progress abandons a transfer), ``file_block_size`` (479: bytes per data block
      the controller sends, §16.4), ``cmos_backup_size`` (bytes of the
      /SPDRV/CMOSBK.BIN batch backup), ``repeated_block`` (``"ignore"``, default: a load's data
      block that arrives again after a later one was ACKed, a late network repeat, is dropped;
      ``"strict"``: refused with E4A1 and the load ends. A real controller's answer is unknown
      [?], PROTOCOL.md §10), ``load_answer_block`` (block number of the answer to a load
      request: 0, §9.2's [I], or 0x8000_0000, which clients must accept too [?]),
      ``file_answer_status`` (None; a status byte §3.1 does not define, e.g. 0x42: the file port's
      normal answers carry it instead of 0, the request being executed as usual: a firmware §3.1
      does not describe, or a damaged byte) with ``file_answer_status_on`` (``"every"`` normal
      answer, or ``"last"``: only those whose block number has bit 31, the answer that ends an
      operation: a delete's answer, a load's last ACK, a save's or a list's last block).
    - Hostile data (reliability tests): ``hostile_names`` seeds files named ``../x``, ``/etc/passwd``,
      with NUL, control characters, 300 characters, ``[bold]``; ``invalid_text`` puts invalid
      Shift-JIS bytes into alarm names and S variables; ``hostile_text`` puts ESC, OSC, C0, C1,
      bidi, zero-width and separator characters into every text field it serves (sim/hostile.py).
      ``endless_download`` / ``endless_list``: a save / a file list never sends its last block
      (the file's blocks, then the same again, for as long as the client ACKs), a controller gone
      wrong or a fault (issue 9).
    """

    model: str = "yrc1000"
    seed: int = 0
    robots: int = 1
    base_axes: int = 0
    station_axes: int = 0
    motion: bool = True
    demo: bool = False
    encoding: str = "cp932"

    b_count: int = 100
    i_count: int = 100
    d_count: int = 100
    r_count: int = 100
    s_count: int = 100
    p_count: int = 128
    bp_count: int = 128
    ex_count: int = 128

    error_style: str = "added"
    service_error: str = "status"
    control_value_error: int = 0xB004
    readonly_write_error: int = 0x2110
    plural_count_error: int = 0xB003
    plural_write_echo: bool = True
    pseudo_input_writable: bool = False
    p_element_access: bool = True
    undefined_position_error: int | None = 0xB001
    position_answer_size: int = 52
    torque_answer_size: int = 32
    temperature_single_element: bool = False
    management_time_size: int = 28
    duplicates: str = "execute"
    bad_identifier: str = "drop"
    writes_need_remote: bool = False
    writes_in_play: bool = True
    control_needs_remote: bool = True

    files_need_remote: bool = False
    load_needs_teach: bool | None = None
    file_overwrite: bool = True
    empty_pattern: str = "jobs"
    no_match: str = "empty"
    missing_file_error: int = 0xE2B3
    validate_jobs: bool = True
    file_session_timeout: float = 5.0
    file_block_size: int = 479
    cmos_backup_size: int = 16384
    repeated_block: str = "ignore"
    load_answer_block: int = 0
    file_answer_status: int | None = None
    file_answer_status_on: str = "every"

    hostile_names: bool = False
    invalid_text: bool = False
    hostile_text: bool = False
    endless_download: bool = False
    endless_list: bool = False

    def __post_init__(self) -> None:
        from .models import MODELS

        if self.model not in MODELS:
            raise ValueError(f"unknown model {self.model!r}; choose one of {', '.join(MODELS)}")
        if not 1 <= self.robots <= MODELS[self.model].max_robots:
            raise ValueError(f"robots must be 1..{MODELS[self.model].max_robots} for {self.model}")
        if not 0 <= self.base_axes <= 3 or not 0 <= self.station_axes <= 6:
            raise ValueError("base_axes must be 0-3 and station_axes 0-6")
        if self.position_answer_size not in (44, 48, 52) or self.torque_answer_size not in (24, 28, 32):
            raise ValueError("position_answer_size is 44, 48 or 52; torque_answer_size 24, 28 or 32")
        if not 28 <= self.management_time_size <= 479:
            raise ValueError("management_time_size is 28-479 bytes")
        if self.load_answer_block not in (0, 0x8000_0000):
            raise ValueError("load_answer_block must be 0 or 0x80000000")
        if self.file_answer_status is not None and (
                not 0 < self.file_answer_status <= 0xFF or self.file_answer_status in (0x08, 0x09, 0x1F, 0x28)):
            raise ValueError("file_answer_status must be a status byte §3.1 does not define (not 0, 08, 09, 1F, 28)")
        if not 1 <= self.file_block_size <= 479:
            raise ValueError("file_block_size must be 1-479 (one datagram's data part)")
        for name, allowed in (("error_style", ("added", "cip")), ("service_error", ("status", "added")),
                              ("duplicates", ("execute", "replay")), ("bad_identifier", ("drop", "answer")),
                              ("empty_pattern", ("jobs", "error")), ("no_match", ("empty", "error")),
                              ("repeated_block", ("ignore", "strict")),
                              ("file_answer_status_on", ("every", "last"))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}")

    @classmethod
    def demo_preset(cls, **overrides: object) -> "SimConfig":
        """The lively cell of ``hses-tui --demo`` (overrides apply on top)."""
        return replace(cls(demo=True, motion=True, base_axes=0, station_axes=0), **overrides)

    @property
    def files_need_teach(self) -> bool:
        """Whether loading / deleting a file in PLAY is refused: ``load_needs_teach``, or the model's default."""
        if self.load_needs_teach is not None:
            return self.load_needs_teach
        return self.model in ("yrc1000", "yrc1000micro")

    def with_(self, **changes: object) -> "SimConfig":
        """A copy with some fields changed."""
        return replace(self, **changes)
