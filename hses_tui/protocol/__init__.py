"""Sans-IO HSES codec: bytes <-> typed values. No sockets, no asyncio, no clock.

Build an :class:`Operation` with a builder (``read_status()``, ``write_variable(VarType.B, 5, 3)``),
turn it into bytes with ``op.request(request_id).encode()``, and read the answer with
``op.result(decode_answer(datagram))``. File transfers are built from the packets in ``files``.
"""

from . import codes
from .control import (
    CartesianTarget,
    MoveKind,
    Speed,
    SpeedClass,
    alarm_reset,
    error_cancel,
    move_cartesian,
    move_pulse,
    select_job,
    set_cycle,
    set_hlock,
    set_hold,
    set_servo,
    set_servo_raw,
    show_message,
    start_job,
)
from .data import plan_plural_reads, read_plural, read_variable, write_plural, write_variable
from .errors import ControllerError, HSESError, InvalidRequest, ProtocolError, UnknownStatus
from .files import (
    MAX_NAME,
    build_file_list,
    check_file_name,
    check_pattern,
    controller_ack,
    controller_data,
    controller_error,
    encode_name,
    file_ack,
    file_data,
    file_request,
    parse_file_list,
    split_blocks,
)
from .framing import (
    HEADER_SIZE,
    LAST_BLOCK,
    MAX_DATA,
    AnswerPacket,
    Division,
    RequestPacket,
    Service,
    decode_answer,
    decode_request,
)
from .monitoring import (
    MANAGEMENT_TIMES,
    SYSTEM_INFOS,
    read_alarm,
    read_alarm_code,
    read_alarm_detail,
    read_alarm_history,
    read_alarm_history_detail,
    read_axis_config,
    read_converter_temperature,
    read_encoder_temperature,
    read_job,
    read_management_time,
    read_position,
    read_position_error,
    read_regen_power,
    read_status,
    read_status_word,
    read_system_info,
    read_torque,
)
from .operation import Kind, Operation
from .text import DEFAULT_ENCODING, Shown, Text, shown
from .values import (
    Alarm,
    AlarmCategory,
    AxisConfig,
    AxisValues,
    BasePosition,
    ControlGroup,
    ConverterTemperature,
    Cycle,
    Figure,
    Frame,
    JobInfo,
    ManagementTime,
    Mode,
    Position,
    RegenPower,
    Status,
    SystemInfo,
)
from .variables import (IO_AREAS, Address, IOArea, VarType, io_area_of, io_areas, io_signals, io_table_known,
                        parse_address, parse_range, remote_select_signal)

__all__ = [name for name in dir() if not name.startswith("_")]
