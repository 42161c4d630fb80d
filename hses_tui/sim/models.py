"""Controller model profiles: what differs between generations (PROTOCOL.md §0.1, §8)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class IOArea:
    """One I/O area: a range of I/O byte numbers (instance = logical signal number ÷ 10, §5.9)."""

    name: str
    first: int
    last: int
    writable: bool = False
    pseudo: bool = False  # pseudo inputs: writable only if SimConfig.pseudo_input_writable (§8 [?])

    def __contains__(self, byte_number: int) -> bool:
        return self.first <= byte_number <= self.last


def _table(*rows: tuple[str, int, int]) -> tuple[IOArea, ...]:
    areas = []
    for name, first, last in rows:
        areas.append(IOArea(name, first, last, writable=name == "network input", pseudo=name == "pseudo input"))
    return tuple(areas)


# §8, YRC1000 column (moto-hses, hardware-checked on the micro).
YRC1000_IO = _table(
    ("general input", 1, 512), ("general output", 1001, 1512), ("external input", 2001, 2128),
    ("network input", 2701, 2956), ("external output", 3001, 3128), ("network output", 3701, 3956),
    ("specific input", 4001, 4256), ("specific output", 5001, 5512), ("interface panel input", 6001, 6064),
    ("auxiliary relay", 7001, 7999), ("control status", 8001, 8512), ("pseudo input", 8701, 8720),
)
# §8, DX100 column (manual).
DX100_IO = _table(
    ("general input", 1, 256), ("general output", 1001, 1256), ("external input", 2001, 2256),
    ("network input", 2501, 2756), ("external output", 3001, 3256), ("network output", 3501, 3756),
    ("specific input", 4001, 4160), ("specific output", 5001, 5200), ("interface panel input", 6001, 6064),
    ("auxiliary relay", 7001, 7999), ("control status", 8001, 8064), ("pseudo input", 8201, 8220),
)
# §8, FS100 column (corrected 2026-12-14): network input 2501-2628 and pseudo input 8201-8220,
# as two FS100 field reports have it (#25011 written, #82015 CMD REMOTE SEL).
FS100_IO = _table(
    ("general input", 1, 128), ("general output", 1001, 1128), ("external input", 2001, 2127),
    ("network input", 2501, 2628), ("external output", 3001, 3128), ("network output", 3501, 3628),
    ("specific input", 4001, 4160), ("specific output", 5001, 5200), ("interface panel input", 6001, 6064),
    ("auxiliary relay", 7001, 7999), ("control status", 8001, 8064), ("pseudo input", 8201, 8220),
)
# DX200: no verbatim table; the YRC1000 column is used, like the protocol package does [?].
DX200_IO = YRC1000_IO


@dataclass(frozen=True)
class ModelProfile:
    """What one controller generation can do and how it names itself."""

    key: str
    name: str  # "YRC1000"
    software_version: str  # 0x89 attribute 1 (24 bytes)
    robot_model: str  # 0x89 attribute 2 for robot groups (16 bytes)
    parameter_version: str  # 0x89 attribute 3 (8 bytes)
    max_robots: int  # instance ranges of 0x74-0x77 (R1..Rn)
    max_bases: int
    max_stations: int
    tasks: int  # 0x73 instances 1..tasks, 0x87 instances 10..10+tasks-1
    s32: bool  # 0x8C / 0x30C known (DX200, YRC1000)
    encoder_temperature: bool  # 0x0411
    regen_power: bool  # 0x0412
    converter_temperature: bool  # 0x0413
    servo_boards: int  # 0x0413 instances
    io_areas: tuple[IOArea, ...]

    def io_area(self, byte_number: int) -> IOArea | None:
        """The I/O area holding this byte number, or None when it is not an I/O byte of this model."""
        for area in self.io_areas:
            if byte_number in area:
                return area
        return None


MODELS: dict[str, ModelProfile] = {
    "yrc1000": ModelProfile(
        "yrc1000", "YRC1000", "YAS4.40.00A (JP/US) -00", "YR-1-06VX12-A00", "27.12",
        8, 8, 24, 16, True, True, True, True, 2, YRC1000_IO),
    "yrc1000micro": ModelProfile(
        "yrc1000micro", "YRC1000micro", "YBS4.10.00A (JP/US) -00", "YR-1-06VXH12-A0", "11.05",
        8, 8, 24, 16, True, True, False, True, 1, YRC1000_IO),
    "dx200": ModelProfile(
        "dx200", "DX200", "DN2.44.00A (JP/US) -00", "YR-MH24-A00", "21.30",
        8, 8, 24, 16, True, False, False, False, 2, DX200_IO),
    "dx100": ModelProfile(
        "dx100", "DX100", "DS2.07.00A. (JP/US) -00", "YR-MA1400-A00", "15.02",
        8, 8, 24, 16, False, False, False, False, 2, DX100_IO),
    "fs100": ModelProfile(
        "fs100", "FS100", "FS1.14.00A (JP/US) -00", "YR-MH5F-A00", "08.10",
        2, 2, 3, 6, False, False, False, False, 1, FS100_IO),
}
