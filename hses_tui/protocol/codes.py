"""Status and added-status codes (PROTOCOL.md §3) with sentences and operator hints."""

from __future__ import annotations

OK = 0x00
STATUS_TEXT: dict[int, str] = {
    0x00: "normal answer",
    0x08: "the requested command is not defined on this controller",
    0x09: "an invalid element (attribute) number was detected",
    0x1F: "error (see added status)",
    0x28: "the requested instance does not exist",
}

#: Every added-status code of PROTOCOL.md §3.2.
ADDED_STATUS_TEXT: dict[int, str] = {
    0x1010: 'command error',
    0x1011: 'wrong number of command operands',
    0x1012: 'command operand value out of range',
    0x1013: 'command operand length error',
    0x1020: 'disk full of files',
    0x2010: 'manipulator is operating (moving/running)',
    0x2020: 'held by programming pendant',
    0x2030: 'held by playback panel',
    0x2040: 'external hold',
    0x2050: 'command hold',
    0x2060: 'error/alarm occurring',
    0x2070: 'servo OFF',
    0x2080: 'incorrect mode (e.g. TEACH vs PLAY)',
    0x2090: 'file being accessed by another function',
    0x2100: 'command remote not set',
    0x2110: 'this data cannot be accessed',
    0x2120: 'this data cannot be loaded',
    0x2130: 'editing in progress',
    0x2150: 'coordinate conversion function running',
    0x3010: 'turn servo power ON',
    0x3040: 'perform home positioning',
    0x3050: 'confirm positions',
    0x3070: 'current value not made',
    0x3220: 'panel lock: mode/cycle prohibit signal ON',
    0x3230: 'panel lock: start prohibit signal ON',
    0x3350: 'user coordinate not taught',
    0x3360: 'user coordinate destroyed',
    0x3370: 'incorrect control group',
    0x3380: 'incorrect base axis data',
    0x3390: 'relative job conversion prohibited (CVTRJ)',
    0x3400: 'master job call prohibited (parameter)',
    0x3410: 'master job call prohibited (lamp ON during operation)',
    0x3420: 'master job call prohibited (teach lock)',
    0x3430: 'robot calibration data not defined',
    0x3450: 'servo power cannot be turned ON',
    0x3460: 'coordinate system cannot be set',
    0x4010: 'insufficient memory (job registration)',
    0x4012: 'insufficient memory (position data)',
    0x4020: 'job editing prohibited',
    0x4030: 'same job name exists',
    0x4040: 'no specified job',
    0x4060: 'set an execution job',
    0x4120: 'position data destroyed',
    0x4130: 'position data does not exist',
    0x4140: 'incorrect position variable type',
    0x4150: 'END instruction for a job that is not the master job',
    0x4170: 'instruction data destroyed',
    0x4190: 'invalid character in job name',
    0x4200: 'invalid character in label name',
    0x4230: 'invalid instruction in this system',
    0x4420: 'no step in job to be converted',
    0x4430: 'already converted',
    0x4480: 'teach user coordinate',
    0x4490: 'relative job / independent control function not permitted',
    0x5110: 'syntax error (instruction)',
    0x5120: 'position data error',
    0x5130: 'no NOP or END',
    0x5170: 'format error',
    0x5180: 'incorrect number of data',
    0x5200: 'data range over',
    0x5310: 'syntax error (other than instruction)',
    0x5340: 'pseudo-instruction specification error',
    0x5370: 'condition file data record error',
    0x5390: 'JOB data record error',
    0x5430: 'system data not the same',
    0x5480: 'incorrect welding function type',
    0x6010: 'robot/station under operation',
    0x6020: 'not enough memory on the specified device',
    0x6030: 'specified device cannot be accessed',
    0x6040: 'unexpected auto-backup request',
    0x6050: 'CMOS size exceeds RAM area',
    0x6060: 'no memory allocation at power-on',
    0x6070: 'backup file information access error',
    0x6080: 'backup file sorting failed (remove)',
    0x6090: 'backup file sorting failed (rename)',
    0x6100: 'drive name exceeds the specified values',
    0x6110: 'incorrect device',
    0x6120: 'system error',
    0x6130: 'auto backup not available',
    0x6140: 'cannot back up during auto backup',
    0xA000: 'undefined command',
    0xA001: 'instance error',
    0xA002: 'attribute error',
    0xA100: 'answer data-part size error (hardware limit)',
    0xA101: 'answer data-part size error (software limit)',
    0xB001: 'undefined position variable',
    0xB002: 'data use prohibited',
    0xB003: 'requested data size error',
    0xB004: 'data out of range',
    0xB005: 'data undefined',
    0xB006: 'specified application not registered',
    0xB007: 'specified type not registered',
    0xB008: 'control group setting error (e.g. robot and station in one move)',
    0xB009: 'speed setting error',
    0xB00A: 'operating speed not set',
    0xB00B: 'operation coordinate system setting error',
    0xB00C: 'type (figure) setting error',
    0xB00D: 'tool No. setting error',
    0xB00E: 'user No. setting error',
    0xC001: 'system error (data area setting)',
    0xC002: 'system error (over the answer data area)',
    0xC003: 'system error (data element size mismatch)',
    0xC800: 'system error (customize API)',
    0xCFFF: 'other error',
    0xD8F1: 'processing another command (busy)',
    0xD8FA: 'transmission exclusion error (busy / semaphore)',
    0xE24F: 'wrong parameter setting for system backup',
    0xE250: 'system backup file creation error (check remote mode)',
    0xE289: 'system error',
    0xE28A: 'system error',
    0xE28B: 'communication dropped because of receive timeout',
    0xE28C: 'target file cannot be overwritten',
    0xE29C: 'requested file does not exist or its size is 0',
    0xE29D: 'system error',
    0xE29E: 'system error',
    0xE29F: 'system error',
    0xE2A0: 'wrong requested path',
    0xE2A7: 'file not in the requested file list',
    0xE2AA: 'system error',
    0xE2AF: 'deletion requested for a file that cannot be deleted',
    0xE2B0: 'system error',
    0xE2B1: 'directory cannot be deleted',
    0xE2B2: 'file send/receive requested while remote is OFF',
    0xE2B3: 'file not found',
    0xE2B4: 'requested path too long',
    0xE444: 'processing another command (busy)',
    0xE49D: 'format error: data size 0',
    0xE49E: 'format error: frame size over',
    0xE49F: 'format error: frame size 0',
    0xE4A1: 'format error: block number',
    0xE4A2: 'format error: ACK field',
    0xE4A3: 'format error: processing division',
    0xE4A4: 'format error: access level',
    0xE4A5: 'format error: header size',
    0xE4A6: 'format error: identifier',
    0xE4A7: 'format error: requested command size and received frame size differ',
    0xE4A8: 'system error',
    0xE4A9: 'system error',
    0xFFF0: 'system error',
    0xFFF2: 'system error',
    0xFFF3: 'system error',
    0xFFF4: 'system error',
    0xFFF5: 'system error',
    0xFFF6: 'too many requests, cannot process (busy)',
    0xFFF7: 'system error',
    0xFFF8: 'system error',
    0xFFFE: 'remote mode detected; communication disconnected',
}

# CMD REMOTE SEL is bit 5 of the first pseudo-input byte, whose number depends on the model's
# I/O table (§8): hint() puts the number(s) in place of this mark, from the tables.
REMOTE_SEL = "{CMD REMOTE SEL}"
_MODELS = {"dx100": "DX100", "fs100": "FS100", "yrc1000": "YRC1000", "yrc1000micro": "YRC1000micro",
           "dx200": "DX200"}
_HOLD = "release the hold (pendant HOLD, playback panel, external hold signal or a command hold) and retry."
#: What to check when the cause is known (PROTOCOL.md §3.2, guides/users.md P1/P2).
HINTS: dict[int, str] = {
    0x2010: "the robot is running a job; stop it (HOLD) before this command.",
    0x2020: _HOLD,
    0x2030: _HOLD,
    0x2040: _HOLD,
    0x2050: "a command hold is on; send HOLD OFF first.",
    0x2060: "an alarm or error is active; fix its cause and RESET it first.",
    0x2070: "servo power is OFF; turn servo ON.",
    0x2080: "wrong mode: switch the pendant key to PLAY (or TEACH for editing) as the command needs.",
    0x2090: "the file is being used by another function; try again when it is done.",
    0x2100: (f"command remote is not set: put the pendant key in REMOTE and turn on {REMOTE_SEL} "
             "(see README, controller set-up)."),
    0x2110: "this data cannot be written over HSES (only network inputs, registers M000-M559 and variables).",
    0x3010: "turn servo power ON.",
    0x3450: "servo power cannot be turned ON: check e-stops, safety circuit and alarms.",
    0x3220: "the panel lock (mode/cycle prohibit signal) is ON.",
    0x3230: "the panel lock (start prohibit signal) is ON.",
    0x4040: "no job of that name exists on the controller (names are given without .JBI).",
    0x4060: "select an execution job first.",
    0x4190: "the job name has characters the controller does not accept.",
    0xA000: "this controller does not know the command (older model or missing option).",
    0xA001: "the number is outside the controller's range for this data (variable count, I/O area).",
    0xB001: "the position variable has never been taught.",
    0xB004: "the value is out of range for this data.",
    0xB008: "a robot and a station cannot be moved in one command.",
    0xE28C: "the controller refuses to overwrite the file: delete it first, or allow overwrite (RS029=1, RS214=1).",
    0xE29C: "the file does not exist on the controller, or it is empty.",
    0xE2A7: "no file on the controller matches.",
    0xE2B2: f"file transfers need command remote: pendant key in REMOTE and {REMOTE_SEL} on.",
    0xE2B3: "the file does not exist on the controller.",
    0xD8F1: "the controller is busy with another command; try again.",
    0xD8FA: "the controller is busy with another command; try again.",
    0xE444: "the controller is busy with another command; try again.",
    0xFFF6: "the controller is busy (too many requests); lower the request rate.",
}


#: Hints for file-control refusals where the code alone would mislead (PROTOCOL.md §9.3).
_FILE_HINTS: dict[int, str] = {
    0x2080: ("the controller is in PLAY mode, and a YRC1000 refuses to load (upload) or delete "
             "files in PLAY: turn the pendant key to TEACH, then try again."),
}
_FILE_CHANGES = ("upload ", "delete ", "load ")


def hint(code: int, label: str = "", model: str | None = None) -> str:
    """What to check for added status ``code`` of the request called ``label`` ("" if nothing);
    signal numbers for ``model`` (a key of protocol.IO_AREAS), or for every model when not known."""
    if label.startswith(_FILE_CHANGES) and code in _FILE_HINTS:
        return _FILE_HINTS[code]
    text = HINTS.get(code, "")
    return text.replace(REMOTE_SEL, _remote_select(model)) if REMOTE_SEL in text else text


def _remote_select(model: str | None) -> str:
    """ "CMD REMOTE SEL (#82015 on DX100/FS100, #87015 on YRC1000/...)" from the I/O tables (§8)."""
    from .variables import IO_TABLE_UNKNOWN, remote_select_signal  # not at import: variables imports errors

    if model is not None and model.lower() in _MODELS:
        return f"CMD REMOTE SEL ({remote_select_signal(model)})"
    by_number: dict[str, list[str]] = {}
    for key, name in _MODELS.items():
        by_number.setdefault(remote_select_signal(key), []).append(name + (" [?]" if key in IO_TABLE_UNKNOWN else ""))
    return "CMD REMOTE SEL (" + ", ".join(f"{n} on {'/'.join(names)}" for n, names in by_number.items()) + ")"


def describe(status: int, added_status: tuple[int, ...] = ()) -> str:
    """One sentence for an error answer: the added-status meaning when there is one."""
    if added_status and added_status[0]:
        code = added_status[0]
        return ADDED_STATUS_TEXT.get(code, f"unknown added status 0x{code:04X}")
    return STATUS_TEXT.get(status, f"unknown status 0x{status:02X}")
